"""The renderer's depth is exact and its images are photometrically consistent across views."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.camera import Camera
from romeo_harness.datasets.synthetic import oracle
from romeo_harness.datasets.synthetic.motion import look_rotation, plan_handheld
from romeo_harness.datasets.synthetic.render import render, render_depth
from romeo_harness.datasets.synthetic.scene import Box, SceneBuilder, indoor_room, street_scene

CAMERA = Camera.from_params(160, 120, 140.0, 138.0, 81.3, 58.7)


def _pose(rotation: np.ndarray, centre: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rotation, centre
    return out


def _single_plane(origin, edge_u, edge_v):
    builder = SceneBuilder(light_dir=np.array([0.0, 0.0, 1.0]))
    builder.add_quad(origin, edge_u, edge_v, photo="brick", tile_m=1.0, tint=[1, 1, 1],
                     uv_offset=[0, 0])
    return builder.build(sky=None, room=None)


def test_fronto_parallel_plane_depth_is_exact():
    # Camera at the origin looking along +z; a 20 m square at z = 2.5 m facing it.
    scene = _single_plane([10.0, -10.0, 2.5], [-20.0, 0.0, 0.0], [0.0, 20.0, 0.0])
    depth = render_depth(scene, np.eye(4), CAMERA)
    np.testing.assert_allclose(depth, 2.5, rtol=0, atol=1e-12)


def test_oblique_plane_back_projects_onto_the_plane(rng):
    normal = np.array([0.3, -0.2, -1.0]) / np.linalg.norm([0.3, -0.2, -1.0])  # faces the camera
    on_plane = np.array([0.5, 0.2, 3.0])
    u = np.cross([0.0, 1.0, 0.0], normal)
    u *= 30.0 / np.linalg.norm(u)
    v = np.cross(normal, u)  # u x v is along the normal
    scene = _single_plane(on_plane - 0.5 * u - 0.5 * v, u, v)
    rotation = Rotation.from_rotvec(rng.normal(size=3) * 0.05).as_matrix()
    world_from_cam = _pose(rotation, rng.normal(size=3) * 0.1)
    depth = render_depth(scene, world_from_cam, CAMERA)
    assert (depth > 0).all()
    rays = oracle._pixel_rays(CAMERA)
    points_world = (rays * depth[..., None]) @ world_from_cam[:3, :3].T + world_from_cam[:3, 3]
    assert np.abs((points_world - on_plane) @ normal).max() < 1e-9  # metres off the plane


def test_box_faces_leave_no_cracks():
    """A convex box projects to a convex silhouette: every row and column is one solid run."""
    builder = SceneBuilder(light_dir=np.array([0.0, 0.0, 1.0]))
    rotation = Rotation.from_euler("xyz", [0.5, 0.7, 0.2]).as_matrix()
    builder.add_box(Box(np.array([0.0, 0.0, 8.0]), rotation, np.array([1.5, 1.5, 1.5])),
                    photo="brick", tile_m=1.0, tint=[1, 1, 1], rng=np.random.default_rng(0))
    covered = render(builder.build(sky=None, room=None), np.eye(4), CAMERA).surface >= 0
    assert covered.sum() > 1000 and not covered[0].any() and not covered[:, 0].any()
    for line in [*covered, *covered.T]:
        idx = np.flatnonzero(line)
        assert idx.size == 0 or idx[-1] - idx[0] + 1 == idx.size


def test_reprojection_with_depth_lands_on_the_same_colour():
    """Noise-free views A and B of a room: A's pixels moved by depth + poses match B's colours."""
    scene = indoor_room(np.random.default_rng(3))
    motion = plan_handheld(np.random.default_rng(4), scene, duration_s=2.0)
    pose_a, pose_b = motion.world_from_cam(np.array([0.5, 0.6]))
    view_a, view_b = render(scene, pose_a, CAMERA), render(scene, pose_b, CAMERA)
    flow, _ = oracle.induced_flow(view_a.depth_m, pose_a, pose_b, CAMERA)
    seen = oracle.covisible(view_a.depth_m, view_b.depth_m, pose_a, pose_b, CAMERA)
    assert seen.mean() > 0.7
    u, v = np.meshgrid(np.arange(CAMERA.width), np.arange(CAMERA.height))
    landing = (np.stack([u, v], -1) + flow).astype(np.float32)
    warped = cv2.remap(view_b.radiance, landing[..., 0], landing[..., 1], cv2.INTER_LINEAR)
    error = np.abs(warped - view_a.radiance).max(axis=-1)[seen]
    assert np.median(error) < 0.03  # measured 0.008: bilinear + mip differences only
    assert (error < 0.1).mean() > 0.95
    assert np.abs(flow[seen]).max() > 2.0  # the views really differ


def test_flow_oracle_identity_and_sky_at_infinity():
    scene = street_scene(np.random.default_rng(1), 100.0)
    forward = look_rotation(np.array([[1.0, 0.0, 0.0]]), np.array([0.0, 0.0, 1.0]))[0]
    pose = _pose(forward, np.array([0.0, -1.8, 1.65]))
    depth = render_depth(scene, pose, CAMERA)
    assert (depth == 0).any() and (depth > 0).any()  # sky and ground both in view
    flow, inside = oracle.induced_flow(depth, pose, pose, CAMERA)
    np.testing.assert_allclose(flow, 0.0, atol=1e-9)
    assert inside.all()
    moved = pose.copy()
    moved[:3, 3] += [5.0, 0.0, 0.0]  # pure translation: points at infinity do not move
    flow, _ = oracle.induced_flow(depth, pose, moved, CAMERA)
    np.testing.assert_allclose(flow[depth == 0], 0.0, atol=1e-9)
    assert np.abs(flow[depth > 0]).max() > 1.0


def test_distorted_camera_is_refused():
    scene = _single_plane([10.0, -10.0, 2.5], [-20.0, 0.0, 0.0], [0.0, 20.0, 0.0])
    camera = Camera(CAMERA.width, CAMERA.height, CAMERA.K, np.array([0.1, 0, 0, 0]))
    with pytest.raises(ValueError):
        render(scene, np.eye(4), camera)
