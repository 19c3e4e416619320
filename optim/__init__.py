"""Optimizer layer: gait optimization per speed (SQP), spring searches, Table 3 and the
studies, as library functions a script calls with the same results as the command line.

Example::

    from hzdwalk.optim import RunSettings, get_topology, optimize_springs

    result = optimize_springs(get_topology("lin-ll"), RunSettings(), (0.8, 1.2))
    print(result.beta, result.mean_cost_of_transport)
"""

from hzdwalk.optim.exceptions import (
    CheckpointError,
    ConfigError,
    OptimError,
    RunLockedError,
    StalledRunError,
    UnreachableSpeedError,
)
from hzdwalk.optim.executors import make_executor
from hzdwalk.optim.gait_optimizer import GaitOptimizationResult, OptimizerOptions, optimize_gait
from hzdwalk.optim.gait_run import GaitRun, gait_run
from hzdwalk.optim.run_config import RunConfig, config_from_mapping, load_config
from hzdwalk.optim.run_lock import run_lock
from hzdwalk.optim.run_settings import PAPER_SPEEDS, RunSettings
from hzdwalk.optim.spring_optimizer import SpringOptimizationResult, optimize_springs
from hzdwalk.optim.spring_run import spring_run
from hzdwalk.optim.spring_topologies import TOPOLOGIES, get_topology
from hzdwalk.optim.studies import STUDIES, get_study
from hzdwalk.optim.study_runs import run_energy, run_stability, run_sweep
from hzdwalk.optim.table3 import Table3Result, nested_start, reproduce_table3

__all__ = [
    "PAPER_SPEEDS",
    "STUDIES",
    "TOPOLOGIES",
    "CheckpointError",
    "ConfigError",
    "GaitOptimizationResult",
    "GaitRun",
    "OptimError",
    "OptimizerOptions",
    "RunConfig",
    "RunLockedError",
    "RunSettings",
    "SpringOptimizationResult",
    "StalledRunError",
    "Table3Result",
    "UnreachableSpeedError",
    "config_from_mapping",
    "gait_run",
    "get_study",
    "get_topology",
    "load_config",
    "make_executor",
    "nested_start",
    "optimize_gait",
    "optimize_springs",
    "reproduce_table3",
    "run_energy",
    "run_lock",
    "run_stability",
    "run_sweep",
    "spring_run",
]
