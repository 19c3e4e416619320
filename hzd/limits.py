"""Documented size limits of the inputs a user gives (gait files, configs, the API).

Beyond them a run would allocate without bound or lose precision, so they are refused at
the boundary with a message naming the value and the limit (docs/robustness.md).
"""

from __future__ import annotations

#: Largest Bezier degree n_alpha: Bernstein coefficients stay well conditioned (the paper
#: uses 11; Table 1).
MAX_DEGREE = 30
#: Largest number of phase samples n_theta per step (the paper uses 401; Table 2).
MAX_N_THETA = 10_001
#: Largest number of consecutive steps simulated or replayed in one command.
MAX_STEPS = 200
