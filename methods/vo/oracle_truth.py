"""ORACLE correspondences for the ``oracle`` flow model: what the ground truth says.

The oracle flow reads GT depth and GT poses, so a run with it bounds what a flow model can
do and is never a result about one (its results say ORACLE). A method that uses it feeds
each frame's GT through :func:`remember_for_oracle`; the truth keeps only the frames the
engine can still reference, so memory stays bounded by the window.
"""

from __future__ import annotations

import numpy as np

from romeo_harness.core.association import interpolate_poses
from romeo_harness.core.camera import Camera
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import MethodError
from romeo_harness.methods.vo.engine import VOEngine


class GroundTruthCorrespondences:
    """ORACLE: where frame i's pixels land in frame j, from GT depth of i and GT poses.

    A pixel is visible when it projects in front of camera j, inside the image, and (when
    frame j's depth is known) not behind the surface j sees there (occlusion, 5 %).
    """

    def __init__(self, camera: Camera, gt: Trajectory, stamps_s: dict[int, float],
                 depth_m: dict[int, np.ndarray], height: int, width: int) -> None:
        self.camera, self.gt, self.stamps_s, self.depth_m = camera, gt, stamps_s, depth_m
        self.height, self.width = height, width
        self._rays_by_factor: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def _rays(self, factor: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_grid_rays`, computed once per grid factor (every edge asks for them)."""
        if factor not in self._rays_by_factor:
            self._rays_by_factor[factor] = self._grid_rays(factor)
        return self._rays_by_factor[factor]

    def _grid_rays(self, factor: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rays through the centres of a 1/factor grid's pixels (fine coordinate
        factor (u + 0.5) - 0.5), and the fine pixel rows/columns whose depth they take."""
        h, w = self.height // factor, self.width // factor
        v, u = np.mgrid[0:h, 0:w].astype(np.float64)
        x, y = factor * (u + 0.5) - 0.5, factor * (v + 0.5) - 0.5
        rays = np.stack([(x - self.camera.cx) / self.camera.fx, (y - self.camera.cy) / self.camera.fy,
                         np.ones_like(x)], -1)
        rows = np.minimum(np.floor(y + 0.5).astype(int), self.height - 1)
        cols = np.minimum(np.floor(x + 0.5).astype(int), self.width - 1)
        return rays, rows, cols

    def __call__(self, i: int, j: int, factor: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """(h, w, 2) full-resolution coordinates in j of the rays through frame i's pixels
        (of the 1/factor grid: a ray through a block centre takes the depth of the fine
        pixel nearest that centre, so target and ray are one 3D point) and the visibility."""
        rays, rows, cols = self._rays(factor)
        depth_i = self.depth_m[i][rows, cols].astype(np.float64)
        stamps = np.array([self.stamps_s[i], self.stamps_s[j]])
        order = np.argsort(stamps)  # edges run both ways in time; interpolation wants order
        poses = interpolate_poses(self.gt, stamps[order]).world_from_cam[np.argsort(order)]
        cam_j_from_cam_i = np.linalg.inv(poses[1]) @ poses[0]
        points = rays * depth_i[..., None]
        in_j = points @ cam_j_from_cam_i[:3, :3].T + cam_j_from_cam_i[:3, 3]
        z = in_j[..., 2]
        z_safe = np.where(z > 1e-6, z, 1.0)
        u = self.camera.fx * in_j[..., 0] / z_safe + self.camera.cx
        v = self.camera.fy * in_j[..., 1] / z_safe + self.camera.cy
        visible = (depth_i > 0) & (z > 1e-6) & (u >= 0) & (u <= self.width - 1) & (v >= 0) & (v <= self.height - 1)
        depth_j = self.depth_m.get(j)
        if depth_j is not None:
            ui = np.clip(np.round(u).astype(int), 0, self.width - 1)
            vi = np.clip(np.round(v).astype(int), 0, self.height - 1)
            seen = depth_j[vi, ui]
            visible &= (seen <= 0) | (z <= seen * 1.05)
        return np.stack([u, v], -1).astype(np.float32), visible


def remember_for_oracle(engine: VOEngine, stamps_s: dict[int, float], depth_m: dict[int, np.ndarray],
                        frame_index: int, stamp_s: float, depth: np.ndarray | None) -> None:
    """Give the oracle flow this frame's GT, and keep GT only for frames the engine can
    still reference (bounded memory)."""
    if depth is None:
        raise MethodError(f"the oracle flow needs GT depth; frame {frame_index} has none")
    stamps_s[frame_index] = stamp_s
    depth_m[frame_index] = depth
    held = engine.window.frame_indices
    oldest = held[0] if held else 0
    for index in [k for k in depth_m if k < oldest]:
        del depth_m[index]
