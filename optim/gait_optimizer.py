"""Trajectory optimization at one speed: minimize c_T by SQP (Sec. 3.1), verified."""

from __future__ import annotations

import collections
import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd import GaitCase, GaitEvaluation, GaitEvaluator, GaitParameters
from hzdwalk.hzd.argument_checks import require, require_number
from hzdwalk.hzd.gait_program import DERIVATIVES
from hzdwalk.hzd.limits import MAX_N_THETA
from hzdwalk.optim.config_types import check_integer, check_number, check_text
from hzdwalk.optim.exceptions import ConfigError, UnreachableSpeedError
from hzdwalk.optim.gait_problem import GaitProblem
from hzdwalk.optim.initial_guess import initial_guess

METHODS = ("SLSQP", "trust-constr")
#: Scaled slack above which a per-sample row is left out of a solve from a start: of the
#: search from a warm start (from the built-in guess the search travels far and keeps
#: every row) and of the polish (from the search's result, a short way). Every result is
#: re-evaluated with all rows, and solved again with all rows if one left out is violated
#: (:meth:`optim.gait_problem.GaitProblem.restricted`).
SEARCH_SLACK = 0.3
POLISH_SLACK = 0.1
#: Objective scales: SLSQP minimizes this times c_T. Its first quasi-Newton steps (identity
#: Hessian) follow the scaled gradient, so the scale sets how far they reach: far in the
#: search (over 20 speeds of each robot, from the built-in guess and warm, a scale of 3
#: against 0.1 lowers the summed optimal c_T by 0.2 % on bauer2015 and 6 % on rabbit5, in
#: fewer iterations), short in the polish from the search's result (a scale of 3 there
#: loses feasible gaits; docs/results.md, Performance). The finite-difference path keeps the
#: polish's scale throughout, the earlier method (with its gradients a search scale of 3
#: made bauer2015's warm start 1.4 s to c_T 0.1086 instead of 0.1031).
SEARCH_OBJECTIVE_SCALE = 3.0
POLISH_OBJECTIVE_SCALE = 0.1
#: A solve whose result is verified stops with its constraints within this fraction of
#: TolCon (:func:`_solve`).
FINAL_ACCURACY = 0.1
#: A solve gives up when each of its last this many iterates had a c_T above
#: :attr:`OptimizerOptions.give_up_cost`, from twice this many iterations on (an iterate
#: far from feasible may cost much more than the gait the solve ends at).
GIVE_UP_AFTER = 20


class _GaveUpError(Exception):
    """A solve's iterate stayed above the give-up cost (:func:`_solve`)."""

    def __init__(self, x: np.ndarray, cost: float, iterations: int) -> None:
        super().__init__(x, cost, iterations)
        self.x, self.cost, self.iterations = x, cost, iterations


@dataclass(frozen=True)
class OptimizerOptions:
    """Settings of the single-speed optimization.

    Attributes:
        method: scipy method, ``SLSQP`` (SQP, default) or ``trust-constr``.
        max_iterations: Iteration limit.
        ftol: SLSQP's stopping tolerance on c_T [-] (it stops when an iteration changes
            c_T by less). (Table 2's TolFun = 1e-2 is MATLAB's first-order optimality
            measure, not this quantity.)
        tol_con: Constraint tolerance on scaled constraints (Table 2: TolCon = 1e-5).
        fd_step: Forward-difference step on the parameters [rad] (``derivatives="fd"``).
        derivatives: ``"exact"`` (values and derivatives generated from the one
            definition :mod:`hzd.orbit_model`) or
            ``"fd"`` (numpy forward differences, for comparison).
        search_n_theta: Phase samples of the search grid: a start is optimized on this
            coarser grid, then polished and verified on the evaluator's grid (0: search on
            the evaluator's grid). The polished gait matches a search on the full grid to
            1e-4 in c_T (docs/results.md, Performance).
        multistart: Extra starts from randomly perturbed initial guesses (0: none).
        seed: Seed of the multistart perturbations.
        give_up_cost: A solve whose iterates' c_T stayed above this for
            :data:`GIVE_UP_AFTER` iterations (from twice as many on) ends as failed, with
            no further start (a spring search's hopeless springs: at c_T 100 RABBIT's
            search ran its 300 iterations for 20 s); inf: never.
    """

    method: str = "SLSQP"
    max_iterations: int = 300
    ftol: float = 1e-5
    tol_con: float = 1e-5
    fd_step: float = 1e-7
    derivatives: str = "exact"
    search_n_theta: int = 101
    multistart: int = 0
    seed: int = 0
    give_up_cost: float = math.inf

    def __post_init__(self) -> None:
        check_text("optimizer.method", self.method)
        check_text("optimizer.derivatives", self.derivatives)
        check_integer("optimizer.max_iterations", self.max_iterations, 1)
        check_integer("optimizer.search_n_theta", self.search_n_theta, 0, high=MAX_N_THETA)
        check_integer("optimizer.multistart", self.multistart, 0)
        check_integer("optimizer.seed", self.seed, 0)
        for name in ("ftol", "tol_con", "fd_step"):
            check_number(f"optimizer.{name}", getattr(self, name), 0.0, strict=True)
        give_up = self.give_up_cost
        if not (
            isinstance(give_up, (int, float)) and not isinstance(give_up, bool) and give_up > 0
        ):
            raise ConfigError("give_up_cost", give_up, "a number > 0 (inf: never)")
        if self.method not in METHODS:
            raise ConfigError("method", self.method, f"one of {METHODS}", METHODS)
        if self.max_iterations < 1:
            raise ConfigError("max_iterations", self.max_iterations, "an integer >= 1")
        for name in ("ftol", "tol_con", "fd_step"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ConfigError(name, value, "a finite number > 0")
        if self.derivatives not in DERIVATIVES:
            raise ConfigError(
                "derivatives", self.derivatives, f"one of {DERIVATIVES}", DERIVATIVES
            )
        if not (
            isinstance(self.search_n_theta, int)
            and not isinstance(self.search_n_theta, bool)
            and (self.search_n_theta == 0 or self.search_n_theta >= 11)
        ):
            raise ConfigError("search_n_theta", self.search_n_theta, "0 or an integer >= 11")
        if self.multistart < 0:
            raise ConfigError("multistart", self.multistart, "an integer >= 0")


@dataclass(frozen=True)
class GaitOptimizationResult:
    """Outcome of :func:`optimize_gait`; ``success`` only after re-evaluation.

    Attributes:
        success: The returned gait was re-evaluated and satisfies every constraint.
        message: The solver's message, or why verification failed.
        speed: Target speed [m/s].
        params: The best gait found.
        evaluation: Its re-evaluation at n_theta samples.
        iterations: Solver iterations (summed over starts).
        evaluations: Gait evaluations (including finite differences).
        wall_time: Seconds spent.
        gradient_at: Computes :attr:`physics_gradient` on request (None: no feasible gait).
    """

    success: bool
    message: str
    speed: float
    params: GaitParameters
    evaluation: GaitEvaluation = field(repr=False)
    iterations: int = 0
    evaluations: int = 0
    wall_time: float = 0.0
    gradient_at: Callable[[], np.ndarray] | None = field(default=None, repr=False, compare=False)
    case: GaitCase | None = field(default=None, repr=False, compare=False)

    @property
    def physics_gradient(self) -> np.ndarray | None:
        """d c_T* / d (springs, damping) at the returned optimum (envelope theorem,
        :meth:`optim.gait_problem.GaitProblem.physics_gradient`), computed when asked (a
        run without springs never builds the derivatives in the springs); None when no
        feasible gait was found."""
        return None if self.gradient_at is None else self.gradient_at()

    def __repr__(self) -> str:
        verdict = "verified" if self.success else f"failed: {self.message[:60]}"
        return (
            f"GaitOptimizationResult({verdict}, speed {self.speed:g} m/s, "
            f"c_T {self.cost_of_transport:.5f}, max violation {self.max_violation:.1e}, "
            f"{self.iterations} iterations, {self.wall_time:.2f} s)"
        )

    def save(self, path: str | Path, steps: int = 2) -> Path:
        """Write the gait file (re-evaluated, with ``steps`` full-order steps simulated and
        this optimization's record), as ``biped optimize`` does.

        Raises:
            ValueError: The result carries no robot (built by hand, not by optimize_gait).
        """
        if self.case is None:
            raise ValueError("this result has no robot to save with; use hzd.GaitCase")
        return self.case.save(path, {"optimizer": self.summary()}, steps)

    @property
    def cost_of_transport(self) -> float:
        """c_T of the returned gait [-]."""
        return float(self.evaluation.cost_of_transport)

    @property
    def max_violation(self) -> float:
        """Largest scaled constraint violation of the returned gait."""
        return self.evaluation.max_violation

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {
            "success": self.success,
            "message": self.message,
            "speed": self.speed,
            "cost_of_transport": self.cost_of_transport,
            "max_scaled_violation": self.max_violation,
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "wall_time": self.wall_time,
        }


def _solve(
    problem: GaitProblem, x0: np.ndarray, options: OptimizerOptions, scale: float, final: bool
):
    """SLSQP (or trust-constr) on ``scale`` c_T from x0, stopping at ``options.ftol`` in c_T.

    SLSQP's one accuracy bounds both the objective change and the constraint violation at
    its stop, so a ``final`` solve (its result is the verdict's) also stops only within
    :data:`FINAL_ACCURACY` of TolCon.
    """
    accuracy = scale * options.ftol
    if final:
        accuracy = min(accuracy, FINAL_ACCURACY * options.tol_con)
    constraints = [
        {
            "type": "eq",
            "fun": lambda x: problem.value(x).equality,
            "jac": lambda x: problem.derivatives(x)[1],
        },
        {
            "type": "ineq",
            "fun": lambda x: problem.value(x).inequality,
            "jac": lambda x: problem.derivatives(x)[2],
        },
    ]
    if options.method == "SLSQP":
        solver_options = {"maxiter": options.max_iterations, "ftol": accuracy}
    else:
        solver_options = {"maxiter": options.max_iterations, "gtol": accuracy}
    from scipy.optimize import minimize  # imported on use: 0.4 s

    recent: collections.deque[float] = collections.deque(maxlen=GIVE_UP_AFTER)
    count = [0]

    def give_up(x: np.ndarray) -> None:
        recent.append(float(problem.value(x).objective))
        count[0] += 1
        if count[0] >= 2 * GIVE_UP_AFTER and min(recent) > options.give_up_cost:
            raise _GaveUpError(np.array(x), min(recent), count[0])

    return minimize(
        lambda x: scale * problem.value(x).objective,
        x0,
        jac=lambda x: scale * problem.derivatives(x)[0],
        method=options.method,
        constraints=constraints,
        options=solver_options,
        bounds=problem.bounds(),
        callback=give_up if math.isfinite(options.give_up_cost) else None,
    )


def _prepare_programs(
    evaluator: GaitEvaluator, search_evaluator: GaitEvaluator, derivatives: str
) -> None:
    """Build the generated programs an optimization runs side by side, once per evaluator:
    the polish grid's (with the verdict's) and the search grid's (on a new machine the
    compilers then share its cores)."""
    from hzdwalk.hzd.gait_program import PROGRAMS
    from hzdwalk.hzd.generated_orbit import build_programs

    if evaluator.template.derived.get("programs prepared"):
        return
    variants = PROGRAMS[derivatives].variants
    requests = [(evaluator.constants(), (*variants, "full"))]
    if search_evaluator is not evaluator:
        requests.append((search_evaluator.constants(), variants))
    build_programs(requests)
    evaluator.template.derived["programs prepared"] = True


def optimize_gait(
    evaluator: GaitEvaluator,
    speed: float,
    initial: GaitParameters | None = None,
    options: OptimizerOptions | None = None,
) -> GaitOptimizationResult:
    """Minimize the cost of transport at one speed subject to Eqs. 76-80.

    Args:
        evaluator: Robot, settings (springs, damping, c_stat, mu0) and quadrature grid.
        speed: Target speed [m/s].
        initial: Warm start (e.g. the solution at a neighbouring speed or spring value);
            the built-in symmetric guess at the target speed when None.
        options: Solver settings.

    Returns:
        The best gait found; ``success`` is True only if its re-evaluation at all
        quadrature samples meets every constraint within ``tol_con``.

    Raises:
        UnreachableSpeedError: The speed is at or above the robot's walking limit.
    """
    require("evaluator", evaluator, GaitEvaluator, "an hzd.GaitEvaluator")
    speed = require_number("speed", speed, positive=True)
    if initial is not None:
        require("initial", initial, GaitParameters, "an hzd.GaitParameters or None")
    if options is not None:
        require("options", options, OptimizerOptions, "an optim.OptimizerOptions or None")
    if not evaluator.walking_speed_limit > speed:
        raise UnreachableSpeedError(speed, evaluator.walking_speed_limit, evaluator.leg_length)
    options = options or OptimizerOptions()
    start_time = time.perf_counter()
    coarse = 0 < options.search_n_theta < evaluator.n_theta
    search_evaluator = evaluator.on_grid(options.search_n_theta) if coarse else evaluator
    _prepare_programs(evaluator, search_evaluator, options.derivatives)
    problem = GaitProblem.at_speed(evaluator, speed, options.fd_step, options.derivatives)
    search = (
        GaitProblem.at_speed(search_evaluator, speed, options.fd_step, options.derivatives)
        if coarse
        else problem
    )
    rng = np.random.default_rng(options.seed)
    iterations, best = 0, None
    exact = options.derivatives == "exact"
    search_scale = SEARCH_OBJECTIVE_SCALE if exact else POLISH_OBJECTIVE_SCALE

    def solve(
        this: GaitProblem, x: np.ndarray, slack: float, scale: float = POLISH_OBJECTIVE_SCALE
    ) -> tuple[Any, GaitProblem]:
        nonlocal iterations
        restricted = this.restricted(x, slack)
        # the search on the coarse grid is polished after; every other solve is final
        final = this.evaluator.n_theta == evaluator.n_theta
        result = _solve(restricted, x, options, scale, final)
        iterations += int(getattr(result, "nit", 0) or 0)
        return result, restricted

    def corrected(x: np.ndarray) -> GaitProblem:
        """The search problem aiming at the speed whose coarse-grid value is the target's
        on the full grid (their quadrature difference at x), so that the polish starts
        on the speed constraint instead of 1e-5 off it."""
        if not coarse:
            return search
        offset = search.speed(x) - problem.speed(x)
        return search.with_target_speed(speed + offset) if np.isfinite(offset) else search

    def verdict(result: Any) -> tuple[GaitParameters, GaitEvaluation, bool]:
        candidate = problem.parameters(result.x)
        evaluation = evaluator.evaluate(candidate, speed)
        feasible = evaluation.feasible and evaluation.max_violation <= options.tol_con
        return candidate, evaluation, feasible

    def attempt(params: GaitParameters, warm: bool = True) -> bool:
        nonlocal best
        x = params.free_vector()
        # a search from the built-in guess travels far: every row (SEARCH_SLACK)
        result, last = solve(corrected(x), x, SEARCH_SLACK if warm else np.inf, search_scale)
        if coarse:  # polish on the full grid
            result, last = solve(problem, result.x, POLISH_SLACK)
        candidate, evaluation, feasible = verdict(result)
        if not feasible and last.left_out_violated(result.x):  # again with every row
            result, _ = solve(problem, result.x, np.inf)
            candidate, evaluation, feasible = verdict(result)
        value = evaluation.cost_of_transport if feasible else evaluation.max_violation
        score = (not feasible, value)
        if best is None or score < best[0]:
            gradient = (
                functools.partial(problem.physics_gradient, candidate.free_vector())
                if feasible
                else None
            )
            best = (score, candidate, evaluation, str(result.message), gradient)
        return feasible

    try:  # the warm start first; the built-in guess only when it fails
        if initial is None or not attempt(initial):
            attempt(initial_guess(search_evaluator, speed), warm=False)
        for _ in range(options.multistart):
            assert best is not None
            noise = rng.normal(0.0, 0.03, problem.n_variables)
            attempt(problem.parameters(best[1].free_vector() + noise))
    except _GaveUpError as stop:  # no further start; a verified gait found before stays
        iterations += stop.iterations
        if best is None or best[0][0]:
            params = problem.parameters(stop.x)
            message = (
                f"gave up: c_T {stop.cost:.3g} above give_up_cost {options.give_up_cost:g} "
                f"after {stop.iterations} iterations"
            )
            best = ((True, np.inf), params, evaluator.evaluate(params, speed), message, None)
    assert best is not None
    (infeasible, _), params, evaluation, message, gradient = best
    if infeasible:
        violated = ", ".join(
            f"{k} = {v:.3g}" for k, v in evaluation.violations(options.tol_con).items()
        )
        message = f"no feasible gait found ({message}); violated: {violated or 'none'}"
    return GaitOptimizationResult(
        success=not infeasible,
        message=message,
        speed=float(speed),
        params=params,
        evaluation=evaluation,
        iterations=iterations,
        evaluations=problem.evaluations + (search.evaluations if coarse else 0),
        wall_time=time.perf_counter() - start_time,
        gradient_at=gradient,
        case=GaitCase(
            evaluator.biped.name,
            evaluator.biped,
            params,
            evaluator.settings,
            float(speed),
            evaluator.n_theta,
        ),
    )
