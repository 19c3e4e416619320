"""Compiled orbit with forward-mode derivatives (numba), the optimizers' hot path.

The same computation as :mod:`hzd.orbit_program` (completion, virtual constraints, zero
dynamics, state and forces, energies) for one gait, written as loops over the samples.
Every quantity is a *dual* array whose last axis holds its value (index 0) and its
derivatives along T - 1 seed directions (indices 1..), so one call returns the values and
the exact Jacobian (forward mode; at the kinks of the positive part and of the guards the
derivative of the branch taken, i.e. the almost-everywhere derivative). With T = 1 it is
the plain evaluation. The seeds say what the derivatives are taken with respect to: the
free gait parameters, or the spring parameters and the damping.

Compiled once per machine into numba's cache beside this file; the cache is keyed by this
file's modification time, so an upgrade that moves the module (``hzd`` became
``hzdwalk.hzd``) must touch this file to retire entries that name the old module.

The result is checked against the numpy program (and so against Pinocchio, through
:class:`robot.planar_chain.PlanarChain`) when a :class:`hzd.gait_program.GaitProgram` is
built, and in the tests against central differences.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TINY = 1e-12
MIN_SPAN = 1e-9
#: LLVM may reassociate and contract (fused multiply-add) sums of products; no other
#: fast-math assumption (NaN and inf stay IEEE). Division follows numpy (inf or NaN where
#: no orbit exists, never an exception): ``error_model="numpy"``.
FAST = {"reassoc", "contract"}


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _mul(out, a, b):  # pragma: no cover - compiled
    """out = a b for duals (out may not alias a or b)."""
    a0, b0 = a[0], b[0]
    out[0] = a0 * b0
    for k in range(1, out.shape[0]):
        out[k] = a0 * b[k] + a[k] * b0


@njit(cache=True, fastmath=FAST, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _rotated(cos_, sin_, Dx, Dz, RDx, RDz):  # pragma: no cover - compiled
    """R(phi_u) D[p, u] as duals: RDx, RDz of shape (P, U, T)."""
    P, U = Dx.shape
    T = cos_.shape[1]
    for p in range(P):
        for u in range(U):
            for k in range(T):
                RDx[p, u, k] = Dx[p, u] * cos_[u, k] - Dz[p, u] * sin_[u, k]
                RDz[p, u, k] = Dx[p, u] * sin_[u, k] + Dz[p, u] * cos_[u, k]


@njit(cache=True, error_model="numpy")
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
    K0 = np.ascontiguousarray(K[:, :, 0])
    solution = np.empty((m_all, T))
    finite = np.all(np.isfinite(K)) and np.all(np.isfinite(rhs))
    if finite:
        solution[:, 0] = np.linalg.solve(K0, np.ascontiguousarray(rhs[:, 0]))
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
        solution[:, 1:] = np.linalg.solve(K0, R)
    dq_plus = np.empty((n, T))
    for i in range(n):
        dq_plus[i] = solution[2 + swap[i]]
    impulse = np.empty((2, T))
    impulse[0] = solution[size]
    impulse[1] = solution[size + 1]
    return dq_plus, impulse


@njit(cache=True, error_model="numpy")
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
# Grid duals have shape (..., N, T): a sample axis, then value and derivatives.
@njit(cache=True, fastmath=FAST, error_model="numpy")
def _g_mul(out, a, b, sign, accumulate):  # pragma: no cover - compiled
    """out (+)= sign a b for grid duals a, b (N, T)."""
    N, T = a.shape
    for i in range(N):
        a0, b0 = a[i, 0], b[i, 0]
        v = sign * a0 * b0
        out[i, 0] = out[i, 0] + v if accumulate else v
        for k in range(1, T):
            d = sign * (a0 * b[i, k] + a[i, k] * b0)
            out[i, k] = out[i, k] + d if accumulate else d


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _g_mul_point(out, a, b):  # pragma: no cover - compiled
    """out = a b for a grid dual a (N, T) and a point dual b (T,)."""
    N, T = a.shape
    b0 = b[0]
    for i in range(N):
        a0 = a[i, 0]
        out[i, 0] = a0 * b0
        for k in range(1, T):
            out[i, k] = a0 * b[k] + a[i, k] * b0


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _g_matvec(out, M, x, accumulate):  # pragma: no cover - compiled
    """out (r, N, T) (+)= M (r, n) x (n, N, T) for a constant matrix M."""
    r, n = M.shape
    N, T = x.shape[1], x.shape[2]
    for a in range(r):
        for i in range(N):
            for k in range(T):
                acc = out[a, i, k] if accumulate else 0.0
                for j in range(n):
                    acc += M[a, j] * x[j, i, k]
                out[a, i, k] = acc


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _g_combine(out, weights, x):  # pragma: no cover - compiled
    """out (N, T) = sum_j weights[j] x[j] for grid duals x (J, N, T)."""
    N, T = out.shape
    for i in range(N):
        for k in range(T):
            acc = 0.0
            for j in range(x.shape[0]):
                acc += weights[j] * x[j, i, k]
            out[i, k] = acc


@njit(cache=True, error_model="numpy")
def _g_spring(phi, k_plus, k_minus, nu_plus, nu_minus, out):  # pragma: no cover
    """Torque law of Eq. 37 on a grid: -k+ d^nu+ (d >= 0), k- |d|^nu- (d < 0).

    ``|d|^nu`` has the derivative nu |d|^(nu - 1) and, in nu, |d|^nu log |d|; at d = 0
    both are taken as their limits for nu > 1 (0; nu = 1: the slope k).
    """
    N, T = phi.shape
    for i in range(N):
        d0 = phi[i, 0]
        if d0 >= 0.0:
            k_s, nu_s, sign, direction = k_plus, nu_plus, -1.0, 1.0
        else:
            k_s, nu_s, sign, direction = k_minus, nu_minus, 1.0, -1.0
        magnitude = abs(d0)
        k0, nu0 = k_s[0], nu_s[0]
        if magnitude > 0.0:
            power = magnitude**nu0
            slope = nu0 * power / magnitude
            log_power = power * math.log(magnitude)
        else:
            power = 0.0
            slope = 1.0 if nu0 == 1.0 else 0.0
            log_power = 0.0
        out[i, 0] = sign * k0 * power
        for k in range(1, T):
            out[i, k] = sign * (
                k_s[k] * power + k0 * (slope * direction * phi[i, k] + log_power * nu_s[k])
            )


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _g_cumulative(out, values, span, s):  # pragma: no cover - compiled
    """Running trapezoid over theta = theta+ + s span of grid duals values (N, T)."""
    N, T = values.shape
    for k in range(T):
        out[0, k] = 0.0
    for i in range(1, N):
        ds = s[i] - s[i - 1]
        m0 = 0.5 * (values[i, 0] + values[i - 1, 0])
        out[i, 0] = out[i - 1, 0] + m0 * ds * span[0]
        for k in range(1, T):
            mk = 0.5 * (values[i, k] + values[i - 1, k])
            out[i, k] = out[i - 1, k] + ds * (m0 * span[k] + mk * span[0])


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _geometry(
    q, sig, sig2, rows, offsets, Dx, Dz, masses, rot, momentum_row, gravity, mass, out
):  # pragma: no cover - compiled
    """Stance geometry and dynamics along the constraints, sample by sample.

    Each sample is finished in small scratch arrays (link, point and angle duals) that stay
    in the CPU's first-level cache; values (index 0) are scalar products, the derivative
    directions (indices 1..) the product rule on them.

    Args:
        q, sig, sig2: q, dq/dtheta, d2q/dtheta2 as grid duals (n, N, T).
        out: (Ms, K, Gf (n, N, T); com_x, gain, com_rate_z (N, T); body_v, body_c, foot,
            swing_rate (2, N, T)) written in place: M sigma, the curvature and gravity
            forces, the CoM x, (M sigma)_theta, d z_CoM / dtheta, the mass-weighted body
            velocities and curvatures, the swing-foot position and its rate.
    """
    Ms, K, Gf, com_x, gain, com_rate_z, body_v, body_c, foot, swing_rate = out
    U, n = rows.shape
    P = Dx.shape[0]
    B = P - 1
    N, T = q.shape[1], q.shape[2]
    phi, cos_, sin_ = np.empty((U, T)), np.empty((U, T)), np.empty((U, T))
    rate, rate2, rate_sq = np.empty((U, T)), np.empty((U, T)), np.empty((U, T))
    RDx, RDz = np.empty((P, U, T)), np.empty((P, U, T))
    vx, vz, kx, kz = np.empty((P, T)), np.empty((P, T)), np.empty((P, T)), np.empty((P, T))
    px, pz = np.empty((P, T)), np.empty((P, T))
    pm, pk, pg = np.empty((U, T)), np.empty((U, T)), np.empty((U, T))
    fractions = masses / mass
    for s in range(N):
        # link angles phi = rows q + offsets, their rates, cos and sin
        for u in range(U):
            for k in range(T):
                a = 0.0
                b = 0.0
                c = 0.0
                for i in range(n):
                    w = rows[u, i]
                    a += w * q[i, s, k]
                    b += w * sig[i, s, k]
                    c += w * sig2[i, s, k]
                phi[u, k], rate[u, k], rate2[u, k] = a, b, c
            p0 = phi[u, 0] + offsets[u]
            co, si = math.cos(p0), math.sin(p0)
            cos_[u, 0], sin_[u, 0] = co, si
            r0 = rate[u, 0]
            rate_sq[u, 0] = r0 * r0
            for k in range(1, T):
                cos_[u, k] = -si * phi[u, k]
                sin_[u, k] = co * phi[u, k]
                rate_sq[u, k] = 2.0 * r0 * rate[u, k]
        # rotated point vectors R(phi_u) D[p, u]; point position, velocity and curvature
        for p in range(P):
            for k in range(T):
                vx[p, k] = vz[p, k] = kx[p, k] = kz[p, k] = px[p, k] = pz[p, k] = 0.0
            for u in range(U):
                dx, dz = Dx[p, u], Dz[p, u]
                for k in range(T):
                    RDx[p, u, k] = dx * cos_[u, k] - dz * sin_[u, k]
                    RDz[p, u, k] = dx * sin_[u, k] + dz * cos_[u, k]
                a0, r2, rq = rate[u, 0], rate2[u, 0], rate_sq[u, 0]
                c0, b0 = RDx[p, u, 0], RDz[p, u, 0]
                vx[p, 0] -= a0 * b0
                vz[p, 0] += a0 * c0
                kx[p, 0] -= r2 * b0 + rq * c0
                kz[p, 0] += r2 * c0 - rq * b0
                px[p, 0] += c0
                pz[p, 0] += b0
                for k in range(1, T):
                    ck, bk = RDx[p, u, k], RDz[p, u, k]
                    ak, r2k, rqk = rate[u, k], rate2[u, k], rate_sq[u, k]
                    vx[p, k] -= a0 * bk + ak * b0
                    vz[p, k] += a0 * ck + ak * c0
                    kx[p, k] -= r2 * bk + r2k * b0 + rq * ck + rqk * c0
                    kz[p, k] += r2 * ck + r2k * c0 - rq * bk - rqk * b0
                    px[p, k] += ck
                    pz[p, k] += bk
        # generalized forces sum_b J_b^T f_b through the per-angle projections
        for u in range(U):
            for k in range(T):
                pm[u, k] = pk[u, k] = pg[u, k] = 0.0
            for b in range(B):
                m = masses[b]
                c0, b0 = RDx[b, u, 0], RDz[b, u, 0]
                pm[u, 0] += m * (vz[b, 0] * c0 - vx[b, 0] * b0)
                pk[u, 0] += m * (kz[b, 0] * c0 - kx[b, 0] * b0)
                pg[u, 0] += m * gravity * c0
                for k in range(1, T):
                    ck, bk = RDx[b, u, k], RDz[b, u, k]
                    pm[u, k] += m * (vz[b, 0] * ck + vz[b, k] * c0 - vx[b, 0] * bk - vx[b, k] * b0)
                    pk[u, k] += m * (kz[b, 0] * ck + kz[b, k] * c0 - kx[b, 0] * bk - kx[b, k] * b0)
                    pg[u, k] += m * gravity * ck
        for a in range(n):
            for k in range(T):
                ms = 0.0
                kk = 0.0
                gf = 0.0
                for u in range(U):
                    w = rows[u, a]
                    ms += w * pm[u, k]
                    kk += w * pk[u, k]
                    gf += w * pg[u, k]
                for j in range(n):
                    ms += rot[a, j] * sig[j, s, k]
                    kk += rot[a, j] * sig2[j, s, k]
                Ms[a, s, k], K[a, s, k], Gf[a, s, k] = ms, kk, gf
        for k in range(T):
            g = 0.0
            for a in range(n):
                g += momentum_row[a] * Ms[a, s, k]
            gain[s, k] = g
            cx = cz = bvx = bvz = bcx = bcz = 0.0
            for b in range(B):
                f, m = fractions[b], masses[b]
                cx += f * px[b, k]
                cz += f * vz[b, k]
                bvx += m * vx[b, k]
                bvz += m * vz[b, k]
                bcx += m * kx[b, k]
                bcz += m * kz[b, k]
            com_x[s, k], com_rate_z[s, k] = cx, cz
            body_v[0, s, k], body_v[1, s, k] = bvx, bvz
            body_c[0, s, k], body_c[1, s, k] = bcx, bcz
            foot[0, s, k], foot[1, s, k] = px[P - 1, k], pz[P - 1, k]
            swing_rate[0, s, k], swing_rate[1, s, k] = vx[P - 1, k], vz[P - 1, k]


@njit(cache=True, fastmath=FAST, error_model="numpy")
def _geometry_values(
    q, sig, sig2, rows, offsets, Dx, Dz, masses, rot, momentum_row, gravity, mass, out
):  # pragma: no cover - compiled
    """:func:`_geometry` without derivative directions (the plain evaluation, T = 1).

    The same arrays without their last axis: q, sig, sig2 (n, N); out (n, N), (N,),
    (2, N). Loops over the samples, each finishing a point's or an angle's sums.
    """
    Ms, K, Gf, com_x, gain, com_rate_z, body_v, body_c, foot, swing_rate = out
    U, n = rows.shape
    P = Dx.shape[0]
    B = P - 1
    N = q.shape[1]
    cos_, sin_ = np.empty((U, N)), np.empty((U, N))
    rate, rate2 = np.empty((U, N)), np.empty((U, N))
    for u in range(U):
        for i in range(N):
            ph = offsets[u]
            r1 = 0.0
            r2 = 0.0
            for j in range(n):
                w = rows[u, j]
                ph += w * q[j, i]
                r1 += w * sig[j, i]
                r2 += w * sig2[j, i]
            cos_[u, i] = math.cos(ph)
            sin_[u, i] = math.sin(ph)
            rate[u, i] = r1
            rate2[u, i] = r2
    V = np.empty((6, P, N))
    RDx, RDz = np.empty((P, U, N)), np.empty((P, U, N))
    for p in range(P):
        for i in range(N):
            a0 = a1 = a2 = a3 = a4 = a5 = 0.0
            for u in range(U):
                c, s = cos_[u, i], sin_[u, i]
                rx = Dx[p, u] * c - Dz[p, u] * s
                rz = Dx[p, u] * s + Dz[p, u] * c
                RDx[p, u, i] = rx
                RDz[p, u, i] = rz
                r, rr, r2 = rate[u, i], rate[u, i] * rate[u, i], rate2[u, i]
                a0 -= r * rz
                a1 += r * rx
                a2 -= r2 * rz + rr * rx
                a3 += r2 * rx - rr * rz
                a4 += rx
                a5 += rz
            V[0, p, i] = a0
            V[1, p, i] = a1
            V[2, p, i] = a2
            V[3, p, i] = a3
            V[4, p, i] = a4
            V[5, p, i] = a5
    for i in range(N):
        for a in range(n):
            ms = 0.0
            kk = 0.0
            gf = 0.0
            for j in range(n):
                ms += rot[a, j] * sig[j, i]
                kk += rot[a, j] * sig2[j, i]
            Ms[a, i] = ms
            K[a, i] = kk
            Gf[a, i] = gf
        for u in range(U):
            pm = pk = pg = 0.0
            for b in range(B):
                m = masses[b]
                cx = RDx[b, u, i]
                cz = RDz[b, u, i]
                pm += m * (V[1, b, i] * cx - V[0, b, i] * cz)
                pk += m * (V[3, b, i] * cx - V[2, b, i] * cz)
                pg += m * gravity * cx
            for a in range(n):
                w = rows[u, a]
                Ms[a, i] += w * pm
                K[a, i] += w * pk
                Gf[a, i] += w * pg
        g = 0.0
        for a in range(n):
            g += momentum_row[a] * Ms[a, i]
        gain[i] = g
        cx = cz = bvx = bvz = bcx = bcz = 0.0
        for b in range(B):
            f, m = masses[b] / mass, masses[b]
            cx += f * V[4, b, i]
            cz += f * V[1, b, i]
            bvx += m * V[0, b, i]
            bvz += m * V[1, b, i]
            bcx += m * V[2, b, i]
            bcz += m * V[3, b, i]
        com_x[i] = cx
        com_rate_z[i] = cz
        body_v[0, i] = bvx
        body_v[1, i] = bvz
        body_c[0, i] = bcx
        body_c[1, i] = bcz
        foot[0, i] = V[4, P - 1, i]
        foot[1, i] = V[5, P - 1, i]
        swing_rate[0, i] = V[0, P - 1, i]
        swing_rate[1, i] = V[1, P - 1, i]


@njit(cache=True, fastmath=FAST, error_model="numpy")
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
    """The orbit arrays of one gait as duals (last axis: value, then the seed directions).

    Args:
        free: alpha_2..alpha_n with seeds, (n_J, n_alpha - 1, T) [rad].
        theta_minus: (T,) [rad].
        springs: Per coupling (k+, k-, nu+, nu-, phi_0) with seeds, (C, 5, T).
        damping: (T,) [N m s/rad]; c_stat: static power coefficient (a constant).
        spring_weights: (C, S, n_J): per coupling its rows w of phi = w q_J (zero-padded).
        The rest: the arrays of :class:`hzd.orbit_program.OrbitConstants`.

    Returns:
        ``(q (n, N, T), time (N, T), ground_force (2, N, T), swing_foot (2, N, T),
        swing_velocity (2, N, T), L1_squared (N, T), momentum_gain (N, T), impulse (2, T),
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
    Y, Ys, Yss = np.zeros((n, N, T)), np.zeros((n, N, T)), np.zeros((n, N, T))
    for j in range(n_J):
        for m in range(alpha.shape[1]):
            for i in range(N):
                b0, b1, b2 = B0[i, m], B1[i, m], B2[i, m]
                for k in range(T):
                    a = alpha[j, m, k]
                    Y[j, i, k] += b0 * a
                    Ys[j, i, k] += b1 * a
                    Yss[j, i, k] += b2 * a
    scratch = np.empty((N, T))
    for j in range(n_J):
        scratch[:, :] = Ys[j]
        _g_mul_point(Ys[j], scratch, inv_span)
        scratch[:, :] = Yss[j]
        _g_mul_point(Yss[j], scratch, inv_span2)
    for i in range(N):
        for k in range(T):
            Y[n_J, i, k] = theta_plus[k] + s[i] * span[k]
        Ys[n_J, i, 0] = 1.0
    q, sig, sig2 = np.empty((n, N, T)), np.empty((n, N, T)), np.empty((n, N, T))
    _g_matvec(q, H_inv, Y, False)
    _g_matvec(sig, H_inv, Ys, False)
    _g_matvec(sig2, H_inv, Yss, False)

    # stance geometry and dynamics, sample by sample
    Ms, K, Gf = np.empty((n, N, T)), np.empty((n, N, T)), np.empty((n, N, T))
    com_x, gain, com_rate_z = np.empty((N, T)), np.empty((N, T)), np.empty((N, T))
    body_v, body_c = np.empty((2, N, T)), np.empty((2, N, T))
    foot, swing_rate = np.empty((2, N, T)), np.empty((2, N, T))
    geometry = (Ms, K, Gf, com_x, gain, com_rate_z, body_v, body_c, foot, swing_rate)
    if T == 1:
        _geometry_values(
            q.reshape(n, N), sig.reshape(n, N), sig2.reshape(n, N), rows, offsets, Dx, Dz,
            masses, rot, momentum_row, gravity, mass,
            (Ms.reshape(n, N), K.reshape(n, N), Gf.reshape(n, N), com_x.reshape(N),
             gain.reshape(N), com_rate_z.reshape(N), body_v.reshape(2, N),
             body_c.reshape(2, N), foot.reshape(2, N), swing_rate.reshape(2, N)),
        )  # fmt: skip
    else:
        _geometry(
            q, sig, sig2, rows, offsets, Dx, Dz, masses, rot, momentum_row, gravity, mass,
            geometry,
        )  # fmt: skip

    # zero dynamics: V0, f_theta, delta0, the fixed point, L1, theta_dot, time
    integrand = np.empty((N, T))
    _g_mul(integrand, com_x, gain, -weight, False)  # f_L1 * gain, f_L1 = -m g x_CoM
    V0 = np.empty((N, T))
    _g_cumulative(V0, integrand, span, s)
    f_theta = np.zeros((N, T))
    for i in range(N):
        g0 = gain[i, 0]
        if abs(g0) > TINY:
            f0 = 1.0 / g0
            f_theta[i, 0] = f0
            for k in range(1, T):
                f_theta[i, k] = -gain[i, k] * f0 * f0
        else:
            f_theta[i, 0] = 1.0 / TINY
    step = np.empty(T)
    step[:] = foot[0, N - 1]
    tmp = np.empty(T)
    delta0 = np.empty(T)
    _mul(tmp, step, com_rate_z[N - 1])
    _mul(delta0, tmp, f_theta[N - 1])
    for k in range(T):
        delta0[k] = -mass * delta0[k]
    delta0[0] += 1.0
    floquet = np.empty(T)
    _mul(floquet, delta0, delta0)
    V0_minus = V0[N - 1].copy()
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
    L1_squared = np.empty((N, T))
    L1 = np.zeros((N, T))
    for i in range(N):
        for k in range(T):
            L1_squared[i, k] = plus_sq[k] + 2.0 * V0[i, k]
        if L1_squared[i, 0] > TINY:
            root = math.sqrt(L1_squared[i, 0])
            L1[i, 0] = -root
            for k in range(1, T):
                L1[i, k] = -L1_squared[i, k] / (2.0 * root)
        else:
            L1[i, 0] = -math.sqrt(TINY)
    theta_dot = np.empty((N, T))
    _g_mul(theta_dot, f_theta, L1, 1.0, False)
    inv_rate = np.empty((N, T))
    for i in range(N):
        r0 = 1.0 / theta_dot[i, 0]
        inv_rate[i, 0] = r0
        for k in range(1, T):
            inv_rate[i, k] = -theta_dot[i, k] * r0 * r0
    time = np.empty((N, T))
    _g_cumulative(time, inv_rate, span, s)

    # accelerations, motor torques, ground force, swing-foot velocity (Eqs. 58-60, 5, 17)
    rate_sq1 = np.empty((N, T))
    _g_mul(rate_sq1, theta_dot, theta_dot, 1.0, False)
    numer = np.empty((N, T))
    _g_mul(numer, rate_sq1, K[n_J], 1.0, False)
    numer += Gf[n_J]
    theta_ddot = np.empty((N, T))
    for i in range(N):
        m0 = Ms[n_J, i, 0]
        t0 = -numer[i, 0] / m0
        theta_ddot[i, 0] = t0
        for k in range(1, T):
            theta_ddot[i, k] = (-numer[i, k] - t0 * Ms[n_J, i, k]) / m0
    dq = np.empty((n, N, T))
    for j in range(n):
        _g_mul(dq[j], sig[j], theta_dot, 1.0, False)
    torque = np.empty((n_J, N, T))
    for j in range(n_J):
        _g_mul(torque[j], Ms[j], theta_ddot, 1.0, False)
        _g_mul(torque[j], K[j], rate_sq1, 1.0, True)
        torque[j] += Gf[j]
        _g_mul_point(scratch, dq[j], damping)  # u = tau - passive, passive = -d dq
        torque[j] += scratch
    angle = np.empty((N, T))
    law = np.empty((N, T))
    for c in range(springs.shape[0]):
        for r in range(spring_weights.shape[1]):
            w = spring_weights[c, r]
            if not np.any(w != 0.0):
                continue
            for i in range(N):
                for k in range(T):
                    acc = -springs[c, 4, k]
                    for j in range(n_J):
                        acc += w[j] * q[j, i, k]
                    angle[i, k] = acc
            _g_spring(angle, springs[c, 0], springs[c, 1], springs[c, 2], springs[c, 3], law)
            for j in range(n_J):
                if w[j] != 0.0:
                    torque[j] -= w[j] * law
    ground_force = np.empty((2, N, T))
    swing_velocity = np.empty((2, N, T))
    for r in range(2):
        _g_mul(ground_force[r], body_v[r], theta_ddot, 1.0, False)
        _g_mul(ground_force[r], body_c[r], rate_sq1, 1.0, True)
    for i in range(N):
        ground_force[1, i, 0] += weight
    _g_mul(swing_velocity[0], swing_rate[0], theta_dot, 1.0, False)
    _g_mul(swing_velocity[1], swing_rate[1], theta_dot, 1.0, False)

    # consumed energy: positive part of c_stat u^2 + u dq_J over time, crossings exact
    consumed = np.zeros(T)
    power = np.empty((N, T))
    part = np.empty(T)
    width = np.empty(T)
    for j in range(n_J):
        _g_mul(power, torque[j], dq[j], 1.0, False)
        _g_mul(power, torque[j], torque[j], c_stat, True)
        for i in range(1, N):
            a0, b0 = power[i - 1, 0], power[i, 0]
            if a0 * b0 < 0.0:
                hi = i - 1 if a0 > 0.0 else i
                lo = i if a0 > 0.0 else i - 1
                for k in range(T):
                    width[k] = power[hi, k] - power[lo, k]
                h0, w0 = power[hi, 0], width[0]
                part[0] = 0.5 * h0 * h0 / w0
                for k in range(1, T):
                    part[k] = (h0 * power[hi, k] - part[0] * width[k]) / w0
            else:
                for k in range(T):
                    part[k] = 0.0
                if a0 > 0.0:
                    for k in range(T):
                        part[k] += 0.5 * power[i - 1, k]
                if b0 > 0.0:
                    for k in range(T):
                        part[k] += 0.5 * power[i, k]
            dt0 = time[i, 0] - time[i - 1, 0]
            consumed[0] += part[0] * dt0
            for k in range(1, T):
                consumed[k] += part[0] * (time[i, k] - time[i - 1, k]) + part[k] * dt0

    # the impulse of the impact at theta-
    q_end, dq_end = np.empty((n, T)), np.empty((n, T))
    for j in range(n):
        q_end[j] = q[j, N - 1]
        dq_end[j] = dq[j, N - 1]
    _, impulse = _impact(q_end, dq_end, rows, offsets, Dx, Dz, masses, rot, mass, swap)
    scalars = np.empty((6, T))
    scalars[0] = span
    scalars[1] = floquet
    scalars[2] = V0_minus
    scalars[3] = delta0
    scalars[4] = consumed
    scalars[5] = step
    return q, time, ground_force, foot, swing_velocity, L1_squared, gain, impulse, scalars
