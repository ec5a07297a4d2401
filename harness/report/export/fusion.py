"""Keyframe point clouds: back-project each keyframe's depth with its pose, fuse, filter.

Pure numpy (OpenCV only to average colours down to the depth resolution). Conventions:
pixel centres at integer coordinates (OpenCV), z-depth along the optical axis,
``world_from_cam`` poses. A DROID-style engine keeps depth at 1/f of its working image,
which is the input image cropped at the bottom/right to a multiple of f; the intrinsics
of the depth grid follow from the image camera exactly as the engine derives them
(``methods/vo/engine.py``): crop, then resize with the pixel-centre convention.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.geometry import Sim3, invert_se3
from romeo_harness.report.export.record import ExportError


@dataclass(frozen=True)
class Keyframe:
    """One keyframe with everything needed to back-project it.

    Attributes:
        frame_index: 0-based frame of the sequence.
        world_from_cam: (4, 4) SE(3) pose.
        image: (H, W, 3) uint8 RGB image as the method received it.
        camera: intrinsics of ``image``.
        depth_m: (h, w) float32 z-depth; 0, negative or non-finite = none.
        depth_camera: intrinsics at the depth resolution.
        grid_factor: image pixels per depth pixel (1 when depth is at image resolution).
    """

    frame_index: int
    world_from_cam: np.ndarray
    image: np.ndarray
    camera: Camera
    depth_m: np.ndarray
    depth_camera: Camera
    grid_factor: int


@dataclass(frozen=True)
class PointCloud:
    """Coloured world points, each remembering the keyframe pixel it came from.

    Attributes:
        points_m: (P, 3) float64 world coordinates.
        colors: (P, 3) uint8 RGB.
        frame_index: (P,) int64 source keyframe of each point.
        pixel_uv: (P, 2) float64 pixel of each point in its source keyframe's image
            (full image resolution, pixel centres at integers).
    """

    points_m: np.ndarray
    colors: np.ndarray
    frame_index: np.ndarray
    pixel_uv: np.ndarray

    def __len__(self) -> int:
        return int(self.points_m.shape[0])

    @staticmethod
    def empty() -> "PointCloud":
        return PointCloud(np.zeros((0, 3)), np.zeros((0, 3), np.uint8), np.zeros(0, np.int64),
                          np.zeros((0, 2)))

    def transformed(self, new_from_world: Sim3) -> "PointCloud":
        """The same points re-expressed in another world frame (scale applies)."""
        return PointCloud(new_from_world.apply_to_points(self.points_m), self.colors,
                          self.frame_index, self.pixel_uv)

    def subset(self, keep: np.ndarray) -> "PointCloud":
        return PointCloud(self.points_m[keep], self.colors[keep], self.frame_index[keep],
                          self.pixel_uv[keep])


@dataclass(frozen=True)
class FusionConfig:
    """Which keyframe depths become points."""

    # Depths above this multiple of the median depth over all keyframes are dropped:
    # pixels no flow constrains drift to the BA's inverse-depth floor (DROID: 1000 x the
    # scene depth) and would stretch the cloud and its bounding box by orders of magnitude.
    max_depth_ratio: float | None = 8.0
    # Depths at or beyond this are dropped (the engine's 1 / min_inv_depth, when known).
    max_depth_m: float | None = None
    # A point must agree with at least this many keyframe depth maps, its own included
    # (1 keeps every point; 2, the default, keeps points another keyframe confirms, as
    # DROID-SLAM's viewer does: on the bench office sequence this drops a fifth of
    # DROID-VO's points and halves the 90th percentile of their depth error). Capped at
    # the number of keyframes, so a single keyframe still gives its points.
    min_views: int = 2
    # Agreement: |z_in_view - depth_of_view| <= rel_depth_tol * depth_of_view.
    rel_depth_tol: float = 0.1

    def __post_init__(self) -> None:
        if self.max_depth_ratio is not None and self.max_depth_ratio <= 1.0:
            raise ExportError(f"max_depth_ratio must be > 1 or None, got {self.max_depth_ratio}")
        if self.min_views < 1:
            raise ExportError(f"min_views must be >= 1, got {self.min_views}")
        if self.rel_depth_tol <= 0:
            raise ExportError(f"rel_depth_tol must be > 0, got {self.rel_depth_tol}")


def depth_camera(camera: Camera, depth_shape: tuple[int, int],
                 grid_factor: int | None = None) -> tuple[Camera, int]:
    """Intrinsics of a depth map of ``depth_shape`` kept at 1/f of ``camera``'s image.

    The image is cropped at the bottom/right to (w f, h f) and resized by 1/f
    (pixel-centre convention), so depth pixel (u, v) covers image pixels
    [u f, (u + 1) f) x [v f, (v + 1) f).

    Args:
        camera: intrinsics of the full image.
        depth_shape: (h, w) of the depth map.
        grid_factor: f when known (a record's ``engine.grid_factor``); else inferred from
            the sizes, which must leave one integer f.

    Returns:
        (camera of the depth map, f).

    Raises:
        ExportError: no (or more than one) integer f maps the image size to ``depth_shape``.

    >>> cam = Camera.from_params(80, 60, 64.0, 64.0, 39.5, 29.5)
    >>> grid, f = depth_camera(cam, (7, 10))
    >>> f, grid.width, grid.height, grid.fx, grid.cx, grid.cy
    (8, 10, 7, 8.0, 4.5, 3.25)
    """
    h, w = int(depth_shape[0]), int(depth_shape[1])
    if (h, w) == (camera.height, camera.width):
        return camera, 1
    fits = [f for f in range(1, camera.width + 1)
            if camera.width // f == w and camera.height // f == h]
    if grid_factor is not None:
        if grid_factor not in fits:
            raise ExportError(
                f"a {w}x{h} depth map is not 1/{grid_factor} of a {camera.width}x{camera.height} "
                "image; expected (H // f, W // f)"
            )
        f = grid_factor
    elif len(fits) == 1:
        f = fits[0]
    else:
        why = "no integer factor" if not fits else f"factors {fits} all"
        raise ExportError(
            f"{why} map a {camera.width}x{camera.height} image to a {w}x{h} depth map; "
            "give the grid factor"
        )
    return camera.cropped(0, 0, w * f, h * f).resized(w, h), f


def backproject(depth_m: np.ndarray, camera: Camera,
                world_from_cam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World points of every valid depth pixel.

    Args:
        depth_m: (h, w) z-depth; pixels <= 0 or non-finite are skipped.
        camera: intrinsics at the depth map's resolution.
        world_from_cam: (4, 4) pose.

    Returns:
        points_m (P, 3) and their pixels uv (P, 2) in the depth map, row-major order.

    >>> cam = Camera.from_params(2, 1, 1.0, 1.0, 0.0, 0.0)
    >>> points, uv = backproject(np.array([[2.0, 4.0]]), cam, np.eye(4))
    >>> points.tolist(), uv.tolist()
    ([[0.0, 0.0, 2.0], [4.0, 0.0, 4.0]], [[0.0, 0.0], [1.0, 0.0]])
    """
    depth = np.asarray(depth_m, np.float64)
    v, u = np.nonzero(np.isfinite(depth) & (depth > 0))
    z = depth[v, u]
    cam_points = np.column_stack([(u - camera.cx) / camera.fx * z,
                                  (v - camera.cy) / camera.fy * z, z])
    pose = np.asarray(world_from_cam, np.float64)
    points = cam_points @ pose[:3, :3].T + pose[:3, 3]
    return points, np.column_stack([u, v]).astype(np.float64)


def project(points_m: np.ndarray, camera: Camera,
            world_from_cam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixels uv (P, 2) and z-depths (P,) of world points in a camera (z <= 0: behind)."""
    cam_from_world = invert_se3(np.asarray(world_from_cam, np.float64))
    cam = points_m @ cam_from_world[:3, :3].T + cam_from_world[:3, 3]
    z = cam[:, 2]
    z_safe = np.where(np.abs(z) > 1e-12, z, 1e-12)
    uv = np.column_stack([camera.fx * cam[:, 0] / z_safe + camera.cx,
                          camera.fy * cam[:, 1] / z_safe + camera.cy])
    return uv, z


def grid_to_image_uv(uv_grid: np.ndarray, grid_factor: int) -> np.ndarray:
    """Depth-map pixel -> image pixel (the centre of the f x f block it averages).

    >>> grid_to_image_uv(np.array([[0.0, 0.0], [1.0, 2.0]]), 8).tolist()
    [[3.5, 3.5], [11.5, 19.5]]
    """
    return (np.asarray(uv_grid, np.float64) + 0.5) * grid_factor - 0.5


def depth_colors(image: np.ndarray, depth_shape: tuple[int, int], grid_factor: int) -> np.ndarray:
    """(h, w, 3) uint8: the mean colour of the image block under each depth pixel."""
    import cv2

    h, w = depth_shape
    if grid_factor == 1:
        return np.ascontiguousarray(image[:h, :w])
    crop = np.ascontiguousarray(image[: h * grid_factor, : w * grid_factor])
    return cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA)


def keyframe_points(kf: Keyframe, keep: np.ndarray | None = None) -> PointCloud:
    """Back-project one keyframe (``keep``: (h, w) bool of depth pixels to use)."""
    depth = np.where(keep, kf.depth_m, 0.0) if keep is not None else kf.depth_m
    points, uv = backproject(depth, kf.depth_camera, kf.world_from_cam)
    colors = depth_colors(kf.image, kf.depth_m.shape, kf.grid_factor)
    ui, vi = uv[:, 0].astype(int), uv[:, 1].astype(int)
    return PointCloud(points, colors[vi, ui].astype(np.uint8),
                      np.full(points.shape[0], kf.frame_index, np.int64),
                      grid_to_image_uv(uv, kf.grid_factor))


def depth_agreement(points_m: np.ndarray, kf: Keyframe,
                    rel_depth_tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Which points a keyframe sees where its own depth map puts a surface.

    Returns:
        agree (P,) bool: in front of the camera, inside the depth map, and
        ``|z - depth| <= rel_depth_tol * depth`` at the nearest depth pixel; and the
        points' (P, 2) pixels in the keyframe's full image.
    """
    uv_grid, z = project(points_m, kf.depth_camera, kf.world_from_cam)
    h, w = kf.depth_m.shape
    ui = np.rint(uv_grid[:, 0]).astype(np.int64)
    vi = np.rint(uv_grid[:, 1]).astype(np.int64)
    inside = (z > 0) & (ui >= 0) & (ui < w) & (vi >= 0) & (vi < h)
    seen = np.zeros(points_m.shape[0])
    seen[inside] = kf.depth_m[vi[inside], ui[inside]]
    agree = inside & np.isfinite(seen) & (seen > 0) & (np.abs(z - seen) <= rel_depth_tol * seen)
    return agree, grid_to_image_uv(uv_grid, kf.grid_factor)


def depth_masks(keyframes: Sequence[Keyframe], config: FusionConfig) -> list[np.ndarray]:
    """Per keyframe, the (h, w) bool mask of depth pixels the config keeps."""
    valid = [np.isfinite(kf.depth_m) & (kf.depth_m > 0) for kf in keyframes]
    if config.max_depth_m is not None:
        valid = [m & (kf.depth_m < config.max_depth_m) for m, kf in zip(valid, keyframes)]
    if config.max_depth_ratio is not None:
        pooled = np.concatenate([kf.depth_m[m] for m, kf in zip(valid, keyframes)] or [np.zeros(0)])
        if pooled.size:
            limit = config.max_depth_ratio * float(np.median(pooled))
            valid = [m & (kf.depth_m <= limit) for m, kf in zip(valid, keyframes)]
    return valid


def fuse_keyframes(keyframes: Sequence[Keyframe],
                   config: FusionConfig = FusionConfig()) -> PointCloud:
    """One coloured cloud from all keyframes' depth maps, filtered by ``config``."""
    if not keyframes:
        return PointCloud.empty()
    masks = depth_masks(keyframes, config)
    parts = [keyframe_points(kf, m) for kf, m in zip(keyframes, masks)]
    cloud = PointCloud(
        np.concatenate([p.points_m for p in parts]),
        np.concatenate([p.colors for p in parts]),
        np.concatenate([p.frame_index for p in parts]),
        np.concatenate([p.pixel_uv for p in parts]),
    )
    min_views = min(config.min_views, len(keyframes))
    if min_views > 1 and len(cloud):
        views = np.zeros(len(cloud), np.int64)
        for kf in keyframes:
            agree, _ = depth_agreement(cloud.points_m, kf, config.rel_depth_tol)
            views += agree | (cloud.frame_index == kf.frame_index)
        cloud = cloud.subset(views >= min_views)
    return cloud
