"""A reference of the orbit for the tests: the stages as numpy array programs.

An implementation independent of the package's one definition (:mod:`hzd.orbit_model`,
CasADi expressions): vectorized numpy over gaits and samples, written from the paper's
equations, kept only to check the generated program against (values here, derivatives by
central differences of these). The functions take an array namespace ``xp`` (numpy; the
prototypes in ``benchmarks/`` also ran them on ``jax.numpy``) and the constant arrays of
one robot, grid and spring layout (:class:`hzd.orbit_constants.OrbitConstants`).

Stages (every array has a leading gait axis G; samples run from theta+ to theta-):

* :func:`complete`: impact invariance, alpha_0, alpha_1, theta+ from the free parameters
  (Eqs. 49-50);
* :func:`virtual_constraints`: q, dq/dtheta, d2q/dtheta2 on the grid (Eqs. 45-47, 9);
* :func:`zero_dynamics`: M sigma, the velocity-product and gravity terms, f_theta, f_L1,
  V0, delta0, the fixed point L1-*, L1(theta), dtheta/dt and t(theta) (Eqs. 58-70);
* :func:`state_and_forces`: accelerations, torques, spring and damper torques, ground force,
  swing-foot velocity and impact impulse (Eqs. 4, 5, 17, 24, 37-38);
* :func:`energies`: the consumed electric energy and the positive and negative mechanical
  work (Eqs. 75, 82-84).

Stance kinematics follow :class:`robot.planar_chain.PlanarChain`: every tracked point
(body CoMs, then foot 2) is ``r_p = sum_u R(phi_u) D[p, u]`` with link angles
``phi = A q + b``, so velocities along the constraints are ``Omega R(phi) D`` weighted by
the link rates ``A sigma``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hzdwalk.hzd.orbit_constants import (
    MIN_SPAN,
    MIN_STEP_TIME,
    OBJECTIVE_STEP_FLOOR,
    TINY,
    ConstraintInputs,
    OrbitConstants,
    PhysicsParameters,
    constraint_inputs,
    gravity_components,
)

__all__ = [
    "assembled_flat",
    "assembled_tangents",
    "complete",
    "orbit",
    "program_assembly",
    "reference_flat",
    "reference_inputs",
]

Arrays = dict[str, Any]


# ----------------------------------------------------------------- kinematics
def _link_trig(xp: Any, c: OrbitConstants, q: Any) -> tuple[Any, Any]:
    """cos and sin of the link angles, shapes (G, N, U), for q of shape (G, N, n)."""
    phi = q @ c.angle_rows.T + c.angle_offsets
    return xp.cos(phi), xp.sin(phi)


def _rotate(cos: Any, sin: Any, weights: Any, c: OrbitConstants) -> tuple[Any, Any]:
    """``sum_u w_u R(phi_u) D[p, u]`` as (x, z), shapes (G, N, P)."""
    wc, ws = weights * cos, weights * sin
    return wc @ c.Dx.T - ws @ c.Dz.T, ws @ c.Dx.T + wc @ c.Dz.T


def _turn(cos: Any, sin: Any, rates: Any, c: OrbitConstants) -> tuple[Any, Any]:
    """Velocities ``sum_u rate_u Omega R(phi_u) D[p, u]`` (Omega: +90 degrees)."""
    x, z = _rotate(cos, sin, rates, c)
    return -z, x


def _generalized_force(cos: Any, sin: Any, force_x: Any, force_z: Any, c: OrbitConstants) -> Any:
    """``sum_b J_b^T f_b`` for forces on the body CoMs of shape (G, N, B) -> (G, N, n)."""
    Dx, Dz = c.Dx[:-1], c.Dz[:-1]
    # d r_b / d phi_u = Omega R(phi_u) D[b, u]; projected on f and summed over bodies
    fx_x, fz_x = force_x @ Dx, force_z @ Dx  # (G, N, U)
    fx_z, fz_z = force_x @ Dz, force_z @ Dz
    per_angle = cos * (fz_x - fx_z) - sin * (fx_x + fz_z)
    return per_angle @ c.angle_rows


# ---------------------------------------------------------------- the impact
def impact(xp: Any, c: OrbitConstants, q: Any, dq: Any) -> tuple[Any, Any]:
    """Plastic impact of foot 2 for G states (Eqs. 19-29), with leg relabeling.

    Augmented coordinates ``(r_1, q)``, foot 1 free, as in
    :meth:`robot.planar_chain.PlanarChain.impact`; the map is linear in dq.

    Args:
        xp: Array namespace.
        c: Constants.
        q: Stance coordinates before impact, shape (G, n) [rad].
        dq: Stance velocities before impact, shape (G, n) [rad/s].

    Returns:
        ``(dq_plus, impulse)``: relabeled post-impact velocities (G, n) and the
        ground-on-robot impulse at foot 2 (G, 2) [N s].
    """
    G, n = q.shape[0], c.n
    cos, sin = _link_trig(xp, c, q[:, None, :])  # (G, 1, U)
    unit_rates = c.angle_rows.T[None]  # (1, n, U): link rates of a unit rate of each q_i
    vx, vz = _turn(cos, sin, unit_rates, c)  # (G, n, P): Jacobian columns of every point
    m = c.masses
    bx, bz = vx[..., :-1], vz[..., :-1]  # (G, n, B)
    coupling = xp.stack([bx @ m, bz @ m], axis=1)  # (G, 2, n)
    M = (
        xp.einsum("gib,gjb->gij", bx * m, bx)
        + xp.einsum("gib,gjb->gij", bz * m, bz)
        + c.rotational_mass
    )
    J2 = xp.stack([vx[..., -1], vz[..., -1]], axis=1)  # (G, 2, n)
    eye2 = xp.broadcast_to(np.eye(2), (G, 2, 2))
    zero2 = xp.zeros((G, 2, 2))
    K = xp.concatenate(
        [
            xp.concatenate([c.mass * eye2, coupling, -eye2], axis=2),
            xp.concatenate([xp.swapaxes(coupling, 1, 2), M, -xp.swapaxes(J2, 1, 2)], axis=2),
            xp.concatenate([eye2, J2, zero2], axis=2),
        ],
        axis=1,
    )  # (G, n + 4, n + 4)
    momentum = xp.concatenate([coupling, M], axis=1) @ dq[..., None]  # (G, 2 + n, 1)
    rhs = xp.concatenate([momentum, xp.zeros((G, 2, 1))], axis=1)
    solution = xp.linalg.solve(K, rhs)[..., 0]
    size = 2 + n
    return solution[:, 2:size][:, c.swap], solution[:, size:]


# ---------------------------------------------------------------- the stages
def complete(xp: Any, c: OrbitConstants, free: Any, theta_minus: Any) -> tuple[Any, Any]:
    """Impact-invariant alpha (G, n_J, n_alpha + 1) and theta+ (G,) (Eqs. 49-50).

    Args:
        xp: Array namespace.
        c: Constants.
        free: alpha_2 .. alpha_n, shape (G, n_J, n_alpha - 1) [rad].
        theta_minus: Shape (G,) [rad].
    """
    n = free.shape[2] + 1
    alpha_n, alpha_n1 = free[:, :, -1], free[:, :, -2]
    q_minus = xp.concatenate([alpha_n, theta_minus[:, None]], axis=1) @ c.H_inv.T
    start = q_minus[:, c.swap] @ c.H.T
    alpha_0, theta_plus = start[:, :-1], start[:, -1]
    span = theta_minus - theta_plus
    span = xp.where(xp.abs(span) > MIN_SPAN, span, MIN_SPAN)
    slope = n * (alpha_n - alpha_n1) / span[:, None]
    direction = xp.concatenate([slope, xp.ones_like(span)[:, None]], axis=1) @ c.H_inv.T
    dq_plus, _ = impact(xp, c, q_minus, direction)
    rate = dq_plus @ c.theta_row
    rate = xp.where(xp.abs(rate) > TINY, rate, TINY)
    alpha_1 = alpha_0 + (span / n / rate)[:, None] * dq_plus[:, :-1]
    alpha = xp.concatenate([alpha_0[:, :, None], alpha_1[:, :, None], free], axis=2)
    return alpha, theta_plus


def virtual_constraints(
    xp: Any, c: OrbitConstants, alpha: Any, theta_minus: Any, theta_plus: Any
) -> Arrays:
    """theta, q, sigma = dq/dtheta and sigma' = d2q/dtheta2 on the grid (G, N, n)."""
    span = theta_minus - theta_plus
    theta = theta_plus[:, None] + c.s * span[:, None]
    h = alpha @ c.B0.T  # (G, n_J, N)
    h_s = (alpha @ c.B1.T) / span[:, None, None]
    h_ss = (alpha @ c.B2.T) / span[:, None, None] ** 2
    H_inv_T = c.H_inv.T
    q = xp.concatenate([xp.swapaxes(h, 1, 2), theta[..., None]], axis=2) @ H_inv_T
    ones = xp.ones_like(theta)[..., None]
    sigma = xp.concatenate([xp.swapaxes(h_s, 1, 2), ones], axis=2) @ H_inv_T
    sigma_prime = xp.concatenate([xp.swapaxes(h_ss, 1, 2), 0.0 * ones], axis=2) @ H_inv_T
    return {
        "theta": theta,
        "span": span,
        "theta_plus": theta_plus,
        "theta_minus": theta_minus,
        "q": q,
        "sigma": sigma,
        "sigma_prime": sigma_prime,
    }


def cumulative_trapezoid(xp: Any, values: Any, dx: Any) -> Any:
    """Running trapezoidal integrals along axis 1 from 0, shapes (G, N) -> (G, N)."""
    steps = 0.5 * (values[:, 1:] + values[:, :-1]) * dx
    return xp.concatenate([xp.zeros_like(values[:, :1]), xp.cumsum(steps, axis=1)], axis=1)


def positive_part_integral(xp: Any, values: Any, dt: Any) -> Any:
    """Integral of max(values, 0) along axis 1, zero crossings interpolated linearly.

    On each interval the integrand is the linear interpolant; where it changes sign, its
    positive part ``high^2 / (2 (|a| + |b|)) dt`` is integrated exactly.

    Args:
        xp: Array namespace.
        values: Shape (G, N, k).
        dt: Interval lengths, shape (G, N - 1).

    Returns:
        Shape (G, k).
    """
    a, b = values[:, :-1], values[:, 1:]
    crossing = a * b < 0.0
    high = xp.maximum(xp.maximum(a, b), 0.0)
    width = xp.where(crossing, xp.abs(a) + xp.abs(b), 1.0)
    part = xp.where(
        crossing, 0.5 * high * high / width, 0.5 * (xp.maximum(a, 0.0) + xp.maximum(b, 0.0))
    )
    return xp.einsum("gn,gnk->gk", dt, part)


def zero_dynamics(xp: Any, c: OrbitConstants, a: Arrays, slope: Any = 0.0) -> Arrays:
    """The zero dynamics on the grid and its periodic orbit (Eqs. 58-70), on ground of
    ``slope`` rad."""
    g_x, g_z = gravity_components(c.gravity, slope)
    q, sigma, sigma_prime, theta = a["q"], a["sigma"], a["sigma_prime"], a["theta"]
    cos, sin = _link_trig(xp, c, q)
    rates = sigma @ c.angle_rows.T  # (G, N, U) link rates per unit dtheta/dt
    rates_prime = sigma_prime @ c.angle_rows.T
    px, pz = _rotate(cos, sin, xp.ones_like(cos), c)  # positions (G, N, P)
    vx, vz = _turn(cos, sin, rates, c)  # velocities per unit dtheta/dt
    wx, wz = _turn(cos, sin, rates_prime, c)
    cx, cz = _rotate(cos, sin, rates * rates, c)
    kx, kz = wx - cx, wz - cz  # J sigma' + drift(sigma)
    m = c.masses
    M_sigma = (
        _generalized_force(cos, sin, vx[..., :-1] * m, vz[..., :-1] * m, c)
        + sigma @ c.rotational_mass
    )
    K = (
        _generalized_force(cos, sin, kx[..., :-1] * m, kz[..., :-1] * m, c)
        + sigma_prime @ c.rotational_mass
    )
    G_force = _generalized_force(
        cos, sin, xp.zeros_like(vx[..., :-1]) - m * g_x, xp.zeros_like(vx[..., :-1]) - m * g_z, c
    )
    fractions = m / c.mass
    com = xp.stack([px[..., :-1] @ fractions, pz[..., :-1] @ fractions], axis=-1)
    com_rate_z = vz[..., :-1] @ fractions  # d com_z / dtheta along the constraints
    foot_2 = xp.stack([px[..., -1], pz[..., -1]], axis=-1)
    momentum_gain = M_sigma @ c.momentum_row  # (G, N): L1 = gain * dtheta/dt
    f_theta = 1.0 / xp.where(xp.abs(momentum_gain) > TINY, momentum_gain, TINY)
    f_L1 = c.mass * (com[..., 0] * g_z - com[..., 1] * g_x)
    dtheta = theta[:, 1:] - theta[:, :-1]
    V0 = cumulative_trapezoid(xp, f_L1 * momentum_gain, dtheta)
    step_length = foot_2[:, -1, 0]
    delta0 = 1.0 - step_length * c.mass * com_rate_z[:, -1] * f_theta[:, -1]
    V0_minus = V0[:, -1]
    floquet = delta0**2
    L1_minus = -xp.sqrt(xp.maximum(2.0 * V0_minus, TINY) / xp.maximum(1.0 - floquet, TINY))
    L1_plus = delta0 * L1_minus
    L1_squared = L1_plus[:, None] ** 2 + 2.0 * V0
    L1 = -xp.sqrt(xp.maximum(L1_squared, TINY))
    theta_dot = f_theta * L1
    time = cumulative_trapezoid(xp, 1.0 / theta_dot, dtheta)
    return {
        "cos": cos,
        "sin": sin,
        "body_velocity": xp.stack([vx[..., :-1] @ m, vz[..., :-1] @ m], axis=-1),
        "body_curvature": xp.stack([kx[..., :-1] @ m, kz[..., :-1] @ m], axis=-1),
        "swing_rate": xp.stack([vx[..., -1], vz[..., -1]], axis=-1),
        "M_sigma": M_sigma,
        "K": K,
        "G_force": G_force,
        "com": com,
        "swing_foot": foot_2,
        "momentum_gain": momentum_gain,
        "f_theta": f_theta,
        "f_L1": f_L1,
        "V0": V0,
        "step_length": step_length,
        "delta0": delta0,
        "V0_minus": V0_minus,
        "floquet": floquet,
        "L1_minus": L1_minus,
        "L1_plus": L1_plus,
        "L1_squared": L1_squared,
        "L1": L1,
        "theta_dot": theta_dot,
        "time": time,
    }


def spring_torque(xp: Any, c: OrbitConstants, springs: Any, q_J: Any) -> Any:
    """Joint torques of the couplings (Eqs. 37-38) [N m], q_J of shape (G, N, n_J).

    ``|d|^nu`` is written so that its derivatives stay finite where ``d = 0``.
    """
    torque = xp.zeros_like(q_J)
    for j, w in enumerate(c.spring_weights):
        k_plus, k_minus, nu_plus, nu_minus, rest = (springs[j, i] for i in range(5))
        d = q_J @ w.T - rest
        magnitude = xp.abs(d)
        nonzero = magnitude > 0.0
        safe = xp.where(nonzero, magnitude, 1.0)
        power_plus = xp.where(nonzero, safe**nu_plus, 0.0)
        power_minus = xp.where(nonzero, safe**nu_minus, 0.0)
        law = xp.where(d >= 0.0, -k_plus * power_plus, k_minus * power_minus)
        torque = torque + law @ w
    return torque


def state_and_forces(xp: Any, c: OrbitConstants, physics: PhysicsParameters, a: Arrays) -> Arrays:
    """Accelerations, torques, ground force, swing velocity, impulse (Eqs. 4, 5, 17, 24)."""
    A = c.n_J
    sigma, sigma_prime, theta_dot = a["sigma"], a["sigma_prime"], a["theta_dot"]
    M_sigma, K, G_force = a["M_sigma"], a["K"], a["G_force"]
    theta_ddot = -(theta_dot**2 * K[..., A] + G_force[..., A]) / M_sigma[..., A]
    dq = sigma * theta_dot[..., None]
    ddq = sigma * theta_ddot[..., None] + sigma_prime * theta_dot[..., None] ** 2
    tau = M_sigma * theta_ddot[..., None] + K * theta_dot[..., None] ** 2 + G_force
    q_J, dq_J = a["q"][..., :A], dq[..., :A]
    passive = spring_torque(xp, c, physics.springs, q_J) - physics.damping * dq_J
    u = tau[..., :A] - passive
    g_x, g_z = gravity_components(c.gravity, physics.slope)
    lift = xp.stack(
        [xp.zeros_like(theta_dot) - c.mass * g_x, xp.zeros_like(theta_dot) - c.mass * g_z], axis=-1
    )
    ground_force = (
        a["body_velocity"] * theta_ddot[..., None]
        + a["body_curvature"] * theta_dot[..., None] ** 2
        + lift
    )
    swing_velocity = a["swing_rate"] * theta_dot[..., None]
    _, impulse = impact(xp, c, a["q"][:, -1], dq[:, -1])
    return {
        "theta_ddot": theta_ddot,
        "dq": dq,
        "ddq": ddq,
        "u": u,
        "passive": passive,
        "ground_force": ground_force,
        "swing_velocity": swing_velocity,
        "impulse": impulse,
    }


def energies(xp: Any, c: OrbitConstants, physics: PhysicsParameters, a: Arrays) -> Arrays:
    """Consumed electric energy, positive and negative mechanical work per step (Eqs. 75,
    82-84) [J], and the static part [J]."""
    A = c.n_J
    u, dq_J = a["u"], a["dq"][..., :A]
    mechanical = u * dq_J
    static_power = physics.c_stat * u * u
    dt = a["time"][:, 1:] - a["time"][:, :-1]
    powers = xp.concatenate([static_power + mechanical, mechanical, -mechanical], axis=2)
    G = u.shape[0]
    integrals = positive_part_integral(xp, powers, dt).reshape(G, 3, A).sum(axis=2)
    static_sum = static_power.sum(axis=2)
    static = xp.einsum("gn,gn->g", dt, 0.5 * (static_sum[:, 1:] + static_sum[:, :-1]))
    return {
        "consumed": integrals[:, 0],
        "mech_pos": integrals[:, 1],
        "mech_neg": integrals[:, 2],
        "static": static,
    }


def orbit(
    xp: Any,
    c: OrbitConstants,
    physics: PhysicsParameters,
    alpha: Any,
    theta_minus: Any,
    theta_plus: Any,
) -> Arrays:
    """All stages for G gaits: the named arrays of the orbit (see the stage functions)."""
    a = virtual_constraints(xp, c, alpha, theta_minus, theta_plus)
    a.update(zero_dynamics(xp, c, a, physics.slope))
    a.update(state_and_forces(xp, c, physics, a))
    a.update(energies(xp, c, physics, a))
    a.update(step_metrics(xp, c, a))
    return a


def step_metrics(xp: Any, c: OrbitConstants, a: Arrays) -> Arrays:
    """c_T (Eq. 75), the speed (Eq. 76) and the optimizer's guarded objective."""
    step, step_time = a["step_length"], a["time"][:, -1]
    cost = a["consumed"] / (c.weight * xp.where(xp.abs(step) > TINY, step, TINY))
    return {
        "cost_of_transport": cost,
        "speed": step / xp.where(xp.abs(step_time) > MIN_STEP_TIME, step_time, MIN_STEP_TIME),
        "objective": xp.abs(cost * step)
        / xp.where(step < OBJECTIVE_STEP_FLOOR, OBJECTIVE_STEP_FLOOR, step),
    }


def reference_inputs(c: OrbitConstants, physics: PhysicsParameters, X: Any) -> ConstraintInputs:
    """The :class:`ConstraintInputs` of free parameter rows X (G, n_var) by this reference
    (completion, then :func:`orbit`)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    free = X[:, :-1].reshape(len(X), c.n_J, c.degree - 1)
    with np.errstate(all="ignore"):
        alpha, theta_plus = complete(np, c, free, X[:, -1])
        return constraint_inputs(orbit(np, c, physics, alpha, X[:, -1], theta_plus))


def assembled_flat(program: Any, arrays: ConstraintInputs, target_speed: float | None) -> Any:
    """c_T, speed, then the rows of every block (G, 2 + m) of orbit arrays, assembled in
    numpy by ``constraint_rows`` (what :meth:`hzd.GaitProgram.flat_values` maps)."""
    from hzdwalk.hzd.constraint_set import constraint_rows

    with np.errstate(all="ignore"):
        rows = constraint_rows(np, program.constants, program.physics, arrays, target_speed)
    columns = [arrays.cost_of_transport[:, None], arrays.speed[:, None], *rows.values()]
    return np.concatenate(columns, axis=1)


def assembled_tangents(
    program: Any, tangents: ConstraintInputs, target_speed: float | None
) -> Any:
    """Derivatives of :func:`assembled_flat` (directions, 2 + m): every block is affine in
    the arrays, so its derivative is the same function of their tangents less its value at
    zero."""
    from dataclasses import fields

    zeros = ConstraintInputs(
        **{f.name: np.zeros_like(getattr(tangents, f.name)[:1]) for f in fields(tangents)}
    )
    offset = assembled_flat(program, zeros, target_speed)
    flat = assembled_flat(program, tangents, target_speed)
    flat[:, 2:] -= offset[:, 2:]
    return flat


def stacked(parts: list[ConstraintInputs]) -> ConstraintInputs:
    """One :class:`ConstraintInputs` of several gaits (leading axes concatenated)."""
    from dataclasses import fields

    return ConstraintInputs(
        **{
            f.name: np.concatenate([getattr(p, f.name) for p in parts])
            for f in fields(ConstraintInputs)
        }
    )


def program_assembly(program: Any, X: Any, target_speed: float | None) -> Any:
    """:func:`assembled_flat` of the program's own arrays at rows X (G, 2 + m)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    return assembled_flat(program, stacked([program.arrays(x)[0] for x in X]), target_speed)


def reference_flat(program: Any, X: Any, target_speed: float | None) -> Any:
    """c_T, speed and the rows (G, 2 + m) of a :class:`hzd.GaitProgram` assembled from
    this reference's arrays."""
    arrays = reference_inputs(program.constants, program.physics, X)
    return assembled_flat(program, arrays, target_speed)
