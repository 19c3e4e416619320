"""The flight phase's closed form against Pinocchio's free-floating dynamics."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.flight_phase import BallisticFlight, bezier_joint_path, joined_joint_path
from hzdwalk.optim.run_settings import cached_biped

DURATION = 0.25  # s, a long flight for a run


def _takeoff(biped, seed):
    """A takeoff state about the standing pose, seeded, and a Bezier joint path from it."""
    rng = np.random.default_rng(seed)
    q = biped.full_configuration(biped.standing_pose() + rng.normal(0.0, 0.1, biped.n))
    v = np.zeros(biped.model.nv)
    v[[biped.base_x_index, biped.base_z_index]] = [2.5, 1.2]  # forward and up [m/s]
    v[biped.pitch_index] = rng.normal(0.0, 0.5)
    v[biped.actuated_index] = rng.normal(0.0, 2.0, len(biped.actuated_index))
    degree = 5
    q_J, dq_J = q[biped.actuated_index], v[biped.actuated_index]
    alpha = q_J[:, None] + rng.normal(0.0, 0.3, (len(q_J), degree + 1))
    alpha[:, 0] = q_J
    alpha[:, 1] = q_J + dq_J * DURATION / degree  # the path leaves with the takeoff rates
    return q, v, bezier_joint_path(alpha, DURATION)


def _free_floating(biped, q0, v0, path, t_end):
    """Pinocchio's dynamics M dv/dt + h = S^T u with the actuated joints on ``path``: the
    unactuated rows (base x, z, pitch) give the base accelerations; integrated to 1e-13."""
    b = biped
    base = np.array([b.base_x_index, b.base_z_index, b.pitch_index])
    joints = b.actuated_index

    def rhs(t, y):
        q_J, dq_J, ddq_J = path(t)
        q, v = q0.copy(), v0.copy()
        q[base], v[base] = y[:3], y[3:]
        q[joints], v[joints] = q_J, dq_J
        M, h = b.mass_matrix_full(q), b.bias_full(q, v)
        drive = -h[base] - M[np.ix_(base, joints)] @ ddq_J
        acceleration = np.linalg.solve(M[np.ix_(base, base)], drive)
        return np.concatenate([y[3:], acceleration])

    y0 = np.concatenate([q0[base], v0[base]])
    times = np.atleast_1d(t_end)
    run = solve_ivp(
        rhs, (0.0, times[-1]), y0, method="DOP853", rtol=1e-13, atol=1e-13, t_eval=times
    )
    assert run.success, run.message
    states = []
    for k, t in enumerate(times):
        q, v = q0.copy(), v0.copy()
        q[base], v[base] = run.y[:3, k], run.y[3:, k]
        q[joints], v[joints] = path(t)[:2]
        states.append((q, v))
    return states if np.ndim(t_end) else states[0]


@pytest.mark.parametrize(("robot", "seed"), [("bauer2015", 0), ("rabbit5", 1)])
def test_flight_in_closed_form_is_the_free_floating_motion(robot, seed):
    biped = cached_biped(robot)
    q0, v0, path = _takeoff(biped, seed)
    flight = BallisticFlight(biped, q0, v0, path)
    for t in (0.5 * DURATION, DURATION):
        q_ref, v_ref = _free_floating(biped, q0, v0, path, t)
        q, v = flight.state(t)
        assert_allclose(q, q_ref, rtol=0, atol=1e-8)
        assert_allclose(v, v_ref, rtol=0, atol=1e-8)
        # the reference conserves the momentum about the CoM and flies the CoM ballistically
        momentum = biped.angular_momentum(q_ref, v_ref, biped.center_of_mass(q_ref))
        assert abs(momentum - flight.angular_momentum) < 1e-8
        com, com_velocity = flight.com(t)
        assert_allclose(biped.center_of_mass(q_ref), com, rtol=0, atol=1e-8)
        assert_allclose(biped.com_jacobian(q_ref) @ v_ref, com_velocity, rtol=0, atol=1e-8)
    q, v = flight.state(0.0)
    assert_allclose(q, q0, rtol=0, atol=1e-12)
    assert_allclose(v, v0, rtol=0, atol=1e-12)


def test_the_centroidal_row_is_the_angular_momentum_about_the_com():
    biped = cached_biped("bauer2015")
    rng = np.random.default_rng(3)
    q = biped.full_configuration(biped.standing_pose() + rng.normal(0.0, 0.2, biped.n))
    v = rng.normal(0.0, 1.0, biped.model.nv)
    row = biped.centroidal_angular_row(q)
    about_com = biped.angular_momentum(q, v, biped.center_of_mass(q))
    assert abs(row @ v - about_com) < 1e-10
    assert np.all(row[[biped.base_x_index, biped.base_z_index]] == 0.0)
    assert row[biped.pitch_index] > 0  # the whole robot's inertia about its CoM
    # the CoM Jacobian against central differences
    h, jacobian = 1e-6, biped.com_jacobian(q)
    for k in range(biped.model.nv):
        e = np.zeros(biped.model.nv)
        e[k] = h
        column = (biped.center_of_mass(q + e) - biped.center_of_mass(q - e)) / (2 * h)
        assert_allclose(jacobian[:, k], column, rtol=0, atol=1e-8)


def test_a_path_that_does_not_start_at_takeoff_is_refused():
    biped = cached_biped("bauer2015")
    q0, v0, path = _takeoff(biped, 0)
    moved = v0.copy()
    moved[biped.actuated_index[0]] += 0.1
    with pytest.raises(InvalidGaitError, match="flight path at takeoff"):
        BallisticFlight(biped, q0, moved, path)
    with pytest.raises(InvalidGaitError, match="flight path"):
        bezier_joint_path(np.zeros((2, 2)), DURATION)
    with pytest.raises(InvalidGaitError, match="flight path degree"):
        joined_joint_path((np.zeros(2), np.zeros(2)), (np.zeros(2), np.zeros(2)), DURATION, 2)


def _rigid_hop(biped, lift=0.05, rise=0.5):
    """Legs spread, both feet ``lift`` above the ground, moving up at ``rise`` [m/s] with
    no rotation: with the joints held, the whole robot flies as one rigid body."""
    stance = biped.standing_pose().copy()
    stance[biped.description.n_actuated - 1] += 0.4  # open the second hip
    q = biped.full_configuration(stance, (0.0, lift))
    v = np.zeros(biped.model.nv)
    v[[biped.base_x_index, biped.base_z_index]] = [1.0, rise]
    q_J = q[biped.actuated_index]
    return q, v, bezier_joint_path(np.repeat(q_J[:, None], 3, axis=1), 1.0)


@pytest.mark.parametrize("robot", ["bauer2015", "rabbit5"])
def test_touchdown_time_of_a_rigid_hop_is_the_ballistic_one(robot):
    biped = cached_biped(robot)
    q0, v0, path = _rigid_hop(biped)
    flight = BallisticFlight(biped, q0, v0, path)
    g, rise = biped.gravity, 0.5
    heights = [flight.foot_height(0.0, foot) for foot in (0, 1)]
    assert min(heights) > 0
    for foot in (0, 1):
        expected = (rise + np.sqrt(rise**2 + 2 * g * heights[foot])) / g
        t = flight.touchdown_time(1.0, foot)
        assert t is not None and abs(t - expected) < 1e-10, (foot, t, expected)
        assert abs(flight.foot_height(t, foot)) < 1e-10
    assert flight.touchdown_time(0.1) is None  # still in the air


def test_touchdown_impact_stops_the_foot_and_keeps_the_momentum_about_it():
    """The plastic touchdown of a robot in flight: foot 2 at rest after it, the angular
    momentum about its contact point unchanged (the impulse acts there), and the same
    equations as the walking impact when foot 1 was at rest before."""
    biped = cached_biped("rabbit5")
    rng = np.random.default_rng(7)
    q = biped.full_configuration(biped.standing_pose() + rng.normal(0.0, 0.1, biped.n))
    v = rng.normal(0.0, 1.0, biped.model.nv)
    result = biped.touchdown_impact(q, v)
    foot = biped.foot_frame_ids[1]
    assert_allclose(biped.frame_jacobian(q, foot) @ result.v_full_plus, 0.0, atol=1e-12)
    contact = biped.frame_position(q, foot)
    before = biped.angular_momentum(q, v, contact)
    after = biped.angular_momentum(q, result.v_full_plus, contact)
    assert abs(after - before) < 1e-10 * max(1.0, abs(before))
    # linear momentum changes by the impulse
    mass = biped.total_mass
    change = mass * biped.com_jacobian(q) @ (result.v_full_plus - v)
    assert_allclose(change, result.impulse, rtol=0, atol=1e-10)
    # with foot 1 at rest before, the walking impact's equations
    stance = q[biped.stance_index]
    dq = rng.normal(0.0, 1.0, biped.n)
    walking = biped.impact(stance, dq)
    flying = biped.touchdown_impact(q, biped.stance_embedding(q) @ dq)
    assert_allclose(flying.dq_plus, walking.dq_plus, rtol=0, atol=1e-12)
    assert_allclose(flying.impulse, walking.impulse, rtol=0, atol=1e-12)
    assert_allclose(flying.q_plus, walking.q_plus, rtol=0, atol=0)


def test_a_flight_lands_the_swing_foot_at_the_touchdown_joint_state():
    """rabbit5 leaving the ground upward: the flight found reaches the wanted joint angles
    and rates as the swing foot lands, and the foot is above the ground before."""
    from hzdwalk.hzd.flight_phase import flight_to_touchdown

    biped = cached_biped("rabbit5")
    q0, v0, _ = _rigid_hop(biped, lift=0.02, rise=0.6)
    rng = np.random.default_rng(11)
    q_J = q0[biped.actuated_index]
    v0[biped.actuated_index] = rng.normal(0.0, 0.5, len(q_J))
    target = (q_J + rng.normal(0.0, 0.1, len(q_J)), rng.normal(0.0, 0.5, len(q_J)))
    found = flight_to_touchdown(biped, q0, v0, target, longest=0.5)
    assert found is not None
    flight, duration = found
    assert 0.05 < duration < 0.5
    assert abs(flight.foot_height(duration)) < 1e-9
    q_J_end, dq_J_end, _ = flight.joints(duration)
    assert_allclose(q_J_end, target[0], rtol=0, atol=1e-12)
    assert_allclose(dq_J_end, target[1], rtol=0, atol=1e-12)
    first = flight.touchdown_time(duration * 1.05)
    assert first is not None and abs(first - duration) < 1e-9  # no earlier touch
    assert flight_to_touchdown(biped, q0, v0, target, longest=0.05) is None  # still flying
