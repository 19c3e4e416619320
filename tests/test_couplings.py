"""Elastic couplings (Eqs. 37-41) and the actuator model (Eqs. 43-44)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.robot import ActuatorModel, ElasticCoupling, InvalidParameterError, PowerLawSpring

SPRINGS = [
    ("leg_leg", PowerLawSpring.symmetric(940.0)),
    ("leg_leg", PowerLawSpring.symmetric(400.0, nu=2.5)),
    ("trunk_leg", PowerLawSpring(300.0, 80.0, 1.0, 1.0, 3.42 - np.pi)),
    ("trunk_leg", PowerLawSpring(150.0, 90.0, 1.7, 2.3, 0.1)),
]


@pytest.mark.parametrize("kind,spring", SPRINGS)
def test_torque_is_minus_energy_gradient(biped, kind, spring, rng):
    _torque_is_minus_energy_gradient(biped.passive_elements([ElasticCoupling(kind, spring)]),
                                     rng.uniform(-0.9, 0.9, (10, 2)))  # fmt: skip


def _torque_is_minus_energy_gradient(passive, samples: np.ndarray) -> None:
    """At each q_J of ``samples``, the springs' joint torques are minus the central
    differences of their energy."""
    for q_J in samples:
        gradient = np.zeros(len(q_J))
        for i in range(len(q_J)):
            e = np.zeros(len(q_J))
            e[i] = 1e-6
            gradient[i] = (passive.spring_energy(q_J + e) - passive.spring_energy(q_J - e)) / 2e-6
        assert_allclose(passive.spring_torque(q_J), -gradient, rtol=1e-6, atol=1e-6)


def test_leg_leg_acts_on_relative_angle(biped):
    passive = biped.passive_elements([ElasticCoupling("leg_leg", PowerLawSpring.symmetric(940))])
    # phi = hip_2 - hip_1 = 0.2: torque -940 * 0.2 on hip 2, +188 on hip 1
    assert_allclose(passive.spring_torque(np.array([0.1, 0.3])), [188.0, -188.0])
    assert_allclose(passive.spring_energy(np.array([0.1, 0.3])), 0.5 * 940 * 0.2**2)


def test_trunk_leg_piecewise_law(biped):
    spring = PowerLawSpring(200.0, 50.0, 1.0, 2.0, rest_angle=0.1)
    passive = biped.passive_elements([ElasticCoupling("trunk_leg", spring)])
    torque = passive.spring_torque(np.array([0.3, -0.1]))
    assert_allclose(torque, [-200.0 * 0.2, 50.0 * 0.2**2])


def test_combination_and_batch(biped, rng):
    couplings = [ElasticCoupling(k, s) for k, s in SPRINGS[:3:2]]
    passive = biped.passive_elements(couplings, damping=8.0)
    q_J = rng.uniform(-0.5, 0.5, (7, 2))
    dq_J = rng.uniform(-2, 2, (7, 2))
    batch = passive.torque(q_J, dq_J)
    for k in range(7):
        single = sum(biped.passive_elements([c]).spring_torque(q_J[k]) for c in couplings)
        assert_allclose(batch[k], single - 8.0 * dq_J[k])


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"k_plus": -1.0, "k_minus": 1.0}, "k_plus"),
        ({"k_plus": 1.0, "k_minus": 1.0, "nu_plus": 0.0}, "nu_plus"),
        ({"k_plus": float("nan"), "k_minus": 1.0}, "k_plus"),
    ],
)
def test_invalid_spring_parameters(kwargs, name):
    with pytest.raises(InvalidParameterError, match=name):
        PowerLawSpring(**kwargs)


def test_unknown_coupling_kind():
    with pytest.raises(InvalidParameterError, match="leg_leg"):
        ElasticCoupling("knee_knee", PowerLawSpring.symmetric(1.0))


def test_actuator_power_positive_part():
    actuator = ActuatorModel()
    u = np.array([10.0, -10.0, 10.0])
    dq = np.array([1.0, 1.0, -2.0])
    assert_allclose(actuator.electric_power(u, dq), [0.181 + 10, 0.181 - 10, 0.181 - 20])
    assert_allclose(actuator.consumed_power(u, dq), [10.181, 0.0, 0.0])
    with pytest.raises(InvalidParameterError, match="c_stat"):
        ActuatorModel(c_stat=-1.0)


KNEED = [
    ("knee", PowerLawSpring(40.0, 90.0, 1.0, 1.5, -0.4)),
    ("trunk_shank", PowerLawSpring(60.0, 30.0, 2.0, 1.0, -0.2)),
    ("shank_shank", PowerLawSpring.symmetric(25.0, nu=1.3)),
    ("leg_leg", PowerLawSpring.symmetric(65.6)),
]


@pytest.mark.parametrize("kind,spring", KNEED)
def test_kneed_kinds_torque_is_minus_energy_gradient(kind, spring, rng):
    """The knee couplings of rabbit5 (Sec. 5's outlook): each joint torque is minus the
    central difference of the springs' energy, and the angle is the kind's relative angle
    (thigh-shank: the knee; trunk-shank: hip + knee; shank-shank: the shanks' difference)."""
    from hzdwalk.robot import load_biped

    rabbit = load_biped("rabbit5")
    passive = rabbit.passive_elements([ElasticCoupling(kind, spring)])
    _torque_is_minus_energy_gradient(passive, rng.uniform(-0.9, 0.3, (10, 4)))
    q_J = np.array([0.1, -0.5, -0.2, -0.3])  # hip_1, knee_1, hip_2, knee_2
    angle = {
        "knee": [-0.5, -0.3],
        "trunk_shank": [-0.4, -0.5],
        "shank_shank": [-0.5 - -0.4],
        "leg_leg": [-0.3],
    }[kind]
    expected = sum(spring.energy(np.array(angle)))
    assert_allclose(passive.spring_energy(q_J), expected, rtol=1e-12)


def test_knee_kinds_need_knees_and_custom_rows_replay(biped):
    with pytest.raises(InvalidParameterError, match="knee on each leg"):
        biped.passive_elements([ElasticCoupling("knee", PowerLawSpring.symmetric(1.0))])\
            .spring_torque(np.zeros(2))  # fmt: skip
    custom = ElasticCoupling("hip_pair", PowerLawSpring.symmetric(100.0), ((1.0, 1.0),))
    assert_allclose(biped.passive_elements([custom]).spring_torque(np.array([0.1, 0.2])),
                    [-30.0, -30.0])  # fmt: skip
    from hzdwalk.hzd.gait_file import coupling_from_dict, coupling_to_dict

    assert coupling_from_dict(coupling_to_dict(custom)) == custom


@pytest.mark.parametrize("kind,spring", KNEED[:3])
def test_passive_motion_with_a_knee_spring_conserves_energy(kind, spring):
    """rabbit5 in stance, unactuated but for the spring of each knee kind (Pinocchio's
    dynamics): kinetic + gravity + spring energy stays constant over 0.5 s (1e-8), and it
    would not without the spring's energy (the spring does work)."""
    from scipy.integrate import solve_ivp

    from hzdwalk.robot import load_biped

    rabbit = load_biped("rabbit5")
    passive = rabbit.passive_elements([ElasticCoupling(kind, spring)])
    n, weight = rabbit.n, rabbit.total_mass * rabbit.gravity
    rng = np.random.default_rng(3)
    x0 = np.concatenate([rng.uniform(-0.3, 0.1, n), rng.uniform(-1.0, 1.0, n)])

    def rhs(_t, x):
        torque = passive.spring_torque(x[: n - 1])
        return np.concatenate([x[n:], rabbit.stance_accelerations(x[:n], x[n:], torque)])

    def energies(x):
        terms = rabbit.stance_terms(x[:n], x[n:])
        mechanical = 0.5 * x[n:] @ terms.M @ x[n:] + weight * terms.com[1]
        return mechanical, float(passive.spring_energy(x[: n - 1]))

    sol = solve_ivp(rhs, (0.0, 0.5), x0, method="DOP853", rtol=1e-11, atol=1e-11)
    assert sol.success
    (m0, s0), (m1, s1) = energies(sol.y[:, 0]), energies(sol.y[:, -1])
    assert abs((m1 + s1) - (m0 + s0)) < 1e-8 * abs(m0 + s0)
    assert abs(s1 - s0) > 1e-4, "the spring did no work: the check would not see it"
