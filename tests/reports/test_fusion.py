"""Back-projection and fusion: known depths and poses land where the geometry says."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.camera import Camera
from romeo_harness.core.geometry import Sim3, se3_from_rt
from romeo_harness.report.export.fusion import (
    FusionConfig,
    Keyframe,
    backproject,
    depth_agreement,
    depth_camera,
    fuse_keyframes,
    keyframe_points,
    project,
)
from romeo_harness.report.export.record import ExportError, read_record
from romeo_harness.report.export.run import record_keyframes
from tests.reports.conftest import gt_poses

CAMERA = Camera.from_params(80, 60, 50.0, 52.0, 39.5, 29.5)


def _pose(rotvec, translation) -> np.ndarray:
    return se3_from_rt(Rotation.from_rotvec(rotvec).as_matrix()[None], np.array([translation]))[0]


def _keyframe(depth: np.ndarray, pose: np.ndarray, index: int = 0,
              factor: int | None = None) -> Keyframe:
    grid, f = depth_camera(CAMERA, depth.shape, factor)
    image = np.zeros((CAMERA.height, CAMERA.width, 3), np.uint8)
    image[..., 0] = np.arange(CAMERA.width, dtype=np.uint8)[None, :] * 3  # red encodes the column
    return Keyframe(index, pose, image, CAMERA, depth.astype(np.float32), grid, f)


def test_grid_depth_lands_on_the_rays_of_the_full_image() -> None:
    # A plane 2 m in front of a rotated, translated camera, kept at 1/8 resolution.
    pose = _pose([0.1, -0.5, 0.2], [1.0, 2.0, 3.0])
    kf = _keyframe(np.full((7, 10), 2.0), pose)
    assert kf.grid_factor == 8
    cloud = keyframe_points(kf)
    assert len(cloud) == 70
    # Expected, from the full-resolution camera only: grid pixel (u, v) averages the 8x8
    # image block whose centre is (8u + 3.5, 8v + 3.5).
    v, u = np.mgrid[0:7, 0:10]
    px, py = (8 * u + 3.5).ravel(), (8 * v + 3.5).ravel()
    rays = np.column_stack([(px - CAMERA.cx) / CAMERA.fx, (py - CAMERA.cy) / CAMERA.fy,
                            np.ones(70)])
    expected = (2.0 * rays) @ pose[:3, :3].T + pose[:3, 3]
    np.testing.assert_allclose(cloud.points_m, expected, atol=1e-9)
    np.testing.assert_allclose(cloud.pixel_uv, np.column_stack([px, py]), atol=1e-12)
    # On the plane n . (x - c) = 2 (n the optical axis), and back onto the same pixels.
    np.testing.assert_allclose((cloud.points_m - pose[:3, 3]) @ pose[:3, 2], 2.0, atol=1e-9)
    uv, z = project(cloud.points_m, CAMERA, pose)
    np.testing.assert_allclose(uv, cloud.pixel_uv, atol=1e-9)
    np.testing.assert_allclose(z, 2.0, atol=1e-9)
    # Colour: the mean of the block; red = 3 * column, so the block centre's column.
    np.testing.assert_allclose(cloud.colors[:, 0], np.rint(3 * px), atol=1)


def test_invalid_depth_is_skipped_and_points_follow_a_similarity() -> None:
    depth = np.full((60, 80), 3.0)
    depth[0, :5] = 0.0
    depth[1, 0] = np.nan
    depth[2, 0] = -1.0
    pose = _pose([0.0, 0.3, 0.0], [0.5, 0.0, -1.0])
    points, uv = backproject(depth, CAMERA, pose)
    assert points.shape == (60 * 80 - 7, 3) and uv.shape == (60 * 80 - 7, 2)
    sim = Sim3(Rotation.from_rotvec([0.2, 0.1, -0.3]).as_matrix(), np.array([1.0, -2.0, 0.5]), 2.5)
    moved_pose = sim.apply_to_poses(pose[None])[0]
    moved, _ = backproject(depth * sim.scale, CAMERA, moved_pose)
    np.testing.assert_allclose(moved, sim.apply_to_points(points), atol=1e-9)


def test_depth_camera_refuses_sizes_it_cannot_explain() -> None:
    with pytest.raises(ExportError, match="80x60 image to a 13x3 depth map"):
        depth_camera(CAMERA, (3, 13))
    with pytest.raises(ExportError, match="not 1/4 of a 80x60 image"):
        depth_camera(CAMERA, (7, 10), grid_factor=4)
    assert depth_camera(CAMERA, (60, 80)) == (CAMERA, 1)


def test_fusion_filters_far_outliers_and_unconfirmed_points() -> None:
    near = np.full((7, 10), 2.0)
    near[0, 0] = 1000.0  # an unconstrained pixel on the inverse-depth floor
    a = _keyframe(near, np.eye(4), index=0)
    # b: 0.4 m to the right, i.e. 10 image px = 1.25 depth px of shift at 2 m.
    b = _keyframe(np.full((7, 10), 2.0), _pose([0, 0, 0], [0.4, 0, 0]), index=5)
    assert len(fuse_keyframes([a, b], FusionConfig(max_depth_ratio=None, min_views=1))) == 140
    kept = fuse_keyframes([a, b], FusionConfig(min_views=1))
    assert len(kept) == 139 and kept.points_m[:, 2].max() < 3
    limited = fuse_keyframes([a, b], FusionConfig(max_depth_ratio=None, max_depth_m=999.0,
                                                  min_views=1))
    assert len(limited) == 139
    # Confirmed by both: a's left column falls outside b (6 points left after the far
    # one), b's right column outside a (7 points): 139 - 6 - 7.
    confirmed = fuse_keyframes([a, b])  # the default: min_views=2
    assert len(confirmed) == 126
    assert len(fuse_keyframes([a])) == 69  # one keyframe: nothing to confirm against
    assert np.all(depth_agreement(confirmed.points_m, a, 0.1)[0])
    assert np.all(depth_agreement(confirmed.points_m, b, 0.1)[0])


def test_gt_depth_of_two_frames_agrees_through_gt_poses(tum_sequence) -> None:
    """Real data: frame 0's depth, moved with the GT poses, is where frame 16 sees a
    surface; with a wrong pose it is not (conventions of pose, intrinsics, pixels)."""
    seq = tum_sequence
    poses = gt_poses(seq).world_from_cam
    frames = [seq.load_frame(i) for i in (0, 16)]
    kfs = [Keyframe(f.index, poses[f.index], f.image, f.camera, f.depth_m, f.camera, 1)
           for f in frames]
    cloud = keyframe_points(kfs[0])
    agree, _ = depth_agreement(cloud.points_m, kfs[1], 0.02)
    assert agree.mean() > 0.6
    wrong = Keyframe(16, np.linalg.inv(poses[16]), frames[1].image, seq.camera, frames[1].depth_m,
                     seq.camera, 1)
    assert depth_agreement(cloud.points_m, wrong, 0.02)[0].mean() < 0.1


def test_record_keyframes_are_back_projected_in_the_aligned_world(gt_depth_record,
                                                                  tum_sequence) -> None:
    record = read_record(gt_depth_record)
    assert sorted(record.keyframe_depths) == [0, 12, 24]
    every = FusionConfig(max_depth_ratio=None, min_views=1)
    plain = fuse_keyframes(record_keyframes(record, tum_sequence), every)
    sim = Sim3(Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix(), np.array([0.5, 1.0, -2.0]), 0.4)
    moved = fuse_keyframes(record_keyframes(record, tum_sequence, sim), every)
    np.testing.assert_allclose(moved.points_m, sim.apply_to_points(plain.points_m), atol=1e-6)
    n_valid = sum(int((record.keyframe_depths[i] > 0).sum()) for i in (0, 12, 24))
    assert len(plain) == n_valid
