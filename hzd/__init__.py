"""HZD layer: virtual constraints, the periodic orbit by quadrature, energies, stability,
gait files, and the full-order simulation that checks them. Reads only :mod:`robot`."""

from hzdwalk.hzd.bezier import BezierBasis, bernstein
from hzdwalk.hzd.exceptions import ArgumentTypeError, GaitFileError, HzdError, InvalidGaitError
from hzdwalk.hzd.full_order_simulation import SimulationResult, StepRecord, orbit_start, simulate
from hzdwalk.hzd.gait_case import GaitCase
from hzdwalk.hzd.gait_evaluation import CONSTRAINT_MEANING, EQUALITY_CONSTRAINTS, GaitEvaluation
from hzdwalk.hzd.gait_evaluator import GaitEvaluator, ModelSettings
from hzdwalk.hzd.gait_file import (
    GaitFile,
    load_gait,
    save_gait,
    write_json_atomic,
    write_text_atomic,
)
from hzdwalk.hzd.gait_parameters import (
    GaitParameters,
    from_free_vector,
    impact_invariant,
    invariance_residual,
)
from hzdwalk.hzd.reference_gait import symmetric_gait

__all__ = [
    "CONSTRAINT_MEANING",
    "EQUALITY_CONSTRAINTS",
    "ArgumentTypeError",
    "BezierBasis",
    "GaitCase",
    "GaitEvaluation",
    "GaitEvaluator",
    "GaitFile",
    "GaitFileError",
    "GaitParameters",
    "HzdError",
    "InvalidGaitError",
    "ModelSettings",
    "SimulationResult",
    "StepRecord",
    "bernstein",
    "from_free_vector",
    "impact_invariant",
    "invariance_residual",
    "load_gait",
    "orbit_start",
    "save_gait",
    "simulate",
    "symmetric_gait",
    "write_json_atomic",
    "write_text_atomic",
]
