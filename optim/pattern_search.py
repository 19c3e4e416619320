"""Pattern search (Sec. 3.2): poll +-mesh along each coordinate, move to the best point,
halve the mesh when no poll point improves (by more than ``min_decrease``: the noisy mean
c_T otherwise takes many polls of gains below 1e-6), stop at TolMesh. Gradient free, for
the noisy mean cost of transport; all poll points of an iteration are evaluated as one
batch so the caller can run them in parallel.

Given a slope at the center (``slope``; the spring search has the exact derivative of the
mean c_T by the envelope theorem), the poll is ordered instead: the poll points are
evaluated in batches of ``batch``, steepest predicted descent first, and the search moves
to the best point of the first batch that improves. A poll that fails evaluates every
point as the complete poll does, so the mesh halves under the same condition; a poll that
succeeds usually costs one batch instead of ``2 d`` points.

With ``prune_mesh`` the slope also skips poll points: on a mesh at or below it, a point
whose predicted decrease ``-slope . (p - x)`` is below ``min_decrease`` is not evaluated
(to first order it cannot improve by more, and on such small meshes the first order
holds); when every point is skipped the mesh halves at no cost. Most of a run's failed
polls are on the smallest meshes, at an optimum (a 1e-5 mesh takes 15 halvings from 0.25,
each failed poll ``2 d`` points at every speed). With ``prune_ascent`` the larger meshes'
polls skip the points the slope predicts an increase by more than ``min_decrease`` for: a
poll of the descent half-space, about ``d`` points instead of ``2 d`` (the pruning of poll
directions by a gradient of Custodio and Vicente, SIAM J. Optim. 18, 2007); a coordinate
the slope does not decide (an unused coupling's rest angle) is polled both ways."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from hzdwalk.optim.exceptions import ConfigError


@dataclass(frozen=True)
class PatternSearchResult:
    """Outcome of :func:`pattern_search`.

    Attributes:
        x: Best point (original units).
        value: Objective at x.
        mesh: Final mesh size (scaled units).
        iterations: Polls performed.
        evaluations: Distinct points evaluated.
        history: ``(x, value, mesh)`` of each accepted center.
        success: The mesh fell below TolMesh (converged) rather than hitting a limit.
        message: How it ended.
    """

    x: np.ndarray
    value: float
    mesh: float
    iterations: int
    evaluations: int
    history: list[tuple[list[float], float, float]] = field(default_factory=list)
    success: bool = True
    message: str = ""


def pattern_search(
    objective: Callable[[Sequence[np.ndarray]], Sequence[float]],
    x0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    mesh: float = 0.25,
    tol_mesh: float = 1e-5,
    max_iterations: int = 1000,
    callback: Callable[[np.ndarray, float, float], None] | None = None,
    slope: Callable[[np.ndarray], np.ndarray | None] | None = None,
    batch: int = 2,
    min_decrease: float = 0.0,
    prune_mesh: float = 0.0,
    prune_ascent: bool = False,
) -> PatternSearchResult:
    """Minimize a function over a box by coordinate pattern search.

    Coordinates are scaled to [0, 1] over the box so that one mesh size fits all.

    Args:
        objective: Evaluates a batch of points (original units) -> values.
        x0: Start point inside the box.
        lower: Lower bounds.
        upper: Upper bounds (> lower).
        mesh: Initial mesh size (scaled units).
        tol_mesh: Stop when the mesh falls below this (Table 2: TolMesh = 1e-5).
        max_iterations: Limit on polls.
        callback: Called with ``(x, value, mesh)`` after each poll.
        slope: ``x -> d objective / d x`` at an evaluated point (original units; None:
            unknown there). Given, the poll is ordered by it (module docstring).
        batch: Poll points per batch of an ordered poll.
        min_decrease: A poll point improves only if it is lower than the center by more
            than this (objective units; 0: any decrease, the paper's rule).
        prune_mesh: On meshes at or below this (scaled units), skip the poll points whose
            decrease predicted by ``slope`` is below ``min_decrease`` (0: evaluate all).
        prune_ascent: On larger meshes, skip the poll points whose change predicted by
            ``slope`` is an increase by more than ``min_decrease``.
    """
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    if tol_mesh <= 0 or not np.isfinite(tol_mesh):
        raise ConfigError("tol_mesh", tol_mesh, "a finite number > 0")
    if mesh <= 0:
        raise ConfigError("mesh", mesh, "a number > 0")
    if not (np.isfinite(min_decrease) and min_decrease >= 0):
        raise ConfigError("min_decrease", min_decrease, "a finite number >= 0")
    if batch < 1:
        raise ConfigError("batch", batch, "an integer >= 1")
    if np.any(upper <= lower):
        raise ConfigError("bounds", [lower.tolist(), upper.tolist()], "upper > lower")
    span = upper - lower
    dim = len(x0)
    cache: dict[tuple[float, ...], float] = {}

    def to_x(u: np.ndarray) -> np.ndarray:
        return lower + u * span

    def evaluate(points: list[np.ndarray]) -> list[float]:
        keys = [tuple(np.round(p, 12)) for p in points]
        todo = [k for k in dict.fromkeys(keys) if k not in cache]
        if todo:
            for k, v in zip(todo, objective([to_x(np.array(k)) for k in todo]), strict=True):
                cache[k] = float(v) if np.isfinite(v) else np.inf
        return [cache[k] for k in keys]

    u = np.round(np.clip((np.asarray(x0, float) - lower) / span, 0.0, 1.0), 12)
    value = evaluate([u])[0]
    history = [(to_x(u).tolist(), value, mesh)]
    iterations = pruned = 0
    while mesh >= tol_mesh and iterations < max_iterations and dim > 0:
        iterations += 1
        polls = []
        for i in range(dim):
            for sign in (1.0, -1.0):
                p = u.copy()
                p[i] += sign * mesh
                if 0.0 <= p[i] <= 1.0:
                    polls.append(np.round(p, 12))
        moved = False
        gradient = None if slope is None else slope(to_x(u))
        change = None  # the change the slope predicts for each poll point
        if gradient is not None and np.all(np.isfinite(gradient)):
            change = [float(np.dot(gradient * span, p - u)) for p in polls]
            keep = [True] * len(polls)
            if mesh <= prune_mesh:
                keep = [-c >= min_decrease for c in change]
            elif prune_ascent:
                keep = [c <= min_decrease for c in change]
            pruned += keep.count(False)
            polls = [p for p, k in zip(polls, keep, strict=True) if k]
            change = [c for c, k in zip(change, keep, strict=True) if k]
        for group in _batches(polls, change, batch):
            values = evaluate(group)
            best = int(np.argmin(values))
            if values[best] < value - min_decrease:
                u, value, moved = group[best], values[best], True
                history.append((to_x(u).tolist(), value, mesh))
                break
        if not moved:
            mesh *= 0.5
        if callback is not None:
            callback(to_x(u), value, mesh)
    converged = mesh < tol_mesh or dim == 0
    return PatternSearchResult(
        x=to_x(u),
        value=value,
        mesh=mesh,
        iterations=iterations,
        evaluations=len(cache),
        history=history,
        success=converged and np.isfinite(value),
        message=("mesh below TolMesh" if converged else f"stopped after {iterations} polls")
        + (f" ({pruned} poll points skipped by the slope)" if pruned else ""),
    )


def _batches(
    polls: list[np.ndarray], change: list[float] | None, batch: int
) -> list[list[np.ndarray]]:
    """The poll points in the batches they are evaluated in: all at once without a
    slope (the complete poll), else by their predicted ``change``, the steepest descent
    first, ``batch`` at a time."""
    if not polls:
        return []
    if change is None:
        return [polls]
    ordered = [polls[i] for i in np.argsort(change, kind="stable")]
    return [ordered[i : i + batch] for i in range(0, len(ordered), batch)]
