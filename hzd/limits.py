"""Documented size limits of the inputs a user gives (gait files, configs, the API).

Beyond them a run would allocate without bound or lose precision, so they are refused at
the boundary with a message naming the value and the limit (docs/robustness.md).
"""

from __future__ import annotations

from hzdwalk.robot.elastic_coupling import MAX_DAMPING

__all__ = [
    "MAX_C_STAT",
    "MAX_DAMPING",
    "MAX_DEGREE",
    "MAX_KD",
    "MAX_KP",
    "MAX_MU0",
    "MAX_N_THETA",
    "MAX_RHS_EVALUATIONS",
    "MAX_STEPS",
]

#: Largest Bezier degree n_alpha: Bernstein coefficients stay well conditioned (the paper
#: uses 11; Table 1).
MAX_DEGREE = 30
#: Largest number of phase samples n_theta per step (the paper uses 401; Table 2).
MAX_N_THETA = 10_001
#: Largest number of consecutive steps simulated or replayed in one command.
MAX_STEPS = 200
#: Largest controller gains of the full-order simulation (Eq. 55), K_P [1/s^2] and K_D
#: [1/s]: 2500 x the defaults; above them the closed loop is so stiff that the explicit
#: integrator takes minutes per step (K_P 4e7 did not finish a step in 60 s).
MAX_KP = 1e6
MAX_KD = 1e5
#: Largest static-power coefficient c_stat [W/(N m)^2] and friction coefficient mu0 [-]
#: (the largest joint damping d_J is defined with the damper in the robot layer): orders
#: of magnitude above any motor (the paper: c_stat = 0.00181, mu0 = 0.6); beyond them the
#: orbit's numbers overflow.
MAX_C_STAT = 10.0
MAX_MU0 = 100.0
#: Steepest ground slope [rad] (0.5 rad = 29 degrees, steeper than any walking study; the
#: friction cone of mu0 = 0.6 holds the stance foot to 31 degrees only).
MAX_SLOPE = 0.5
#: Right-hand-side evaluations one simulated step may take before it is reported as
#: stopped (a normal step takes 1,000-5,000).
MAX_RHS_EVALUATIONS = 200_000
