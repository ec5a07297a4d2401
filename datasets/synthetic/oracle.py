"""Ground-truth depth and optical flow for oracle priors (exact: no files, no quantisation).

Rebuild a unit's scene and path with ``suite.build_scene`` / ``suite.plan_motion`` (the
same seeds as the written files), then ask for any pose pair. Poses are those of the
camera that took the images (KITTI: camera 2, not the poses file's camera 0).
"""

from __future__ import annotations

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.geometry import invert_se3
from romeo_harness.datasets.synthetic.render import render_depth
from romeo_harness.datasets.synthetic.scene import Scene


def depth_map(scene: Scene, world_from_cam: np.ndarray, camera: Camera) -> np.ndarray:
    """(H, W) float64 z-depth in metres of the view; 0 = sky (no surface, at infinity)."""
    return render_depth(scene, world_from_cam, camera)


def _pixel_rays(camera: Camera) -> np.ndarray:
    """(H, W, 3) rays K^-1 [u, v, 1] with z = 1, pixel centres at integer (u, v)."""
    u, v = np.meshgrid(np.arange(camera.width, dtype=float), np.arange(camera.height, dtype=float))
    x, y = (u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy
    return np.stack([x, y, np.ones_like(u)], axis=-1)


def reproject(depth_a_m: np.ndarray, world_from_cam_a: np.ndarray, world_from_cam_b: np.ndarray,
              camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """Where each pixel of view A lands in view B, and its z-depth there.

    Sky pixels (depth 0) are points at infinity: only the rotation moves them.

    Returns:
        (H, W, 2) pixel coordinates (u, v) in B, and (H, W) z-depth in B (inf for sky,
        <= 0 for points behind camera B).
    """
    b_from_a = invert_se3(world_from_cam_b) @ world_from_cam_a
    rays = _pixel_rays(camera)
    finite = depth_a_m > 0
    points = np.where(finite[..., None], rays * depth_a_m[..., None], rays)
    in_b = points @ b_from_a[:3, :3].T + np.where(finite[..., None], b_from_a[:3, 3], 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = np.stack([camera.fx * in_b[..., 0] / in_b[..., 2] + camera.cx,
                       camera.fy * in_b[..., 1] / in_b[..., 2] + camera.cy], axis=-1)
    z_b = np.where(finite, in_b[..., 2], np.where(in_b[..., 2] > 0, np.inf, -np.inf))
    return uv, z_b


def induced_flow(depth_a_m: np.ndarray, world_from_cam_a: np.ndarray, world_from_cam_b: np.ndarray,
                 camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """Exact optical flow A -> B from A's depth and both poses.

    Returns:
        (H, W, 2) flow (du, dv) in pixels, and (H, W) bool: in front of B and inside its
        image. Occlusion is not tested; see :func:`covisible`.
    """
    uv_b, z_b = reproject(depth_a_m, world_from_cam_a, world_from_cam_b, camera)
    u, v = np.meshgrid(np.arange(camera.width, dtype=float), np.arange(camera.height, dtype=float))
    flow = uv_b - np.stack([u, v], axis=-1)
    inside = ((z_b > 0) & (uv_b[..., 0] > -0.5) & (uv_b[..., 0] < camera.width - 0.5)
              & (uv_b[..., 1] > -0.5) & (uv_b[..., 1] < camera.height - 0.5))
    return flow, inside


def covisible(depth_a_m: np.ndarray, depth_b_m: np.ndarray, world_from_cam_a: np.ndarray,
              world_from_cam_b: np.ndarray, camera: Camera, rel_tol: float = 0.02) -> np.ndarray:
    """(H, W) bool: pixel of A is seen by B (B's depth at the landing pixel agrees)."""
    uv_b, z_b = reproject(depth_a_m, world_from_cam_a, world_from_cam_b, camera)
    flow_ok = induced_flow(depth_a_m, world_from_cam_a, world_from_cam_b, camera)[1]
    col = np.clip(np.round(np.nan_to_num(uv_b[..., 0])).astype(int), 0, camera.width - 1)
    row = np.clip(np.round(np.nan_to_num(uv_b[..., 1])).astype(int), 0, camera.height - 1)
    seen = depth_b_m[row, col]
    sky = (depth_a_m == 0) & (seen == 0)
    surface = (depth_a_m > 0) & (np.abs(seen - z_b) <= rel_tol * np.abs(z_b))
    return flow_ok & (sky | surface)
