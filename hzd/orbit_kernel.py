"""Compiled orbit with forward-mode derivatives (numba), the optimizers' hot path.

The same computation as :mod:`hzd.orbit_program` (completion, virtual constraints, zero
dynamics, state and forces, energies) for one gait, written as loops. Every quantity is a
*dual* array holding its value (index 0) and its derivatives along T - 1 seed directions
(indices 1..): the last axis of a point quantity (T,), the axis before the samples of a
grid quantity (..., T, N), so that the loops over the samples are innermost. One call
returns the values and the exact Jacobian (forward mode; at the kinks of the positive part
and of the guards the derivative of the branch taken, i.e. the almost-everywhere
derivative). With T = 1 it is the plain evaluation. The seeds say what the derivatives are
taken with respect to: the free gait parameters, or the spring parameters and the damping.

The stance dynamics are written in link angles (:func:`_geometry`): the bodies enter only
through the constant products of :func:`_link_masses`, so a sample costs a few products
per pair of links instead of a sum over the bodies, and a derivative direction costs the
local partial derivatives (formed once per sample) times its link-angle tangents.

Compiled once per machine into numba's cache, keyed by the contents of this file and of
the files that import it (:mod:`hzd.compiled_cache`).

The result is checked against the numpy program (and so against Pinocchio, through
:class:`robot.planar_chain.PlanarChain`) when a :class:`hzd.gait_program.GaitProgram` is
built, and in the tests against central differences.
"""

from __future__ import annotations

import math

import numpy as np

from hzdwalk.hzd.compiled_cache import compiled
from hzdwalk.hzd.kernel_layout import (
    CONSUMED,
    DELTA0,
    FLOQUET,
    SCALARS,
    SPAN,
    STEP_LENGTH,
    V0_MINUS,
)

TINY = 1e-12
MIN_SPAN = 1e-9
# Strict IEEE arithmetic (no fast-math flags): with reassociation or contraction (fused
# multiply-add) LLVM's choices depend on how a function was inlined and linked, and numba
# compiles in-process or loads from its cache depending on which process got there first;
# processes then disagreed in the last bits (measured: a fresh clone's test run, Dask
# workers against the process pool), so a search's path depended on where a solve ran.
# Division follows numpy (inf or NaN where no orbit exists, never an exception):
# ``error_model="numpy"``.


@compiled
def _mul(out, a, b):  # pragma: no cover - compiled
    """out = a b for duals (out may not alias a or b)."""
    a0, b0 = a[0], b[0]
    out[0] = a0 * b0
    for k in range(1, out.shape[0]):
        out[k] = a0 * b[k] + a[k] * b0


@compiled
def _matvec(out, M, x, accumulate):  # pragma: no cover - compiled
    """out (+)= M x for a constant matrix M (r, n) and duals x (n, T)."""
    r, n = M.shape
    T = x.shape[1]
    for i in range(r):
        if not accumulate:
            out[i, :] = 0.0
        for j in range(n):
            m = M[i, j]
            if m != 0.0:
                for k in range(T):
                    out[i, k] += m * x[j, k]


@compiled
def _links(q, rows, offsets, cos_, sin_):  # pragma: no cover - compiled
    """Dual cos and sin of the link angles phi = rows q + offsets; q (n, T)."""
    U, n = rows.shape
    T = q.shape[1]
    for u in range(U):
        phi0 = offsets[u]
        for i in range(n):
            phi0 += rows[u, i] * q[i, 0]
        c, s = math.cos(phi0), math.sin(phi0)
        cos_[u, 0], sin_[u, 0] = c, s
        for k in range(1, T):
            d = 0.0
            for i in range(n):
                d += rows[u, i] * q[i, k]
            cos_[u, k] = -s * d
            sin_[u, k] = c * d


@compiled
def _rotated(cos_, sin_, Dx, Dz, RDx, RDz):  # pragma: no cover - compiled
    """R(phi_u) D[p, u] as duals: RDx, RDz of shape (P, U, T)."""
    P, U = Dx.shape
    T = cos_.shape[1]
    for p in range(P):
        for u in range(U):
            for k in range(T):
                RDx[p, u, k] = Dx[p, u] * cos_[u, k] - Dz[p, u] * sin_[u, k]
                RDz[p, u, k] = Dx[p, u] * sin_[u, k] + Dz[p, u] * cos_[u, k]


@compiled
def _lu_factor(A, pivots):  # pragma: no cover - compiled
    """A (m, m) overwritten by its LU factors with partial pivoting (row swaps in pivots).

    Written out instead of ``np.linalg.solve``: numba's LAPACK binding took about 15 s of
    the kernel's first compilation, for systems of a few unknowns. A zero pivot (a
    singular impact system) gives inf or NaN, never an exception.
    """
    m = A.shape[0]
    for c in range(m):
        p = c
        for i in range(c + 1, m):
            if abs(A[i, c]) > abs(A[p, c]):
                p = i
        pivots[c] = p
        if p != c:
            for j in range(m):
                A[c, j], A[p, j] = A[p, j], A[c, j]
        for i in range(c + 1, m):
            A[i, c] /= A[c, c]
            f = A[i, c]
            if f != 0.0:
                for j in range(c + 1, m):
                    A[i, j] -= f * A[c, j]


@compiled
def _lu_solve(LU, pivots, X):  # pragma: no cover - compiled
    """X (m, r) overwritten by the solution of A X = X, A factored by :func:`_lu_factor`."""
    m, r = X.shape
    for c in range(m):  # the row swaps first: L's rows are in their final order
        p = pivots[c]
        if p != c:
            for j in range(r):
                X[c, j], X[p, j] = X[p, j], X[c, j]
    for c in range(m):
        for i in range(c + 1, m):
            f = LU[i, c]
            if f != 0.0:
                for j in range(r):
                    X[i, j] -= f * X[c, j]
    for c in range(m - 1, -1, -1):
        for j in range(r):
            acc = X[c, j]
            for k in range(c + 1, m):
                acc -= LU[c, k] * X[k, j]
            X[c, j] = acc / LU[c, c]


@compiled
def _impact(q, dq, rows, offsets, Dx, Dz, masses, rot, mass, swap):  # pragma: no cover
    """Plastic impact of foot 2 then relabeling (Eqs. 19-29), duals q, dq of shape (n, T).

    Returns the relabeled post-impact velocities (n, T) and the impulse (2, T).
    """
    U, n = rows.shape
    P = Dx.shape[0]
    B = P - 1
    T = q.shape[1]
    cos_, sin_ = np.empty((U, T)), np.empty((U, T))
    _links(q, rows, offsets, cos_, sin_)
    RDx, RDz = np.empty((P, U, T)), np.empty((P, U, T))
    _rotated(cos_, sin_, Dx, Dz, RDx, RDz)
    # Jacobians of every point: Jx[p, i] = -sum_u A[u, i] RDz[p, u], Jz = sum_u A RDx
    Jx, Jz = np.zeros((P, n, T)), np.zeros((P, n, T))
    for p in range(P):
        for u in range(U):
            for i in range(n):
                a = rows[u, i]
                if a != 0.0:
                    for k in range(T):
                        Jx[p, i, k] -= a * RDz[p, u, k]
                        Jz[p, i, k] += a * RDx[p, u, k]
    size = n + 2
    m_all = size + 2
    K = np.zeros((m_all, m_all, T))
    tmp = np.empty(T)
    for i in range(n):
        for j in range(n):
            K[2 + i, 2 + j, 0] = rot[i, j]
            for b in range(B):
                _mul(tmp, Jx[b, i], Jx[b, j])
                for k in range(T):
                    K[2 + i, 2 + j, k] += masses[b] * tmp[k]
                _mul(tmp, Jz[b, i], Jz[b, j])
                for k in range(T):
                    K[2 + i, 2 + j, k] += masses[b] * tmp[k]
    for i in range(n):
        for b in range(B):
            for k in range(T):
                K[0, 2 + i, k] += masses[b] * Jx[b, i, k]
                K[1, 2 + i, k] += masses[b] * Jz[b, i, k]
        for k in range(T):
            K[2 + i, 0, k] = K[0, 2 + i, k]
            K[2 + i, 1, k] = K[1, 2 + i, k]
            K[2 + i, size, k] = -Jx[P - 1, i, k]
            K[2 + i, size + 1, k] = -Jz[P - 1, i, k]
            K[size, 2 + i, k] = Jx[P - 1, i, k]
            K[size + 1, 2 + i, k] = Jz[P - 1, i, k]
    for r in range(2):
        K[r, r, 0] = mass
        K[r, size + r, 0] = -1.0
        K[size + r, r, 0] = 1.0
    # rhs = K[:size, 2:size] dq (a dual product), then K sol = rhs with dK sol0 moved over
    rhs = np.zeros((m_all, T))
    for r in range(size):
        for j in range(n):
            _mul(tmp, K[r, 2 + j], dq[j])
            for k in range(T):
                rhs[r, k] += tmp[k]
    LU = np.ascontiguousarray(K[:, :, 0])
    pivots = np.empty(m_all, np.int64)
    solution = np.empty((m_all, T))
    finite = np.all(np.isfinite(K)) and np.all(np.isfinite(rhs))
    if finite:
        _lu_factor(LU, pivots)
        first = np.empty((m_all, 1))  # contiguous like R below: one compiled _lu_solve
        first[:, 0] = rhs[:, 0]
        _lu_solve(LU, pivots, first)
        solution[:, 0] = first[:, 0]
    else:
        solution[:, :] = np.nan  # no orbit: the rows that read the impact become NaN
    sol0 = solution[:, 0].copy()
    if T > 1 and finite:
        R = np.empty((m_all, T - 1))
        for r in range(m_all):
            for k in range(1, T):
                acc = rhs[r, k]
                for c in range(m_all):
                    acc -= K[r, c, k] * sol0[c]
                R[r, k - 1] = acc
        _lu_solve(LU, pivots, R)
        solution[:, 1:] = R
    dq_plus = np.empty((n, T))
    for i in range(n):
        dq_plus[i] = solution[2 + swap[i]]
    impulse = np.empty((2, T))
    impulse[0] = solution[size]
    impulse[1] = solution[size + 1]
    return dq_plus, impulse


@compiled
def _complete(
    free, theta_minus, H, H_inv, swap, theta_row, rows, offsets, Dx, Dz, masses, rot, mass
):  # pragma: no cover - compiled
    """Impact-invariant alpha (n_J, n_alpha + 1, T) and theta+ (T,) (Eqs. 49-50)."""
    n_J, n_free, T = free.shape
    n = n_J + 1
    degree = n_free + 1
    y = np.empty((n, T))
    for j in range(n_J):
        y[j] = free[j, n_free - 1]
    y[n_J] = theta_minus
    q_minus = np.empty((n, T))
    _matvec(q_minus, H_inv, y, False)
    swapped = np.empty((n, T))
    for i in range(n):
        swapped[i] = q_minus[swap[i]]
    start = np.empty((n, T))
    _matvec(start, H, swapped, False)
    theta_plus = start[n_J].copy()
    span = theta_minus - theta_plus
    if abs(span[0]) <= MIN_SPAN:
        span[:] = 0.0
        span[0] = MIN_SPAN
    slope = np.empty((n, T))
    for j in range(n_J):
        diff = degree * (free[j, n_free - 1] - free[j, n_free - 2])
        slope[j, 0] = diff[0] / span[0]
        for k in range(1, T):
            slope[j, k] = (diff[k] - slope[j, 0] * span[k]) / span[0]
    slope[n_J] = 0.0
    slope[n_J, 0] = 1.0
    direction = np.empty((n, T))
    _matvec(direction, H_inv, slope, False)
    dq_plus, _ = _impact(q_minus, direction, rows, offsets, Dx, Dz, masses, rot, mass, swap)
    rate = np.zeros(T)
    for i in range(n):
        for k in range(T):
            rate[k] += theta_row[i] * dq_plus[i, k]
    if abs(rate[0]) <= TINY:
        rate[:] = 0.0
        rate[0] = TINY
    # factor = span / (n_alpha rate)
    factor = np.empty(T)
    factor[0] = span[0] / degree / rate[0]
    for k in range(1, T):
        factor[k] = (span[k] / degree - factor[0] * rate[k]) / rate[0]
    alpha = np.empty((n_J, degree + 1, T))
    tmp = np.empty(T)
    for j in range(n_J):
        alpha[j, 0] = start[j]
        _mul(tmp, factor, dq_plus[j])
        alpha[j, 1] = start[j] + tmp
        for m in range(n_free):
            alpha[j, 2 + m] = free[j, m]
    return alpha, theta_plus


# ------------------------------------------------------------- grid helpers
# Grid duals have shape (..., T, N): the value (row 0) and the derivative directions
# (rows 1..), each a contiguous row over the N samples, so that the loops over the samples
# are innermost and vectorized. Helpers write the derivative rows before the value row, so
# that ``out`` may be one of the inputs.
@compiled
def _g_mul(out, a, b, sign, accumulate):  # pragma: no cover - compiled
    """out (+)= sign a b for grid duals a, b (T, N)."""
    T, N = a.shape
    for k in range(1, T):
        for i in range(N):
            d = sign * (a[0, i] * b[k, i] + a[k, i] * b[0, i])
            out[k, i] = out[k, i] + d if accumulate else d
    for i in range(N):
        v = sign * a[0, i] * b[0, i]
        out[0, i] = out[0, i] + v if accumulate else v


@compiled
def _g_mul_point(out, a, b, accumulate):  # pragma: no cover - compiled
    """out (+)= a b for a grid dual a (T, N) and a point dual b (T,)."""
    T, N = a.shape
    b0 = b[0]
    for k in range(1, T):
        bk = b[k]
        for i in range(N):
            d = a[0, i] * bk + a[k, i] * b0
            out[k, i] = out[k, i] + d if accumulate else d
    for i in range(N):
        v = a[0, i] * b0
        out[0, i] = out[0, i] + v if accumulate else v


@compiled
def _g_inverse(out, a):  # pragma: no cover - compiled
    """out = 1 / a for a grid dual a (T, N)."""
    T, N = a.shape
    inv = np.empty(N)
    for i in range(N):
        inv[i] = 1.0 / a[0, i]
    for k in range(1, T):
        for i in range(N):
            out[k, i] = -a[k, i] * inv[i] * inv[i]
    out[0, :] = inv


@compiled
def _bezier_grid(alpha, B0, B1, B2, Y, Ys, Yss, moves):  # pragma: no cover - compiled
    """Y[j] = alpha[j] B for the transposed Bernstein matrices B0, B1, B2 (n_alpha + 1, N).

    A seed direction of a free coefficient reaches only that coefficient: zero
    coefficients are skipped (alpha_0, alpha_1 reach every direction, by the completion),
    and a joint's rows along a direction that does not move them (``moves[j, k]``
    False) are left unwritten.
    """
    n_J, D, T = alpha.shape
    N = B0.shape[1]
    for j in range(n_J):
        for k in range(T):
            if k > 0 and not moves[j, k]:
                continue
            assign = True  # the first term is written, not added to zeros
            for m in range(D):
                a = alpha[j, m, k]
                if a == 0.0:
                    continue
                b0, b1, b2 = B0[m], B1[m], B2[m]
                if assign:
                    for i in range(N):
                        Y[j, k, i] = b0[i] * a
                        Ys[j, k, i] = b1[i] * a
                        Yss[j, k, i] = b2[i] * a
                    assign = False
                else:
                    for i in range(N):
                        Y[j, k, i] += b0[i] * a
                        Ys[j, k, i] += b1[i] * a
                        Yss[j, k, i] += b2[i] * a
            if assign:
                for i in range(N):
                    Y[j, k, i] = Ys[j, k, i] = Yss[j, k, i] = 0.0


@compiled
def _g_matvec(out, M, x, moves):  # pragma: no cover - compiled
    """out (r, T, N) = M (r, n) x (n, T, N) for a constant matrix M (zeros skipped).

    Along direction k >= 1 the rows j of x with ``moves[j, k]`` False are zero and
    skipped; an ``out`` of one row (T = 1) gets the values only.
    """
    r, n = M.shape
    T, N = out.shape[1], out.shape[2]
    for a in range(r):
        for k in range(T):
            assign = True  # the first term is written, not added to zeros
            for j in range(n):
                m = M[a, j]
                if m == 0.0 or (k > 0 and not moves[j, k]):
                    continue
                if assign:
                    for i in range(N):
                        out[a, k, i] = m * x[j, k, i]
                    assign = False
                else:
                    for i in range(N):
                        out[a, k, i] += m * x[j, k, i]
            if assign:
                for i in range(N):
                    out[a, k, i] = 0.0


@compiled
def _g_spring(phi, k_plus, k_minus, nu_plus, nu_minus, out):  # pragma: no cover
    """Torque law of Eq. 37 on a grid: -k+ d^nu+ (d >= 0), k- |d|^nu- (d < 0).

    ``|d|^nu`` has the derivative nu |d|^(nu - 1) and, in nu, |d|^nu log |d|; at d = 0
    both are taken as their limits for nu > 1 (0; nu = 1: the slope k).
    """
    T, N = phi.shape
    plus = np.empty(N, dtype=np.bool_)
    power, slope, log_power = np.empty(N), np.empty(N), np.empty(N)
    for i in range(N):
        d0 = phi[0, i]
        plus[i] = d0 >= 0.0
        nu0 = nu_plus[0] if plus[i] else nu_minus[0]
        magnitude = abs(d0)
        if magnitude > 0.0:
            power[i] = magnitude if nu0 == 1.0 else magnitude**nu0
            slope[i] = nu0 * power[i] / magnitude
            log_power[i] = power[i] * math.log(magnitude) if T > 1 else 0.0
        else:
            power[i] = 0.0
            slope[i] = 1.0 if nu0 == 1.0 else 0.0
            log_power[i] = 0.0
    for k in range(1, T):
        pk, ok = phi[k], out[k]
        for i in range(N):
            if plus[i]:  # sign -1, direction +1
                ok[i] = -(
                    k_plus[k] * power[i]
                    + k_plus[0] * (slope[i] * pk[i] + log_power[i] * nu_plus[k])
                )
            else:  # sign +1, direction -1
                ok[i] = k_minus[k] * power[i] + k_minus[0] * (
                    -slope[i] * pk[i] + log_power[i] * nu_minus[k]
                )
    for i in range(N):
        out[0, i] = -k_plus[0] * power[i] if plus[i] else k_minus[0] * power[i]


@compiled
def _g_cumulative(out, values, span, s):  # pragma: no cover - compiled
    """Running trapezoid over theta = theta+ + s span of grid duals values (T, N)."""
    T, N = values.shape
    v0 = values[0]
    for k in range(1, T):
        vk, ok = values[k], out[k]
        ok[0] = 0.0
        for i in range(1, N):
            ds = s[i] - s[i - 1]
            ok[i] = ok[i - 1] + ds * (
                0.5 * (v0[i] + v0[i - 1]) * span[k] + 0.5 * (vk[i] + vk[i - 1]) * span[0]
            )
    o0 = out[0]
    o0[0] = 0.0
    for i in range(1, N):
        o0[i] = o0[i - 1] + 0.5 * (v0[i] + v0[i - 1]) * (s[i] - s[i - 1]) * span[0]


@compiled
def _link_masses(Dx, Dz, masses):  # pragma: no cover - compiled
    """Mass-weighted products of the bodies' link vectors (constants of the robot).

    With R(phi) the rotation in the x-z plane and E = R(pi/2), the mass matrix of the
    link angles is ``M_uw = cos(phi_w - phi_u) A_uw + sin(phi_w - phi_u) G_uw`` with
    ``A_uw = sum_b m_b D_bu . D_bw`` and ``G_uw = sum_b m_b D_bu^T E D_bw``; ``a_u, b_u``
    are the mass-weighted x and z sums of the link vectors (``sum_b m_b R(phi_u) D_bu =
    R(phi_u) (a_u, b_u)``).
    """
    P, U = Dx.shape
    A, G = np.zeros((U, U)), np.zeros((U, U))
    a, b = np.zeros(U), np.zeros(U)
    for body in range(P - 1):
        m = masses[body]
        for u in range(U):
            a[u] += m * Dx[body, u]
            b[u] += m * Dz[body, u]
            for w in range(U):
                A[u, w] += m * (Dx[body, u] * Dx[body, w] + Dz[body, u] * Dz[body, w])
                G[u, w] += m * (Dz[body, u] * Dx[body, w] - Dx[body, u] * Dz[body, w])
    return A, G, a, b


@compiled
def _moving(x, k):  # pragma: no cover - compiled
    """Whether the grid dual x (n, T, N) has a nonzero tangent along direction k."""
    for j in range(x.shape[0]):
        for i in range(x.shape[2]):
            if x[j, k, i] != 0.0:
                return True
    return False


@compiled
def _link_tangents(out, rows, x, k, moving):  # pragma: no cover - compiled
    """out (U, N) = rows x[:, k] (zeros where x does not move along direction k)."""
    U, n = rows.shape
    N = out.shape[1]
    for u in range(U):
        assign = True
        if moving:
            for j in range(n):
                w = rows[u, j]
                if w == 0.0:
                    continue
                if assign:
                    for i in range(N):
                        out[u, i] = w * x[j, k, i]
                    assign = False
                else:
                    for i in range(N):
                        out[u, i] += w * x[j, k, i]
        if assign:
            for i in range(N):
                out[u, i] = 0.0


@compiled
def _geometry(
    q, sig, sig2, rows, offsets, Dx, Dz, masses, rot, momentum_row, gravity, mass, out
):  # pragma: no cover - compiled
    """Stance geometry and dynamics along the constraints, in link angles.

    The bodies enter through the link-angle mass matrix ``M(phi)`` (:func:`_link_masses`)
    and ``N = dM / d(phi_w - phi_u)``: with link angles ``phi = rows q + offsets`` and their
    rates ``rho = rows sigma``, ``kappa = rows sigma'``, the momentum and curvature forces
    are ``p_m = M rho``, ``p_k = M kappa + N rho^2`` and gravity ``p_g,u = g (R(phi_u)
    (a_u, b_u))_x``; the generalized forces are ``rows^T p + rot (sigma, sigma')``. The
    values are computed sample by sample, together with the local partial derivatives of
    every output; the derivative directions are then these partials times the link-angle
    tangents, direction by direction over all samples.

    Args:
        q, sig, sig2: q, dq/dtheta, d2q/dtheta2 as grid duals (n, T, N).
        out: (Ms, K, Gf (n, T, N); com_x, gain, com_rate_z (T, N); body_v, body_c, foot,
            swing_rate (2, T, N)) written in place: M sigma, the curvature and gravity
            forces, the CoM x, (M sigma)_theta, d z_CoM / dtheta, the mass-weighted body
            velocities and curvatures, the swing-foot position and its rate.
    """
    Ms, K, Gf, com_x, gain, com_rate_z, body_v, body_c, foot, swing_rate = out
    U, n = rows.shape
    T, N = q.shape[1], q.shape[2]
    A, G, a, b = _link_masses(Dx, Dz, masses)
    fx_, fz_ = Dx[Dx.shape[0] - 1], Dz[Dz.shape[0] - 1]
    # the values, each step over all samples (innermost, vectorized); what the
    # directions read: (U, N) and (U, U, N)
    rho0, kap0 = np.empty((U, N)), np.empty((U, N))
    ex, ez, fx, fz = np.empty((U, N)), np.empty((U, N)), np.empty((U, N)), np.empty((U, N))
    M, Nm = np.empty((U, U, N)), np.empty((U, U, N))
    phi, co, si = np.empty((U, N)), np.empty((U, N)), np.empty((U, N))
    pm, pk = np.empty((U, N)), np.empty((U, N))
    for u in range(U):
        p0, r0, k0 = phi[u], rho0[u], kap0[u]
        p0[:] = offsets[u]
        r0[:] = 0.0
        k0[:] = 0.0
        for j in range(n):
            w = rows[u, j]
            qj, sj, s2j = q[j, 0], sig[j, 0], sig2[j, 0]
            for i in range(N):
                p0[i] += w * qj[i]
                r0[i] += w * sj[i]
                k0[i] += w * s2j[i]
    for u in range(U):  # the only calls per sample: cos and sin of the link angles
        for i in range(N):
            co[u, i], si[u, i] = math.cos(phi[u, i]), math.sin(phi[u, i])
    for u in range(U):
        c_u, s_u = co[u], si[u]
        for i in range(N):
            ex[u, i] = a[u] * c_u[i] - b[u] * s_u[i]
            ez[u, i] = a[u] * s_u[i] + b[u] * c_u[i]
            fx[u, i] = fx_[u] * c_u[i] - fz_[u] * s_u[i]
            fz[u, i] = fx_[u] * s_u[i] + fz_[u] * c_u[i]
    for u in range(U):
        for w in range(U):
            m_uw, n_uw = M[u, w], Nm[u, w]
            if w == u:
                m_uw[:] = A[u, w]
                n_uw[:] = 0.0
                continue
            a_uw, g_uw = A[u, w], G[u, w]
            c_u, s_u, c_w, s_w = co[u], si[u], co[w], si[w]
            for i in range(N):
                cd = c_w[i] * c_u[i] + s_w[i] * s_u[i]
                sd = s_w[i] * c_u[i] - c_w[i] * s_u[i]
                m_uw[i] = cd * a_uw + sd * g_uw
                n_uw[i] = cd * g_uw - sd * a_uw
    for u in range(U):
        pm_u, pk_u = pm[u], pk[u]
        pm_u[:] = 0.0
        pk_u[:] = 0.0
        for w in range(U):
            m_uw, n_uw, r_w, k_w = M[u, w], Nm[u, w], rho0[w], kap0[w]
            for i in range(N):
                r = r_w[i]
                pm_u[i] += m_uw[i] * r
                pk_u[i] += m_uw[i] * k_w[i] + n_uw[i] * r * r
    g0 = gain[0]
    g0[:] = 0.0
    for j in range(n):
        ms, kk, gf = Ms[j, 0], K[j, 0], Gf[j, 0]
        ms[:] = 0.0
        kk[:] = 0.0
        gf[:] = 0.0
        for u in range(U):
            w = rows[u, j]
            pm_u, pk_u, ex_u = pm[u], pk[u], ex[u]
            for i in range(N):
                ms[i] += w * pm_u[i]
                kk[i] += w * pk_u[i]
                gf[i] += w * gravity * ex_u[i]
        for c in range(n):
            r = rot[j, c]
            sc, s2c = sig[c, 0], sig2[c, 0]
            for i in range(N):
                ms[i] += r * sc[i]
                kk[i] += r * s2c[i]
        w = momentum_row[j]
        for i in range(N):
            g0[i] += w * ms[i]
    cx, crz = com_x[0], com_rate_z[0]
    bvx, bvz, bcx, bcz = body_v[0, 0], body_v[1, 0], body_c[0, 0], body_c[1, 0]
    ftx, ftz, srx, srz = foot[0, 0], foot[1, 0], swing_rate[0, 0], swing_rate[1, 0]
    for arr in (cx, bvx, bvz, bcx, bcz, ftx, ftz, srx, srz):
        arr[:] = 0.0
    for u in range(U):
        r_u, k_u, ex_u, ez_u, fx_u, fz_u = rho0[u], kap0[u], ex[u], ez[u], fx[u], fz[u]
        for i in range(N):
            r, kp, e_x, e_z = r_u[i], k_u[i], ex_u[i], ez_u[i]
            cx[i] += e_x
            bvx[i] -= r * e_z
            bvz[i] += r * e_x
            bcx[i] -= kp * e_z + r * r * e_x
            bcz[i] += kp * e_x - r * r * e_z
            ftx[i] += fx_u[i]
            ftz[i] += fz_u[i]
            srx[i] -= r * fz_u[i]
            srz[i] += r * fx_u[i]
    for i in range(N):
        crz[i] = bvz[i] / mass
        cx[i] /= mass
    if T == 1:
        return
    # local partial derivatives of p_m = M rho and p_k = M kappa + N rho^2 in rho and phi
    # (M_uw and N_uw depend on phi_w - phi_u: the diagonal takes minus the row's sum)
    P_phi, K_rho, K_phi = np.empty((U, U, N)), np.empty((U, U, N)), np.zeros((U, U, N))
    for u in range(U):
        for w in range(U):
            for i in range(N):
                r = rho0[w, i]
                P_phi[u, w, i] = r * Nm[u, w, i]
                K_rho[u, w, i] = 2.0 * r * Nm[u, w, i]
                if w != u:
                    K_phi[u, w, i] = kap0[w, i] * Nm[u, w, i] - r * r * M[u, w, i]
        for w in range(U):
            if w != u:
                for i in range(N):
                    P_phi[u, u, i] -= P_phi[u, w, i]
                    K_phi[u, u, i] -= K_phi[u, w, i]
    # Per direction: arrays are indexed in place, no views (a view per row and direction
    # costs a reference count each); each sum's first term is written, not added to zeros.
    # A tangent that is zero along a direction (q, q' or q'': the local seeds move one
    # each) is skipped with every term it enters.
    d_phi, d_rho, d_kap = np.empty((U, N)), np.empty((U, N)), np.empty((U, N))
    d_pm, d_pk = np.empty((U, N)), np.empty((U, N))
    for k in range(1, T):
        phi_moves, rho_moves, kap_moves = _moving(q, k), _moving(sig, k), _moving(sig2, k)
        if not (phi_moves or rho_moves or kap_moves):
            for output in (com_x, gain, com_rate_z):
                output[k, :] = 0.0
            for output in (Ms, K, Gf, body_v, body_c, foot, swing_rate):
                output[:, k, :] = 0.0
            continue
        # link-angle tangents of this direction
        _link_tangents(d_phi, rows, q, k, phi_moves)
        _link_tangents(d_rho, rows, sig, k, rho_moves)
        _link_tangents(d_kap, rows, sig2, k, kap_moves)
        for u in range(U):
            pm_first, pk_first = True, True
            for w in range(U):
                if rho_moves:
                    for i in range(N):
                        d = M[u, w, i] * d_rho[w, i]
                        d_pm[u, i] = d if pm_first else d_pm[u, i] + d
                    for i in range(N):
                        d = K_rho[u, w, i] * d_rho[w, i]
                        d_pk[u, i] = d if pk_first else d_pk[u, i] + d
                    pm_first = pk_first = False
                if phi_moves:
                    for i in range(N):
                        d = P_phi[u, w, i] * d_phi[w, i]
                        d_pm[u, i] = d if pm_first else d_pm[u, i] + d
                    for i in range(N):
                        d = K_phi[u, w, i] * d_phi[w, i]
                        d_pk[u, i] = d if pk_first else d_pk[u, i] + d
                    pm_first = pk_first = False
                if kap_moves:
                    for i in range(N):
                        d = M[u, w, i] * d_kap[w, i]
                        d_pk[u, i] = d if pk_first else d_pk[u, i] + d
                    pk_first = False
            if pm_first:
                d_pm[u, :] = 0.0
            if pk_first:
                d_pk[u, :] = 0.0
        gain_assign = True
        for j in range(n):
            assign = True
            for u in range(U):
                w = rows[u, j]
                if w == 0.0:
                    continue
                if assign:
                    for i in range(N):
                        Ms[j, k, i] = w * d_pm[u, i]
                        K[j, k, i] = w * d_pk[u, i]
                        Gf[j, k, i] = -(w * gravity * ez[u, i] * d_phi[u, i])
                    assign = False
                else:
                    for i in range(N):
                        Ms[j, k, i] += w * d_pm[u, i]
                        K[j, k, i] += w * d_pk[u, i]
                        Gf[j, k, i] -= w * gravity * ez[u, i] * d_phi[u, i]
            if assign:
                for i in range(N):
                    Ms[j, k, i] = K[j, k, i] = Gf[j, k, i] = 0.0
            for c in range(n):
                r = rot[j, c]
                if r != 0.0 and rho_moves:
                    for i in range(N):
                        Ms[j, k, i] += r * sig[c, k, i]
                if r != 0.0 and kap_moves:
                    for i in range(N):
                        K[j, k, i] += r * sig2[c, k, i]
            w = momentum_row[j]
            if w == 0.0:
                continue
            if gain_assign:
                for i in range(N):
                    gain[k, i] = w * Ms[j, k, i]
                gain_assign = False
            else:
                for i in range(N):
                    gain[k, i] += w * Ms[j, k, i]
        if gain_assign:
            for i in range(N):
                gain[k, i] = 0.0
        # the bodies' sums, one output per loop (a loop writing several arrays is not
        # vectorized); the first link writes, the others add; an output whose tangents
        # do not move is zero
        first_order = phi_moves or rho_moves
        for u in range(U):
            add = u > 0
            if phi_moves or not add:
                for i in range(N):
                    d = -(ez[u, i] * d_phi[u, i]) if phi_moves else 0.0
                    com_x[k, i] = com_x[k, i] + d if add else d
                for i in range(N):
                    d = -(fz[u, i] * d_phi[u, i]) if phi_moves else 0.0
                    foot[0, k, i] = foot[0, k, i] + d if add else d
                for i in range(N):
                    d = fx[u, i] * d_phi[u, i] if phi_moves else 0.0
                    foot[1, k, i] = foot[1, k, i] + d if add else d
            if first_order or not add:
                for i in range(N):
                    d = -(ez[u, i] * d_rho[u, i] + rho0[u, i] * ex[u, i] * d_phi[u, i])
                    body_v[0, k, i] = body_v[0, k, i] + d if add else d
                for i in range(N):
                    d = ex[u, i] * d_rho[u, i] - rho0[u, i] * ez[u, i] * d_phi[u, i]
                    body_v[1, k, i] = body_v[1, k, i] + d if add else d
                for i in range(N):
                    d = -(fz[u, i] * d_rho[u, i] + rho0[u, i] * fx[u, i] * d_phi[u, i])
                    swing_rate[0, k, i] = swing_rate[0, k, i] + d if add else d
                for i in range(N):
                    d = fx[u, i] * d_rho[u, i] - rho0[u, i] * fz[u, i] * d_phi[u, i]
                    swing_rate[1, k, i] = swing_rate[1, k, i] + d if add else d
            for i in range(N):
                r, kp, e_x, e_z = rho0[u, i], kap0[u, i], ex[u, i], ez[u, i]
                d = -e_z * d_kap[u, i] - 2.0 * r * e_x * d_rho[u, i]
                d += (r * r * e_z - kp * e_x) * d_phi[u, i]
                body_c[0, k, i] = body_c[0, k, i] + d if add else d
            for i in range(N):
                r, kp, e_x, e_z = rho0[u, i], kap0[u, i], ex[u, i], ez[u, i]
                d = e_x * d_kap[u, i] - 2.0 * r * e_z * d_rho[u, i]
                d -= (kp * e_z + r * r * e_x) * d_phi[u, i]
                body_c[1, k, i] = body_c[1, k, i] + d if add else d
        for i in range(N):
            com_x[k, i] /= mass
            com_rate_z[k, i] = body_v[1, k, i] / mass


@compiled
def _combine(out, local, Y, Ys, Yss, moves, rate, start):  # pragma: no cover - compiled
    """Directions of a sample-local output from its local partial derivatives.

    Args:
        out: The output (r, T, N): its value row is copied, its directions written.
        local: The same output along the local seeds (r, 3 n, N) of :func:`_local_geometry`
            (or (r, 1, N): values only, no direction moves the virtual constraints).
        Y, Ys, Yss: The virtual constraints' directions (n, T, N).
        moves: (n, T): whether row j of the virtual constraints moves along direction k.
        rate: The directions of theta_dot (T, N), the last local seed.
        start: The first sample written (the samples before it are left unwritten).
    """
    r, T, N = out.shape
    n = Y.shape[0]
    C = local.shape[1]
    # which local partials are not zero (most outputs do not read y', y'' or theta_dot)
    used = np.zeros((r, C), dtype=np.bool_)
    for a in range(r):
        for c in range(1, C):
            for i in range(start, N):
                if local[a, c, i] != 0.0:
                    used[a, c] = True
                    break
    for a in range(r):
        for i in range(start, N):
            out[a, 0, i] = local[a, 0, i]
        for k in range(1, T):
            assign = True
            for j in range(n + 1 if C > 1 else 0):
                if j < n and not moves[j, k]:
                    continue
                for v in range(3 if j < n - 1 else 1):
                    c = 1 + 3 * j + v if j < n else C - 1
                    if not used[a, c]:
                        continue
                    source = rate if j == n else (Y if v == 0 else (Ys if v == 1 else Yss))[j]
                    if assign:
                        for i in range(start, N):
                            out[a, k, i] = local[a, c, i] * source[k, i]
                        assign = False
                    else:
                        for i in range(start, N):
                            out[a, k, i] += local[a, c, i] * source[k, i]
            if assign:
                for i in range(start, N):
                    out[a, k, i] = 0.0


@compiled
def _local_geometry(
    q,
    sig,
    sig2,
    H_inv,
    moves,
    rows,
    offsets,
    Dx,
    Dz,
    masses,
    rot,
    momentum_row,
    gravity,
    mass,
):  # pragma: no cover - compiled
    """:func:`_geometry` along the local seeds, from which every direction follows.

    Every output of the geometry at a sample depends on that sample's virtual constraints
    only: (y_j, y_j', y_j'') per joint and theta; the dynamics downstream add theta_dot.
    So they run once along these 3 n local seeds (constant over the samples; the last,
    theta_dot, is zero here), and a direction's tangents are the partials times the
    direction's tangents of the seeds (:func:`_combine`): by the chain rule the same
    derivative, for 3 n - 1 directions of the geometry instead of T - 1, and a direction
    that moves one joint's coefficients only (most free parameters) costs that joint's
    terms. With no direction moving the constraints, the values only (one seed row).

    Args:
        q, sig, sig2: q and its first two derivatives in theta, values in row 0.
        moves: (n, T): whether row j of the virtual constraints moves along direction k.
        The rest: as :func:`_geometry`.

    Returns:
        ``(q, sig)`` along the local seeds (n, C, N) and :func:`_geometry`'s outputs.
    """
    n, N = q.shape[0], q.shape[2]
    n_J = n - 1
    C = 3 * n if np.any(moves) else 1
    local_q, local_s, local_s2 = np.zeros((n, C, N)), np.zeros((n, C, N)), np.zeros((n, C, N))
    for i in range(n):
        local_q[i, 0] = q[i, 0]
        local_s[i, 0] = sig[i, 0]
        local_s2[i, 0] = sig2[i, 0]
        if C == 1:
            continue
        for j in range(n_J):
            local_q[i, 1 + 3 * j] = H_inv[i, j]
            local_s[i, 2 + 3 * j] = H_inv[i, j]
            local_s2[i, 3 + 3 * j] = H_inv[i, j]
        local_q[i, 1 + 3 * n_J] = H_inv[i, n_J]
    local = (
        np.empty((n, C, N)),
        np.empty((n, C, N)),
        np.empty((n, C, N)),
        np.empty((C, N)),
        np.empty((C, N)),
        np.empty((C, N)),
        np.empty((2, C, N)),
        np.empty((2, C, N)),
        np.empty((2, C, N)),
        np.empty((2, C, N)),
    )
    _geometry(
        local_q,
        local_s,
        local_s2,
        rows,
        offsets,
        Dx,
        Dz,
        masses,
        rot,
        momentum_row,
        gravity,
        mass,
        local,
    )
    return local_q, local_s, local


@compiled
def _dynamics(
    theta_dot, geometry, q, sig, springs, damping, spring_weights, c_stat, weight
):  # pragma: no cover - compiled
    """Accelerations, motor torques, ground force, swing-foot velocity and motor power
    (Eqs. 58-60, 5, 17) as grid duals; every output is local in the samples.

    Args:
        theta_dot: (T, N); geometry: :func:`_geometry`'s outputs; q, sig: (n, T, N).
        springs, damping: As :func:`orbit_duals`'s, with T directions.

    Returns:
        ``(ground_force (2, T, N), swing_velocity (2, T, N), power (n_J, T, N))``, the
        power ``c_stat u^2 + u dq_J`` of each motor.
    """
    Ms, K, Gf, _, _, _, body_v, body_c, _, swing_rate = geometry
    n, T, N = Ms.shape
    n_J = n - 1
    rate_sq1 = np.empty((T, N))
    _g_mul(rate_sq1, theta_dot, theta_dot, 1.0, False)
    numer = np.empty((T, N))
    _g_mul(numer, rate_sq1, K[n_J], 1.0, False)
    numer += Gf[n_J]
    theta_ddot = np.empty((T, N))
    m_theta = Ms[n_J]
    for k in range(1, T):
        for i in range(N):
            m0 = m_theta[0, i]
            theta_ddot[k, i] = (-numer[k, i] + numer[0, i] / m0 * m_theta[k, i]) / m0
    for i in range(N):
        theta_ddot[0, i] = -numer[0, i] / m_theta[0, i]
    dq = np.empty((n_J, T, N))
    for j in range(n_J):
        _g_mul(dq[j], sig[j], theta_dot, 1.0, False)
    torque = np.empty((n_J, T, N))
    for j in range(n_J):
        _g_mul(torque[j], Ms[j], theta_ddot, 1.0, False)
        _g_mul(torque[j], K[j], rate_sq1, 1.0, True)
        torque[j] += Gf[j]
        _g_mul_point(torque[j], dq[j], damping, True)  # u = tau - passive, passive = -d dq
    angle = np.empty((T, N))
    law = np.empty((T, N))
    for c in range(springs.shape[0]):
        for r in range(spring_weights.shape[1]):
            w = spring_weights[c, r]
            if not np.any(w != 0.0):
                continue
            for k in range(T):
                angle[k, :] = -springs[c, 4, k]
            for j in range(n_J):
                if w[j] != 0.0:
                    for k in range(T):
                        for i in range(N):
                            angle[k, i] += w[j] * q[j, k, i]
            _g_spring(angle, springs[c, 0], springs[c, 1], springs[c, 2], springs[c, 3], law)
            for j in range(n_J):
                if w[j] != 0.0:
                    for k in range(T):
                        for i in range(N):
                            torque[j, k, i] -= w[j] * law[k, i]
    ground_force = np.empty((2, T, N))
    swing_velocity = np.empty((2, T, N))
    for r in range(2):
        _g_mul(ground_force[r], body_v[r], theta_ddot, 1.0, False)
        _g_mul(ground_force[r], body_c[r], rate_sq1, 1.0, True)
    ground_force[1, 0, :] += weight
    _g_mul(swing_velocity[0], swing_rate[0], theta_dot, 1.0, False)
    _g_mul(swing_velocity[1], swing_rate[1], theta_dot, 1.0, False)
    power = np.empty((n_J, T, N))
    for j in range(n_J):
        _g_mul(power[j], torque[j], dq[j], 1.0, False)
        _g_mul(power[j], torque[j], torque[j], c_stat, True)
    return ground_force, swing_velocity, power


@compiled
def orbit_duals(
    free,
    theta_minus,
    springs,
    damping,
    c_stat,
    H,
    H_inv,
    swap,
    theta_row,
    momentum_row,
    rows,
    offsets,
    Dx,
    Dz,
    masses,
    rot,
    gravity,
    mass,
    B0,
    B1,
    B2,
    s,
    spring_weights,
):  # pragma: no cover - compiled
    """The orbit arrays of one gait as duals (value, then the seed directions).

    Args:
        free: alpha_2..alpha_n with seeds, (n_J, n_alpha - 1, T) [rad].
        theta_minus: (T,) [rad].
        springs: Per coupling (k+, k-, nu+, nu-, phi_0) with seeds, (C, 5, T).
        damping: (T,) [N m s/rad]; c_stat: static power coefficient (a constant).
        B0, B1, B2: The Bernstein matrices transposed, (n_alpha + 1, N).
        spring_weights: (C, S, n_J): per coupling its rows w of phi = w q_J (zero-padded).
        The rest: the arrays of :class:`hzd.orbit_program.OrbitConstants`.

    Returns:
        ``(q (n, T, N), time (T, N), ground_force (2, T, N), swing_foot (2, T, N),
        swing_velocity (2, T, N), L1_squared (T, N), momentum_gain (T, N), impulse (2, T),
        scalars (6, T))`` with scalars = span, floquet, V0(theta-), delta0, consumed energy,
        step length.
    """
    n_J, _n_free, T = free.shape
    n = n_J + 1
    N = s.shape[0]
    weight = mass * gravity
    alpha, theta_plus = _complete(
        free, theta_minus, H, H_inv, swap, theta_row, rows, offsets, Dx, Dz, masses, rot, mass
    )
    span = theta_minus - theta_plus
    inv_span = np.empty(T)
    inv_span[0] = 1.0 / span[0]
    for k in range(1, T):
        inv_span[k] = -span[k] * inv_span[0] * inv_span[0]
    inv_span2 = np.empty(T)
    _mul(inv_span2, inv_span, inv_span)

    # virtual constraints: (h, theta), (h_s, 1), (h_ss, 0) on the grid, then q = H^-1 (...)
    moves = np.zeros((n, T), dtype=np.bool_)  # row j of the constraints along direction k
    for k in range(1, T):
        moves[n_J, k] = theta_plus[k] != 0.0 or span[k] != 0.0
        for j in range(n_J):
            moves[j, k] = span[k] != 0.0  # y' and y'' scale with 1 / span
            for m in range(alpha.shape[1]):
                moves[j, k] = moves[j, k] or alpha[j, m, k] != 0.0
    # (rows that do not move along a direction are not written, and not read)
    Y, Ys, Yss = np.empty((n, T, N)), np.empty((n, T, N)), np.empty((n, T, N))
    _bezier_grid(alpha, B0, B1, B2, Y, Ys, Yss, moves)
    inv_span0, inv_span20 = inv_span[0], inv_span2[0]
    for j in range(n_J):  # y' and y'' in theta: times 1 / span and 1 / span^2
        for k in range(1, T):
            if not moves[j, k]:
                continue
            d1, d2 = inv_span[k], inv_span2[k]
            for i in range(N):
                Ys[j, k, i] = Ys[j, 0, i] * d1 + Ys[j, k, i] * inv_span0
                Yss[j, k, i] = Yss[j, 0, i] * d2 + Yss[j, k, i] * inv_span20
        for i in range(N):
            Ys[j, 0, i] *= inv_span0
            Yss[j, 0, i] *= inv_span20
    for k in range(T):
        for i in range(N):
            Y[n_J, k, i] = theta_plus[k] + s[i] * span[k]
    Ys[n_J] = 0.0
    Yss[n_J] = 0.0
    Ys[n_J, 0, :] = 1.0
    # d2q/dtheta2 as values only: the geometry's directions come from its local seeds
    q, sig, sig2 = np.empty((n, T, N)), np.empty((n, T, N)), np.empty((n, 1, N))
    _g_matvec(q, H_inv, Y, moves)
    _g_matvec(sig, H_inv, Ys, moves)
    _g_matvec(sig2, H_inv, Yss, moves)

    # stance geometry and dynamics: along the local seeds, then combined per direction.
    # With no seed on the springs and the damping, the dynamics downstream of theta_dot
    # are combined too (theta_dot their last local seed); else they run along every
    # direction.
    Ms, K, Gf = np.empty((n, T, N)), np.empty((n, T, N)), np.empty((n, T, N))
    com_x, gain, com_rate_z = np.empty((T, N)), np.empty((T, N)), np.empty((T, N))
    body_v, body_c = np.empty((2, T, N)), np.empty((2, T, N))
    foot, swing_rate = np.empty((2, T, N)), np.empty((2, T, N))
    geometry = (Ms, K, Gf, com_x, gain, com_rate_z, body_v, body_c, foot, swing_rate)
    fixed_physics = not (np.any(springs[:, :, 1:] != 0.0) or np.any(damping[1:] != 0.0))
    local_dynamics = T > 1 and fixed_physics and np.any(moves)
    if T == 1:
        _geometry(
            q, sig, sig2, rows, offsets, Dx, Dz, masses, rot, momentum_row, gravity, mass, geometry
        )
        local_q, local_s, local = q, sig, geometry
    else:
        local_q, local_s, local = _local_geometry(
            q,
            sig,
            sig2,
            H_inv,
            moves,
            rows,
            offsets,
            Dx,
            Dz,
            masses,
            rot,
            momentum_row,
            gravity,
            mass,
        )
        zero_rate = np.zeros((T, N))  # theta_dot does not reach the geometry
        flat = (1, T, N)
        _combine(
            com_x.reshape(flat), local[3].reshape((1, -1, N)), Y, Ys, Yss, moves, zero_rate, 0
        )
        _combine(gain.reshape(flat), local[4].reshape((1, -1, N)), Y, Ys, Yss, moves, zero_rate, 0)
        # the CoM's vertical rate is read at theta- only (delta0)
        last = N - 1
        rate_z = com_rate_z.reshape(flat)
        _combine(rate_z, local[5].reshape((1, -1, N)), Y, Ys, Yss, moves, zero_rate, last)
        _combine(foot, local[8], Y, Ys, Yss, moves, zero_rate, 0)
        if not local_dynamics:
            _combine(Ms, local[0], Y, Ys, Yss, moves, zero_rate, 0)
            _combine(K, local[1], Y, Ys, Yss, moves, zero_rate, 0)
            _combine(Gf, local[2], Y, Ys, Yss, moves, zero_rate, 0)
            _combine(body_v, local[6], Y, Ys, Yss, moves, zero_rate, 0)
            _combine(body_c, local[7], Y, Ys, Yss, moves, zero_rate, 0)
            _combine(swing_rate, local[9], Y, Ys, Yss, moves, zero_rate, 0)

    # zero dynamics: V0, f_theta, delta0, the fixed point, L1, theta_dot, time
    integrand = np.empty((T, N))
    _g_mul(integrand, com_x, gain, -weight, False)  # f_L1 * gain, f_L1 = -m g x_CoM
    V0 = np.empty((T, N))
    _g_cumulative(V0, integrand, span, s)
    f_theta = np.zeros((T, N))  # 1 / gain, guarded (no derivative where guarded)
    for i in range(N):
        g0 = gain[0, i]
        f_theta[0, i] = 1.0 / g0 if abs(g0) > TINY else 1.0 / TINY
    for k in range(1, T):
        for i in range(N):
            g0 = gain[0, i]
            if abs(g0) > TINY:
                f_theta[k, i] = -gain[k, i] / (g0 * g0)
    step = foot[0, :, N - 1].copy()
    tmp = np.empty(T)
    delta0 = np.empty(T)
    _mul(tmp, step, com_rate_z[:, N - 1].copy())
    _mul(delta0, tmp, f_theta[:, N - 1].copy())
    for k in range(T):
        delta0[k] = -mass * delta0[k]
    delta0[0] += 1.0
    floquet = np.empty(T)
    _mul(floquet, delta0, delta0)
    V0_minus = V0[:, N - 1].copy()
    numerator = np.zeros(T)
    denominator = np.zeros(T)
    if 2.0 * V0_minus[0] > TINY:
        for k in range(T):
            numerator[k] = 2.0 * V0_minus[k]
    else:
        numerator[0] = TINY
    if 1.0 - floquet[0] > TINY:
        for k in range(T):
            denominator[k] = -floquet[k]
        denominator[0] += 1.0
    else:
        denominator[0] = TINY
    L1_minus = np.empty(T)
    ratio = numerator[0] / denominator[0]
    L1_minus[0] = -math.sqrt(ratio)
    for k in range(1, T):
        d_ratio = (numerator[k] - ratio * denominator[k]) / denominator[0]
        L1_minus[k] = -d_ratio / (2.0 * math.sqrt(ratio))
    L1_plus = np.empty(T)
    _mul(L1_plus, delta0, L1_minus)
    plus_sq = np.empty(T)
    _mul(plus_sq, L1_plus, L1_plus)
    L1_squared = np.empty((T, N))
    for k in range(T):
        for i in range(N):
            L1_squared[k, i] = plus_sq[k] + 2.0 * V0[k, i]
    L1 = np.zeros((T, N))  # -sqrt(L1^2), guarded
    root = np.empty(N)
    for i in range(N):
        root[i] = math.sqrt(L1_squared[0, i]) if L1_squared[0, i] > TINY else 0.0
    for k in range(1, T):
        for i in range(N):
            if root[i] > 0.0:
                L1[k, i] = -L1_squared[k, i] / (2.0 * root[i])
    for i in range(N):
        L1[0, i] = -root[i] if root[i] > 0.0 else -math.sqrt(TINY)
    theta_dot = np.empty((T, N))
    _g_mul(theta_dot, f_theta, L1, 1.0, False)
    inv_rate = np.empty((T, N))
    _g_inverse(inv_rate, theta_dot)
    time = np.empty((T, N))
    _g_cumulative(time, inv_rate, span, s)

    # accelerations, motor torques, ground force, swing-foot velocity, motor power
    if local_dynamics:
        C = local[0].shape[1]
        rate = np.zeros((C, N))  # theta_dot along the local seeds: its own is the last
        rate[0] = theta_dot[0]
        rate[C - 1] = 1.0
        fixed_springs = np.zeros((springs.shape[0], 5, C))
        fixed_springs[:, :, 0] = springs[:, :, 0]
        fixed_damping = np.zeros(C)
        fixed_damping[0] = damping[0]
        force_l, velocity_l, power_l = _dynamics(
            rate,
            local,
            local_q,
            local_s,
            fixed_springs,
            fixed_damping,
            spring_weights,
            c_stat,
            weight,
        )
        ground_force = np.empty((2, T, N))
        swing_velocity = np.empty((2, T, N))
        _combine(ground_force, force_l, Y, Ys, Yss, moves, theta_dot, 0)
        _combine(swing_velocity, velocity_l, Y, Ys, Yss, moves, theta_dot, 0)
        power = power_l  # its local partials: the consumed energy combines their sum below
    else:
        ground_force, swing_velocity, power = _dynamics(
            theta_dot, geometry, q, sig, springs, damping, spring_weights, c_stat, weight
        )

    # consumed energy: positive part of c_stat u^2 + u dq_J over time, crossings exact.
    # Per interval the positive part is linear in the two end powers (coefficients from
    # the values), so a direction is one weighted sum: of the times' directions (weights
    # the intervals' parts) and of the powers' (weights from the coefficients). On the
    # local route the powers' weighted sum is local too: it is combined once, not each
    # motor's power.
    consumed = np.zeros(T)
    part_sum = np.zeros(N)  # per interval: the parts of every motor
    weights = np.zeros((n_J, N))  # per sample: d consumed / d power at fixed times
    for j in range(n_J):
        p0 = power[j, 0]
        for i in range(1, N):
            a0, b0 = p0[i - 1], p0[i]
            if a0 * b0 < 0.0:  # part = h^2 / (2 (h - l)) over the positive side h
                h0, w0 = (a0, a0 - b0) if a0 > 0.0 else (b0, b0 - a0)
                part = 0.5 * h0 * h0 / w0
                c_high, c_low = (h0 - part) / w0, part / w0
                at_start, at_end = (c_high, c_low) if a0 > 0.0 else (c_low, c_high)
            else:
                part = 0.5 * max(a0, 0.0) + 0.5 * max(b0, 0.0)
                at_start = 0.5 if a0 > 0.0 else 0.0
                at_end = 0.5 if b0 > 0.0 else 0.0
            dt0 = time[0, i] - time[0, i - 1]
            consumed[0] += part * dt0
            part_sum[i] += part
            weights[j, i - 1] += dt0 * at_start
            weights[j, i] += dt0 * at_end
    if T > 1:
        weighted = np.zeros((T, N))  # sum_j weights[j] power[j] per sample, directions
        if local_dynamics:
            local_weighted = np.zeros((1, power.shape[1], N))
            for j in range(n_J):
                for c in range(power.shape[1]):
                    for i in range(N):
                        local_weighted[0, c, i] += weights[j, i] * power[j, c, i]
            _combine(weighted.reshape((1, T, N)), local_weighted, Y, Ys, Yss, moves, theta_dot, 0)
        else:
            for j in range(n_J):
                for k in range(1, T):
                    for i in range(N):
                        weighted[k, i] += weights[j, i] * power[j, k, i]
        for k in range(1, T):
            acc = weighted[k, 0]
            for i in range(1, N):
                acc += part_sum[i] * (time[k, i] - time[k, i - 1]) + weighted[k, i]
            consumed[k] = acc

    # the impulse of the impact at theta-
    q_end, dq_end = np.empty((n, T)), np.empty((n, T))
    rate_end = theta_dot[:, N - 1].copy()
    for j in range(n):
        q_end[j] = q[j, :, N - 1]
        _mul(dq_end[j], sig[j, :, N - 1].copy(), rate_end)
    _, impulse = _impact(q_end, dq_end, rows, offsets, Dx, Dz, masses, rot, mass, swap)
    scalars = np.empty((len(SCALARS), T))  # the order of hzd.kernel_layout
    scalars[SPAN] = span
    scalars[FLOQUET] = floquet
    scalars[V0_MINUS] = V0_minus
    scalars[DELTA0] = delta0
    scalars[CONSUMED] = consumed
    scalars[STEP_LENGTH] = step
    return q, time, ground_force, foot, swing_velocity, L1_squared, gain, impulse, scalars
