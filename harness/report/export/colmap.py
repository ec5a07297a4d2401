"""Keyframes as a COLMAP model: the only module of the harness that imports pycolmap.

pycolmap 4.2 aborts the process on the next PNG write (cv2, PIL, matplotlib) when it is
imported before numpy and cv2, so both are imported first, here, and pycolmap only when
a model is written. The model is what COLMAP, hloc and Gaussian-splatting loaders read:

    <out>/images/<frame:06d>.png         the keyframe images the method received
    <out>/sparse/0/cameras.bin ...       PINHOLE camera(s), one image per keyframe, points

Two conventions differ from the harness and are converted here, once: COLMAP stores
``cam_from_world`` (the harness keeps ``world_from_cam``), and COLMAP puts the centre of
the top-left pixel at (0.5, 0.5) where OpenCV and the harness put it at (0, 0), so the
principal point and every 2D observation move by +0.5 px.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import cv2  # imported before pycolmap, which is imported only where a model is written
import numpy as np

from romeo_harness.core.geometry import invert_se3
from romeo_harness.report.export.fusion import Keyframe, PointCloud, depth_agreement
from romeo_harness.report.export.record import ExportError

# COLMAP's pixel origin is the corner of the top-left pixel; OpenCV's is its centre.
COLMAP_PIXEL_OFFSET = 0.5


@dataclass(frozen=True)
class ColmapModel:
    """What was written: folders and counts (counts as pycolmap reports them)."""

    root: Path  # holds images/ and sparse/0/
    sparse_dir: Path
    images_dir: Path
    n_cameras: int
    n_images: int
    n_points: int
    n_observations: int


def image_name(frame_index: int) -> str:
    return f"{frame_index:06d}.png"


def observations(cloud: PointCloud, keyframes: Sequence[Keyframe],
                 rel_depth_tol: float) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per keyframe: (point ids (M,), pixels (M, 2) in the OpenCV convention) it observes.

    A point is observed in its own keyframe at the pixel it was back-projected from,
    and in another keyframe where it projects inside that keyframe's depth map with a
    depth the map agrees with (``rel_depth_tol``): a consistency check, not a match.
    """
    out = []
    for kf in keyframes:
        own = cloud.frame_index == kf.frame_index
        agree, uv = depth_agreement(cloud.points_m, kf, rel_depth_tol)
        uv = np.where(own[:, None], cloud.pixel_uv, uv)
        ids = np.flatnonzero(own | agree)
        out.append((ids, uv[ids]))
    return out


def write_colmap_model(
    keyframes: Sequence[Keyframe],
    cloud: PointCloud,
    out_dir: Path | str,
    *,
    file_format: Literal["binary", "text"] = "binary",
    rel_depth_tol: float = 0.1,
) -> ColmapModel:
    """Write keyframe cameras, poses and images with ``cloud`` as the 3D points.

    Args:
        keyframes: the keyframes, with their poses in the cloud's world frame.
        cloud: points whose ``frame_index`` names one of ``keyframes``.
        out_dir: the model root; ``images/`` and ``sparse/0/`` are written under it.
        file_format: "binary" (``*.bin``) or "text" (``*.txt``); pycolmap reads both.
        rel_depth_tol: depth agreement for observations in other keyframes.

    Raises:
        ExportError: no keyframes, a point from an unknown keyframe, or a bad format.
    """
    import pycolmap

    if file_format not in ("binary", "text"):
        raise ExportError(f"COLMAP file_format must be 'binary' or 'text', got {file_format!r}")
    if not keyframes:
        raise ExportError(f"{out_dir}: no keyframes to export as a COLMAP model")
    known = np.array([kf.frame_index for kf in keyframes])
    stray = np.setdiff1d(np.unique(cloud.frame_index), known)
    if stray.size:
        raise ExportError(f"{out_dir}: points come from frame {int(stray[0])}, "
                          "which is not a keyframe")
    root = Path(out_dir)
    images_dir, sparse_dir = root / "images", root / "sparse" / "0"
    images_dir.mkdir(parents=True, exist_ok=True)
    sparse_dir.mkdir(parents=True, exist_ok=True)
    # An earlier export into the same folder must not leave images or model files behind.
    for stale in [*images_dir.glob("[0-9]" * 6 + ".png"), *sparse_dir.glob("*.bin"),
                  *sparse_dir.glob("*.txt")]:
        stale.unlink()

    rec = pycolmap.Reconstruction()
    camera_ids: dict[tuple[int, int, tuple[float, ...]], int] = {}
    views = observations(cloud, keyframes, rel_depth_tol)
    tracks: list[list[tuple[int, int]]] = [[] for _ in range(len(cloud))]
    for image_id, (kf, (ids, uv)) in enumerate(zip(keyframes, views), start=1):
        cam = kf.camera
        key = (cam.width, cam.height, (cam.fx, cam.fy, cam.cx, cam.cy))
        if key not in camera_ids:
            camera_ids[key] = len(camera_ids) + 1
            colmap_cam = pycolmap.Camera.create_from_model_name(
                camera_ids[key], "PINHOLE", cam.fx, cam.width, cam.height)
            colmap_cam.params = [cam.fx, cam.fy, cam.cx + COLMAP_PIXEL_OFFSET,
                                 cam.cy + COLMAP_PIXEL_OFFSET]
            rec.add_camera_with_trivial_rig(colmap_cam)
        image = pycolmap.Image(name=image_name(kf.frame_index),
                               keypoints=np.asarray(uv + COLMAP_PIXEL_OFFSET, np.float64),
                               camera_id=camera_ids[key], image_id=image_id)
        cam_from_world = invert_se3(np.asarray(kf.world_from_cam, np.float64))
        pose = pycolmap.Rigid3d(pycolmap.Rotation3d(cam_from_world[:3, :3]), cam_from_world[:3, 3])
        rec.add_image_with_trivial_frame(image, pose)
        for point2d_idx, point_id in enumerate(ids):
            tracks[point_id].append((image_id, point2d_idx))
        bgr = cv2.cvtColor(np.ascontiguousarray(kf.image), cv2.COLOR_RGB2BGR)
        image_path = images_dir / image_name(kf.frame_index)
        if not cv2.imwrite(str(image_path), bgr):
            raise ExportError(f"{image_path}: could not write the image")
    for point_id, elements in enumerate(tracks):
        track = pycolmap.Track()
        for image_id, point2d_idx in elements:
            track.add_element(image_id, point2d_idx)
        rec.add_point3D(cloud.points_m[point_id], track, cloud.colors[point_id])
    rec.update_point_3d_errors()  # reprojection error of each point over its track
    if file_format == "binary":
        rec.write_binary(str(sparse_dir))
    else:
        rec.write_text(str(sparse_dir))
    return ColmapModel(root, sparse_dir, images_dir, rec.num_cameras(), rec.num_images(),
                       rec.num_points3D(), int(rec.compute_num_observations()))
