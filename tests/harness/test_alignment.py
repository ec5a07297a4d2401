"""Association and alignment: recovery of known transforms, degenerate input raises."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.alignment import align, fit_alignment, umeyama
from romeo_harness.core.association import associate, interpolate_poses
from romeo_harness.core.errors import AlignmentError, AssociationError
from romeo_harness.core.geometry import Sim3
from romeo_harness.core.trajectory import Trajectory
from tests.conftest import random_sim3, random_trajectory


@pytest.mark.parametrize("scale", [1.0, 0.01, 1.234, 75.0])
def test_sim3_alignment_recovers_transform(rng, scale):
    ref = random_trajectory(rng)
    truth = random_sim3(rng, scale)
    est = ref.transformed(truth.inverse())  # est_world = truth^-1 (ref_world)
    aligned, fitted = align(ref=ref, est=est, mode="sim3")
    np.testing.assert_allclose(aligned.world_from_cam, ref.world_from_cam, atol=1e-9)
    assert fitted.scale == pytest.approx(scale, rel=1e-12)
    np.testing.assert_allclose(fitted.rotation, truth.rotation, atol=1e-12)


def test_se3_alignment_recovers_rigid_transform(rng):
    ref = random_trajectory(rng)
    est = ref.transformed(random_sim3(rng, 1.0))
    aligned, fitted = align(ref=ref, est=est, mode="se3")
    np.testing.assert_allclose(aligned.world_from_cam, ref.world_from_cam, atol=1e-9)
    assert fitted.scale == 1.0


def test_se3_keeps_scale_error_and_sim3_removes_it(rng):
    ref = random_trajectory(rng)
    est = ref.transformed(Sim3(np.eye(3), np.zeros(3), 0.5))
    se3_aligned, _ = align(ref=ref, est=est, mode="se3")
    assert np.abs(se3_aligned.positions_m - ref.positions_m).max() > 0.1
    sim3_aligned, fit = align(ref=ref, est=est, mode="sim3")
    assert fit.scale == pytest.approx(2.0, rel=1e-12)


def test_scale_only_alignment_recovers_scale_about_origin(rng):
    ref = random_trajectory(rng)
    est = ref.transformed(Sim3(np.eye(3), np.zeros(3), 0.25))
    aligned, fit = align(ref=ref, est=est, mode="scale")
    np.testing.assert_allclose(fit.rotation, np.eye(3))
    np.testing.assert_allclose(aligned.positions_m, ref.positions_m, atol=1e-9)


def test_origin_alignment_makes_first_poses_coincide(rng):
    ref = random_trajectory(rng)
    est = random_trajectory(np.random.default_rng(7))
    aligned, _ = align(ref=ref, est=est, mode="origin")
    np.testing.assert_allclose(aligned.world_from_cam[0], ref.world_from_cam[0], atol=1e-12)


@pytest.mark.parametrize("up_axis", [0, 1, 2])
def test_posyaw_recovers_yaw_and_translation_only(rng, up_axis):
    ref = random_trajectory(rng)
    axis = np.zeros(3)
    axis[up_axis] = 1.0
    truth = Sim3(Rotation.from_rotvec(axis * 0.7).as_matrix(), np.array([1.0, -2.0, 3.0]), 1.0)
    est = ref.transformed(truth.inverse())
    fit = fit_alignment(ref=ref, est=est, mode="posyaw", up_axis=up_axis)
    np.testing.assert_allclose(fit.rotation, truth.rotation, atol=1e-12)
    np.testing.assert_allclose(fit.translation, truth.translation, atol=1e-9)


def test_alignment_on_first_n_frames_only(rng):
    ref = random_trajectory(rng)
    est = ref.transformed(random_sim3(rng, 1.0))
    # Corrupt the tail: a fit on the first 50 poses is unaffected by it.
    poses = est.world_from_cam.copy()
    poses[100:, :3, 3] += 10.0
    est = Trajectory(est.timestamps_s, poses)
    aligned, _ = align(ref=ref, est=est, mode="se3", num_frames=50)
    np.testing.assert_allclose(aligned.positions_m[:50], ref.positions_m[:50], atol=1e-9)
    assert np.abs(aligned.positions_m[100:] - ref.positions_m[100:]).min() > 1.0


def test_identity_alignment_of_identical_trajectories(rng):
    ref = random_trajectory(rng)
    fit = fit_alignment(ref=ref, est=ref, mode="sim3")
    np.testing.assert_allclose(fit.matrix(), np.eye(4), atol=1e-12)


def test_degenerate_inputs_raise():
    t = np.arange(10.0)
    static = Trajectory.from_positions(t, np.ones((10, 3)))
    line = Trajectory.from_positions(t, np.outer(t, [1.0, 2.0, 3.0]))
    moving = Trajectory.from_positions(t, np.column_stack([t, np.sin(t), np.cos(t)]))
    with pytest.raises(AlignmentError, match="static"):
        align(ref=moving, est=static, mode="sim3")
    with pytest.raises(AlignmentError, match="static"):
        align(ref=static, est=moving, mode="se3")
    with pytest.raises(AlignmentError, match="collinear"):
        align(ref=line, est=line, mode="se3")
    with pytest.raises(AlignmentError, match="at least 3"):
        umeyama(moving.positions_m[:2], moving.positions_m[:2], with_scale=True)
    with pytest.raises(AlignmentError, match="horizontal"):
        vertical = Trajectory.from_positions(t, np.outer(t, [0.0, 0.0, 1.0]))
        align(ref=vertical, est=vertical, mode="posyaw")
    with pytest.raises(AlignmentError, match="matched first"):
        align(ref=moving, est=moving.subset(slice(0, 5)), mode="se3")


def test_nearly_straight_drive_still_aligns(rng):
    """A straight road with 1 cm of lateral wobble is not 'collinear' (KITTI 04-like)."""
    t = np.arange(300.0)
    pos = np.column_stack([0.01 * rng.normal(size=300), 0.01 * rng.normal(size=300), 1.3 * t])
    ref = Trajectory.from_positions(t, pos)
    aligned, _ = align(ref=ref, est=ref.transformed(random_sim3(rng, 1.0)), mode="se3")
    np.testing.assert_allclose(aligned.positions_m, ref.positions_m, atol=1e-6)


# --------------------------------------------------------------------------- association


def _traj(stamps):
    stamps = np.asarray(stamps, float)
    return Trajectory.from_positions(stamps, np.column_stack([stamps, stamps**2, 0 * stamps]))


def test_association_is_one_to_one_nearest_within_max_dt():
    ref = _traj([0.0, 1.0, 2.0, 3.0])
    est = _traj([0.004, 0.006, 1.02, 2.009, 5.0])
    assoc = associate(ref=ref, est=est, max_dt_s=0.01)
    # 0.004 and 0.006 both want ref 0: the closer (0.004) wins; 1.02 is too far; 5.0 too.
    np.testing.assert_array_equal(assoc.est_index, [0, 3])
    np.testing.assert_array_equal(assoc.ref_index, [0, 2])
    assert assoc.n_matched == 2 and assoc.n_est == 5 and assoc.n_ref == 4


def test_association_offset_and_no_overlap():
    ref = _traj([10.0, 11.0, 12.0])
    est = _traj([0.0, 1.0, 2.0])
    with pytest.raises(AssociationError, match="no estimate pose within"):
        associate(ref=ref, est=est)
    assoc = associate(ref=ref, est=est, offset_s=10.0)
    assert assoc.n_matched == 3


def test_association_skips_invalid_poses():
    ref = _traj([0.0, 1.0, 2.0])
    est = Trajectory(ref.timestamps_s, ref.world_from_cam, np.array([True, False, True]))
    np.testing.assert_array_equal(associate(ref=ref, est=est).est_index, [0, 2])


def test_interpolation_of_reference_at_estimate_stamps(rng):
    ref = random_trajectory(rng, n=50, dt_s=0.01)
    mid = (ref.timestamps_s[10] + ref.timestamps_s[11]) / 2
    est = _traj([mid])
    assoc = associate(ref=ref, est=est, interpolate=True)
    np.testing.assert_allclose(
        assoc.ref.positions_m[0], (ref.positions_m[10] + ref.positions_m[11]) / 2, atol=1e-12
    )
    half = Rotation.from_matrix(ref.rotations[10]) * Rotation.from_rotvec(
        (Rotation.from_matrix(ref.rotations[10]).inv() * Rotation.from_matrix(ref.rotations[11])).as_rotvec() / 2
    )
    np.testing.assert_allclose(assoc.ref.rotations[0], half.as_matrix(), atol=1e-12)
    # Exact stamps interpolate to the samples themselves.
    same = interpolate_poses(ref, ref.timestamps_s)
    np.testing.assert_allclose(same.world_from_cam, ref.world_from_cam, atol=1e-12)
