"""HZD layer: virtual constraints, the periodic orbit by quadrature, energies, stability,
gait files, and the full-order simulation that checks them. Reads only :mod:`robot`."""

from hzd.bezier import BezierBasis, bernstein
from hzd.exceptions import GaitFileError, HzdError, InvalidGaitError
from hzd.full_order_simulation import SimulationResult, StepRecord, orbit_start, simulate
from hzd.gait_case import GaitCase
from hzd.gait_evaluation import CONSTRAINT_MEANING, EQUALITY_CONSTRAINTS, GaitEvaluation
from hzd.gait_evaluator import GaitEvaluator, ModelSettings
from hzd.gait_file import GaitFile, load_gait, save_gait, write_json_atomic, write_text_atomic
from hzd.gait_parameters import (
    GaitParameters,
    from_free_vector,
    impact_invariant,
    invariance_residual,
)
from hzd.reference_gait import symmetric_gait

__all__ = [
    "CONSTRAINT_MEANING",
    "EQUALITY_CONSTRAINTS",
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
