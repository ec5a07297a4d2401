import numpy as np
import pytest

from romeo_harness.core.errors import TrajectoryError
from romeo_harness.core.trajectory import Trajectory
from tests.conftest import random_sim3, random_trajectory


def test_construction_rejects_bad_input(rng):
    good = random_trajectory(rng, n=5)
    poses = good.world_from_cam.copy()
    with pytest.raises(TrajectoryError, match="strictly increase"):
        Trajectory(np.array([0.0, 1.0, 1.0, 2.0, 3.0]), poses)
    with pytest.raises(TrajectoryError, match="not finite"):
        Trajectory(np.array([0.0, 1.0, np.nan, 2.0, 3.0]), poses)
    bad = poses.copy()
    bad[2, 0, 0] = 2.0
    with pytest.raises(TrajectoryError, match="pose 2 rotation is not orthonormal"):
        Trajectory(good.timestamps_s, bad)
    bad = poses.copy()
    bad[1, :3, 0] *= -1  # a reflection: orthonormal but det -1
    with pytest.raises(TrajectoryError, match="pose 1 rotation"):
        Trajectory(good.timestamps_s, bad)
    bad = poses.copy()
    bad[3, 1, 3] = np.inf
    with pytest.raises(TrajectoryError, match="pose 3 has non-finite"):
        Trajectory(good.timestamps_s, bad)
    with pytest.raises(TrajectoryError, match="poses must be"):
        Trajectory(good.timestamps_s, poses[:4])


def test_trajectory_is_immutable_and_transformed_returns_new(rng):
    traj = random_trajectory(rng, n=10)
    with pytest.raises(ValueError):
        traj.world_from_cam[0, 0, 3] = 1.0
    before = traj.world_from_cam.copy()
    moved = traj.transformed(random_sim3(rng, 2.0))
    np.testing.assert_array_equal(traj.world_from_cam, before)
    assert not np.allclose(moved.positions_m, traj.positions_m)
    # Rotations stay rotations under a scaled transform.
    np.testing.assert_allclose(np.linalg.det(moved.rotations), 1.0, atol=1e-12)
