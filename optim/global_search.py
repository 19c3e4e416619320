"""Global search over the springs: space-filling starts, then gradient polish.

The mean c_T over the speeds has several basins in beta (end stops, one-sided stops), so
one local search from one start misses the paper's optima. This search

1. screens space-filling starts (a scrambled Sobol sequence, seeded; stiffnesses sampled
   on a log scale, since the optima range from 1 to 4e4 N m/rad) on a subset of the
   speeds, each speed warm-started from the start's gaits;
2. solves the best few at every speed and improves their motions by continuation over
   the speeds (an end stop is
   used by a gait only if its motion is shaped for it; continuation carries such a motion
   from the speeds that found it to the others), and re-ranks them;
3. optionally polishes the best with L-BFGS-B in parameters scaled to [0, 1], using the
   exact derivative of the mean c_T: by the envelope theorem the derivative of each speed's
   optimal c_T is the partial derivative at its optimal gait
   (:meth:`optim.gait_problem.GaitProblem.physics_gradient`); along a path every speed is
   warm-started from the previous point's gait (continuation along beta).

The caller then runs the pattern search from the best point.

Every inner solve goes through the :class:`optim.spring_optimizer.SpeedGrid`, so it is
checkpointed and runs on the executor; a resumed run repeats the same path from the stored
solves.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hzdwalk.optim.spring_topologies import Topology

#: Value standing in for a beta at which some speed has no verified gait.
FAILED_VALUE = 1.0


@dataclass(frozen=True)
class GlobalSearchOptions:
    """Settings of :func:`global_search`.

    Attributes:
        starts: Space-filling starts screened besides the given start (on the screening
            speeds).
        local_starts: Space-filling starts in a box around the given start (a nested
            row's optimum is usually near the larger row's, and a zero stiffness there
            leaves its rest angle without a direction for the pattern search), and as
            many in the parameters of the couplings unused at the start, the others
            kept (:func:`unused_couplings`: the new coupling of a nested row).
        local_radius: Half width of that box in scaled parameters [0, 1].
        bound_starts: Starts screened without solving, by walking the start's gaits with
            their springs (around the start and over the box, and with an unused
            coupling half of them in its parameters); an upper bound on the optimal mean
            c_T, since springs change no constraint.
        bound_chosen: How many of the best of those are solved at every speed.
        continued: How many of the best screened points get speed continuation.
        polish: How many of the best points are then polished by L-BFGS-B (0: none; the
            pattern search that follows does the local work, docs/optimization.md).
        evaluations: Limit on mean-c_T evaluations of each polish.
        seed: Seed of the Sobol scrambling.
        weak_probes: Before the pattern search, switch a coupling unused (or weak) at
            the best point on weakly (:func:`unused_coupling_probes`) and start from the
            best probe if it is better (Table 3, lin. l_l + t_l: +1.1 % -> +0.5 % of the
            paper's).
            A larger row nested from such an optimum explores its weak coupling as an
            unused one (:data:`WEAK_COUPLING`).
    """

    starts: int = 64
    local_starts: int = 16
    local_radius: float = 0.1
    bound_starts: int = 512
    bound_chosen: int = 2
    continued: int = 3
    polish: int = 0
    evaluations: int = 30
    seed: int = 0
    weak_probes: bool = True


@dataclass
class GlobalSearchResult:
    """Outcome of :func:`global_search`.

    Attributes:
        beta: Best spring parameters found.
        value: Its mean c_T.
        history: ``(beta, mean c_T, stage)`` of every evaluated point in order.
        message: What was done.
    """

    beta: np.ndarray
    value: float
    history: list[tuple[list[float], float, str]] = field(default_factory=list)
    message: str = ""


def _sobol(dimension: int, seed: int, count: int) -> np.ndarray:
    """Scrambled Sobol points in the unit cube, shape (count, dimension).

    scipy.stats is imported here: it takes about 0.4 s, which every command would pay.
    """
    from scipy.stats import qmc

    return qmc.Sobol(dimension, scramble=True, seed=seed).random(count)


def space_filling_starts(topology: Topology, count: int, seed: int) -> np.ndarray:
    """``count`` starts in the parameter box, shape (count, d).

    Stiffnesses are log-uniform on [1, upper] N m/rad (clipped to the box), the other
    parameters uniform over their bounds.
    """
    d = len(topology.parameters)
    if count <= 0 or d == 0:
        return np.zeros((0, d))
    unit = _sobol(d, seed, count)
    lower, upper = topology.lower, topology.upper
    points = lower + unit * (upper - lower)
    for i, name in enumerate(topology.parameters):
        if name.startswith("k_"):
            low = max(lower[i], 1.0)
            points[:, i] = np.clip(low * (upper[i] / low) ** unit[:, i], lower[i], upper[i])
    return points


def unused_couplings(topology: Topology, start: np.ndarray, weak: float = 0.0) -> np.ndarray:
    """Mask of the parameters of the couplings that exert no torque at ``start``.

    A coupling (its parameters share a :attr:`Topology.coupling_tags` entry) whose
    stiffnesses are all zero at the start is unused there: its rest angle
    and exponents change nothing, so a local search from the start has no direction into
    it. A nested row starts so (the smaller row's optimum, the new coupling at zero).

    Args:
        topology: The spring topology.
        start: Its parameters.
        weak: Stiffnesses at most this fraction of their upper bounds count as zero.
    """
    tags = topology.coupling_tags
    unused = []
    for tag in tags:
        mine = [
            i
            for i, name in enumerate(topology.parameters)
            if name.startswith("k_") and tags[i] == tag
        ]
        unused.append(
            bool(mine) and all(float(start[i]) <= weak * float(topology.upper[i]) for i in mine)
        )
    return np.array(unused, dtype=bool)


#: A coupling whose stiffnesses are at most this fraction of their bounds at the start
#: counts as unused there for the starts in its parameters (a nested row's parent optimum
#: with a weak trunk-leg spring, lin. l_l + t_l, leaves the one-sided and power-law trunk-leg
#: springs of the larger rows as unexplored as a zero one does).
WEAK_COUPLING = 0.01
#: Fractions of its bound at which :func:`unused_coupling_probes` switches a stiffness on.
PROBE_STIFFNESS = (3e-3,)
#: Rest angles of an unused coupling probed, evenly over its bounds (the middle included).
PROBE_ANGLES = 9


def unused_coupling_probes(topology: Topology, beta: np.ndarray) -> np.ndarray:
    """Points that switch on, weakly, each coupling unused (or weak) at ``beta``.

    Such a coupling's rest angle gives a local search no direction while its stiffness is
    zero, and hardly any while it is weak (:data:`WEAK_COUPLING`; a small stiffness at the
    wrong angle only costs), so a search can end beside a better point: a weak spring at
    the right rest angle (lin. l_l + t_l: k_tl 2.4 at 2.17 rad against 22 at 3.09 rad).
    The probes set the rest angle over :data:`PROBE_ANGLES` values and the stiffnesses (all
    of them, and each alone, for one-sided stops) to :data:`PROBE_STIFFNESS` of their
    bounds, the rest at ``beta``. The
    caller solves them: the walked-gaits bound cannot rank them, since a weak spring pays
    off through another motion (at the optimum of lin. l_l + t_l every probe raises the
    bound, while k_tl = 15 N m/rad at the middle rest angle lowers the solved mean c_T by
    0.3 %).

    Returns:
        Shape (probes, parameters); no rows when every coupling is used.
    """
    beta = np.asarray(beta, dtype=float)
    unused, tags, names = (
        unused_couplings(topology, beta, WEAK_COUPLING),
        topology.coupling_tags,
        topology.parameters,
    )
    lower, upper = topology.lower, topology.upper
    probes = []
    for tag in dict.fromkeys(t for t, off in zip(tags, unused, strict=True) if off):
        mine = [i for i, t in enumerate(tags) if t == tag]
        angles = [i for i in mine if names[i].startswith("phi0")]
        stiff = [i for i in mine if names[i].startswith("k_")]
        subsets = [stiff] + ([[i] for i in stiff] if len(stiff) > 1 else [])
        # a coupling without a rest angle: its stiffnesses only
        rest = np.linspace(lower[angles[0]], upper[angles[0]], PROBE_ANGLES) if angles else [0.0]
        for angle in rest:
            for fraction in PROBE_STIFFNESS:
                for subset in subsets:
                    point = beta.copy()
                    if angles:
                        point[angles[0]] = angle
                    point[subset] = lower[subset] + fraction * (upper[subset] - lower[subset])
                    probes.append(point)
    return np.array(probes, dtype=float).reshape(-1, len(beta))


def subspace_starts(
    topology: Topology, start: np.ndarray, mask: np.ndarray, count: int, seed: int
) -> np.ndarray:
    """``count`` space-filling starts in the parameters ``mask``, the others at ``start``."""
    if count <= 0 or not mask.any():
        return np.zeros((0, len(start)))
    points = space_filling_starts(topology, count, seed)
    points[:, ~mask] = start[~mask]
    return points


def global_search(
    topology: Topology,
    evaluate: Callable[[list[np.ndarray], Any], list[Any]],
    screen: Callable[[list[np.ndarray], Any], list[Any]],
    mean_and_gradient: Callable[[Any], tuple[float, np.ndarray | None]],
    improve: Callable[[np.ndarray, Any], Any],
    start: np.ndarray,
    start_gaits: Any,
    options: GlobalSearchOptions | None = None,
    progress: Callable[[str], None] | None = None,
    bound: Callable[[list[np.ndarray]], list[float]] | None = None,
    extra_starts: Sequence[np.ndarray] = (),
) -> tuple[GlobalSearchResult, dict[tuple[float, ...], Any]]:
    """Minimize the mean c_T over beta from several starts.

    Args:
        topology: The spring topology (its bounds).
        evaluate: ``(betas, warm gaits) -> gaits per beta`` (the speed grid's solve).
        screen: The same on the screening speeds.
        mean_and_gradient: ``gaits -> (mean c_T, d mean / d beta or None)``.
        improve: ``(beta, gaits) -> better gaits`` (continuation over the speeds).
        start: The given start (generic, or a nested row's optimum).
        start_gaits: Its gaits (warm starts of the screening).
        options: Numbers of starts and polishes, evaluation limit, seed.
        progress: Status callback.
        bound: ``betas -> mean c_T of the start's gaits walked with them`` (no solve).
        extra_starts: Further informed starts (e.g. a combination of two smaller rows'
            optima), solved at every speed and continued like the best screened points.

    Returns:
        The result and the gaits of every evaluated beta (by rounded key).
    """
    options = options or GlobalSearchOptions()
    lower, upper = topology.lower, topology.upper
    span = upper - lower
    seen: dict[tuple[float, ...], Any] = {}
    history: list[tuple[list[float], float, str]] = []

    def key(beta: np.ndarray) -> tuple[float, ...]:
        return tuple(np.round(np.asarray(beta, float), 9).tolist())

    def record(beta: np.ndarray, gaits: Any, stage: str) -> float:
        seen[key(beta)] = gaits
        value, _ = mean_and_gradient(gaits)
        history.append((np.asarray(beta, float).tolist(), value, stage))
        if progress is not None:
            progress(f"{topology.name}: {stage} {np.round(beta, 4).tolist()} mean c_T {value:.5f}")
        return value

    start = np.clip(np.asarray(start, float), lower, upper)
    start_value = record(start, start_gaits, "start")

    def around(count: int, seed: int) -> np.ndarray:
        """``count`` Sobol points in the box of half width local_radius about the start."""
        unit = _sobol(len(start), seed, count)
        centre = (start - lower) / span
        return lower + np.clip(centre + (2.0 * unit - 1.0) * options.local_radius, 0, 1) * span

    unused = unused_couplings(topology, start, WEAK_COUPLING)
    raw = space_filling_starts(topology, options.starts, options.seed)
    if options.local_starts > 0 and len(start):
        raw = np.vstack([raw, around(options.local_starts, options.seed + 1)])
    # a coupling unused at the start: space-filling in its parameters, the rest at the start
    raw = np.vstack(
        [raw, subspace_starts(topology, start, unused, options.local_starts, options.seed + 4)]
    )
    candidates: list[np.ndarray] = [np.asarray(np.round(b, 9)) for b in raw]
    screening: dict[tuple[float, ...], float] = {}
    if candidates:
        for beta, gaits in zip(candidates, screen(candidates, start_gaits), strict=True):
            screening[key(beta)] = mean_and_gradient(gaits)[0]
        if progress is not None:
            progress(
                f"{topology.name}: screened {len(candidates)} starts, "
                f"best {min(screening.values()):.5f}"
            )
    chosen = sorted(candidates, key=lambda b: screening[key(b)])[: options.continued]
    if bound is not None and options.bound_starts > 0 and len(start):
        # around the start and over the box; with an unused coupling, half in its
        # parameters (powers of two keep the Sobol points balanced)
        part = options.bound_starts // (4 if unused.any() else 2)
        box = space_filling_starts(topology, part, options.seed + 3)
        near = around(part, options.seed + 2)
        sub = subspace_starts(
            topology, start, unused, options.bound_starts - 2 * part, options.seed + 5
        )
        pool = [np.asarray(np.round(b, 9)) for b in np.vstack([near, box, sub])]
        bounds = bound(pool)
        order = np.argsort(bounds)[: options.bound_chosen]
        if progress is not None:
            progress(
                f"{topology.name}: {len(pool)} starts bounded by the start's gaits, "
                f"best {bounds[order[0]]:.5f}"
            )
        chosen += [pool[i] for i in order if bounds[i] < start_value]
    chosen += [np.round(np.clip(np.asarray(b, float), lower, upper), 9) for b in extra_starts]
    if chosen:
        for beta, gaits in zip(chosen, evaluate(chosen, start_gaits), strict=True):
            record(beta, gaits, "full")

    def value_of(beta: np.ndarray) -> float:
        return mean_and_gradient(seen[key(beta)])[0]

    for beta in [start, *chosen]:
        record(beta, improve(beta, seen[key(beta)]), "continued")
    screened = sorted([start, *chosen], key=value_of)
    for rank, origin in enumerate(screened[: options.polish]):
        path = {"gaits": seen[key(origin)]}

        def fun(
            u: np.ndarray, path: dict[str, Any] = path, stage: str = f"polish {rank}"
        ) -> tuple[float, np.ndarray]:
            beta = np.round(lower + np.clip(u, 0.0, 1.0) * span, 9)
            gaits = seen.get(key(beta))
            if gaits is None:
                gaits = evaluate([beta], path["gaits"])[0]
                record(beta, gaits, stage)
            value, gradient = mean_and_gradient(gaits)
            if not np.isfinite(value) or gradient is None:
                return FAILED_VALUE, np.zeros_like(u)
            path["gaits"] = gaits
            return value, gradient * span

        from scipy.optimize import minimize  # imported on use: 0.4 s

        minimize(
            fun,
            (origin - lower) / span,
            jac=True,
            method="L-BFGS-B",
            bounds=[(0.0, 1.0)] * len(origin),
            options={"maxfun": options.evaluations, "ftol": 1e-7, "gtol": 1e-9},
        )
    best_key = min(seen, key=lambda k: mean_and_gradient(seen[k])[0])
    best = np.array(best_key)
    value = mean_and_gradient(seen[best_key])[0]
    message = (
        f"global search: {len(candidates)} space-filling starts screened "
        f"({options.local_starts} around the start), {options.bound_starts} bounded by "
        f"the start's gaits, "
        f"the best {len(chosen)} and the start solved at every speed and continued over "
        f"the speeds, {min(options.polish, len(screened))} polished with exact gradients, "
        f"{len(seen)} points evaluated"
    )
    return GlobalSearchResult(best, value, history, message), seen
