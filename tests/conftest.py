"""Shared fixtures: the bundled robot, its closed-form twin and seeded random states."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

from closed_form_3link import ThreeLink

from hzdwalk.optim.executors import single_thread
from hzdwalk.robot import PlanarBiped, load_biped

# Every inner solve of the toolkit runs with one BLAS thread (optim.executors.single_thread);
# the tests do too from the start, so that no result depends on which test ran first
# (threaded BLAS rounds differently, and an SLSQP path can follow the rounding).
single_thread()


@pytest.fixture(scope="session", autouse=True)
def compiled_code() -> None:
    """Compile (or load) the kernels before the first test, as a run's parent does: no
    test's timing or captured output then depends on whether it came first on a fresh
    clone (the first compilation takes about a minute and is announced on stderr)."""
    from hzdwalk.optim.compiled_code import prepare_compiled_code

    prepare_compiled_code()


@pytest.fixture(scope="session")
def biped() -> PlanarBiped:
    return load_biped("bauer2015")


@pytest.fixture(scope="session")
def closed_form() -> ThreeLink:
    return ThreeLink()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20151)


def random_states(rng: np.random.Generator, count: int = 8):
    """Stance states (q, dq) with hips in +-0.8 rad, pitch in +-0.5 rad, rates in +-3 rad/s."""
    for _ in range(count):
        q = np.array([rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), rng.uniform(-0.5, 0.5)])
        dq = rng.uniform(-3.0, 3.0, size=3)
        yield q, dq
