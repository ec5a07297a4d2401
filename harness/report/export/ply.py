"""PLY point clouds through open3d: the only module of the harness that imports open3d.

open3d is imported when a cloud is written, not when this module is imported, so listing
or testing the harness does not pay its start-up.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from romeo_harness.report.export.fusion import PointCloud
from romeo_harness.report.export.record import ExportError


def write_ply(cloud: PointCloud, path: Path | str, voxel_size_m: float | None = None) -> int:
    """Write a binary PLY with xyz (float64) and RGB (uint8); returns the point count.

    Args:
        cloud: the points to write.
        path: the .ply file (its folder is created).
        voxel_size_m: when set, one point (mean position and colour) per voxel of this
            edge length, in the cloud's units.

    Raises:
        ExportError: the cloud is empty (open3d writes no empty PLY), ``voxel_size_m`` is
            not positive, or open3d could not write the file.
    """
    import open3d as o3d

    path = Path(path)
    if voxel_size_m is not None and voxel_size_m <= 0:
        raise ExportError(f"voxel_size_m must be > 0 or None, got {voxel_size_m}")
    if len(cloud) == 0:
        raise ExportError(f"{path}: no points to write")
    path.parent.mkdir(parents=True, exist_ok=True)
    pcd = o3d.geometry.PointCloud()
    pcd.points = o3d.utility.Vector3dVector(np.asarray(cloud.points_m, np.float64))
    pcd.colors = o3d.utility.Vector3dVector(np.asarray(cloud.colors, np.float64) / 255.0)
    if voxel_size_m is not None:
        pcd = pcd.voxel_down_sample(voxel_size_m)
    tmp = path.with_name(f".{path.stem}.tmp.ply")
    if not o3d.io.write_point_cloud(str(tmp), pcd, write_ascii=False):
        tmp.unlink(missing_ok=True)
        raise ExportError(f"{path}: open3d could not write the point cloud")
    tmp.replace(path)
    return len(pcd.points)


def read_ply_points(path: Path | str) -> tuple[np.ndarray, np.ndarray | None]:
    """(P, 3) float64 points and (P, 3) uint8 colours (None if the file has none).

    Raises:
        ExportError: the file is missing or holds no point cloud open3d can read.
    """
    import open3d as o3d

    path = Path(path)
    if not path.is_file():
        raise ExportError(f"{path}: file not found; expected a PLY point cloud")
    pcd = o3d.io.read_point_cloud(str(path), format="ply")
    points = np.asarray(pcd.points, np.float64)
    if points.size == 0:
        raise ExportError(f"{path}: no points (empty, or not a PLY point cloud open3d can read)")
    colors = np.rint(np.asarray(pcd.colors) * 255).astype(np.uint8) if pcd.has_colors() else None
    return points, colors
