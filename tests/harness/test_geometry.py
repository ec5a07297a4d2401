import numpy as np
from scipy.spatial.transform import Rotation

from romeo_harness.core.geometry import (
    invert_se3,
    matrix_from_quat_xyzw,
    quat_xyzw_from_matrix,
    relative_se3,
    rotation_angle_rad,
    se3_from_rt,
)
from tests.conftest import random_sim3


def test_quaternion_round_trip(rng):
    quat = Rotation.random(50, random_state=rng).as_quat(canonical=True)
    back = quat_xyzw_from_matrix(matrix_from_quat_xyzw(quat))
    np.testing.assert_allclose(back, quat, atol=1e-12)


def test_invert_se3_gives_identity(rng):
    poses = se3_from_rt(Rotation.random(20, random_state=rng).as_matrix(), rng.normal(size=(20, 3)))
    np.testing.assert_allclose(invert_se3(poses) @ poses, np.broadcast_to(np.eye(4), poses.shape), atol=1e-12)
    np.testing.assert_allclose(relative_se3(poses, poses), np.broadcast_to(np.eye(4), poses.shape), atol=1e-12)


def test_rotation_angle_exact_for_small_and_large_angles():
    angles = np.array([1e-9, 1e-6, 1e-3, 0.5, 3.0, np.pi - 1e-7])
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    rot = Rotation.from_rotvec(angles[:, None] * axis).as_matrix()
    np.testing.assert_allclose(rotation_angle_rad(rot), angles, rtol=1e-7)
    # arccos((tr - 1) / 2) cannot resolve 1e-9 rad at all: the reason for atan2.
    assert np.arccos(np.clip((np.trace(rot[0]) - 1) / 2, -1, 1)) == 0.0


def test_sim3_inverse_and_compose(rng):
    a, b = random_sim3(rng, 2.5), random_sim3(rng, 0.3)
    points = rng.normal(size=(10, 3))
    np.testing.assert_allclose(a.inverse().apply_to_points(a.apply_to_points(points)), points, atol=1e-12)
    np.testing.assert_allclose(
        a.compose(b).apply_to_points(points), a.apply_to_points(b.apply_to_points(points)), atol=1e-12
    )
    np.testing.assert_allclose(a.compose(b).matrix(), a.matrix() @ b.matrix(), atol=1e-12)
