"""Shared fixtures: seeded RNG, random trajectories, and the real sample folder."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.geometry import Sim3, se3_from_rt
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.run.config_files import real_data_root

REPO = Path(__file__).resolve().parents[1]
BAD_INPUT = REPO / "tests" / "data" / "bad_input"


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(0)


@pytest.fixture
def real_data() -> Path:
    root = real_data_root()
    if not root.is_dir():
        pytest.skip(f"real samples not found at {root} (set HARNESS_REAL_DATA)")
    return root


@pytest.fixture(scope="session")
def tiny_suite(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The tiny synthetic suite in the six native layouts, generated once per test session."""
    from romeo_harness.datasets.synthetic.suite import generate_suite

    return generate_suite("tiny", tmp_path_factory.mktemp("tiny_suite"), seed=0)


def random_trajectory(rng: np.random.Generator, n: int = 200, dt_s: float = 0.1) -> Trajectory:
    """A smooth 3D random walk with rotating cameras: non-degenerate for every alignment."""
    steps = rng.normal(size=(n, 3)) * 0.05 + np.array([0.1, 0.02, 0.01])
    positions = np.cumsum(steps, axis=0)
    rotvecs = np.cumsum(rng.normal(size=(n, 3)) * 0.02, axis=0)
    rot = Rotation.from_rotvec(rotvecs).as_matrix()
    stamps = 1000.0 + dt_s * np.arange(n)
    return Trajectory(stamps, se3_from_rt(rot, positions))


def random_sim3(rng: np.random.Generator, scale: float = 1.0) -> Sim3:
    return Sim3(Rotation.random(random_state=rng).as_matrix(), rng.normal(size=3) * 5.0, scale)
