"""4Seasons (Wenzel et al., GCPR 2020): car, outdoor, 30 Hz stereo, RTK-GNSS reference.

Layout: ``recording_<date>/{times.txt, GNSSPoses.txt, Transformations.txt,
undistorted_images/cam0/<ns>.png}`` and a ``calibration/`` folder (inside the recording,
beside it under the root, or ``calibration_dir``) with ``undistorted_calib_0.txt``
(``Pinhole fx fy cx cy 0 0 0 0`` / ``800 400``). Images are already undistorted.

Pitfall handled here: ``GNSSPoses.txt`` holds keyframe poses world_from_cam0 in the
arbitrary-scale SLAM world ("AS"), not in metres. The official tools (libartipy
``TransformationFrame``, used by 4seasons_tools' odometry benchmark) map SLAM world ->
ENU as ``p_enu = enu_from_w * (s * (S_from_AS * p))`` and ``R_enu = R_enu_from_w R_S_AS R``,
with ``S_from_AS = transform_S_AS``, ``enu_from_w = transform_w_gpsw^-1`` and ``s`` the
per-keyframe GNSS scale (GNSSPoses column 9, = "GNSS scale" in Transformations.txt).
This adapter returns those metric ENU poses. GT exists at keyframes only (~9 Hz); the
official benchmark further keeps keyframes with GNSS accuracy < 5 cm
(``keyframe_accuracy.txt``), which this adapter does not filter.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import DatasetError
from romeo_harness.core.formats import QUAT_NORM_TOL, ns_to_seconds
from romeo_harness.core.geometry import Sim3, matrix_from_quat_xyzw, se3_from_rt
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.datasets.base import (
    DatasetOptions,
    FrameIndex,
    NativeLayoutAdapter,
    check_increasing,
    parse_floats,
    parse_ns,
    read_rows,
    require_file,
    resolve_folder,
    subfolders_with,
)

logger = logging.getLogger(__name__)

GNSS_COLUMNS = "ts_ns, tx, ty, tz, qx, qy, qz, qw, scale[, fusion_quality, ...]"


@dataclass(frozen=True)
class FourSeasonsOptions(DatasetOptions):
    calibration_dir: Path | None = None  # relative to the root; None: search (see module doc)
    recordings: dict[str, str | None] | None = None  # scene name -> recording folder


class FourSeasons(NativeLayoutAdapter):
    """4Seasons recordings by folder name (``recording_2020-10-07_14-47-51``) or scene alias."""

    name = "four_seasons"
    display_name = "4Seasons"
    Config: ClassVar[type] = FourSeasonsOptions
    environment = "outdoor"

    def sequence_names(self) -> list[str]:
        return subfolders_with(self.root, "times.txt")

    def sequence_dir(self, name: str) -> Path:
        recordings = self.conf.recordings or {}
        if name in recordings and recordings[name] is None and not (self.root / name).is_dir():
            raise DatasetError(
                f"4Seasons scene {name!r} has no recording configured: set "
                f"recordings.{name}=recording_<date> "
                f"(present: {', '.join(self.sequence_names()) or 'none'})"
            )
        return resolve_folder(self.root, name, recordings)

    def calibration_dir(self, seq_dir: Path) -> Path:
        if self.conf.calibration_dir is not None:
            return self.root / self.conf.calibration_dir
        inside = seq_dir / "calibration"
        return inside if inside.is_dir() else self.root / "calibration"

    def _frame_index(self, seq_dir: Path) -> FrameIndex:
        listing = require_file(seq_dir / "times.txt")
        ns, lines = [], []
        for number, tokens in read_rows(listing):
            if len(tokens) < 2:
                raise DatasetError(f"{listing}:{number}: expected 'frame_ns seconds [exposure_ms]'")
            ns.append(parse_ns(listing, number, tokens[0]))
            lines.append(number)
        # The ns column names the image file and matches GNSSPoses: use it, not the float one.
        stamps = ns_to_seconds(np.asarray(ns, dtype=np.int64))
        check_increasing(listing, stamps, lines)
        images = seq_dir / "undistorted_images" / "cam0"
        return FrameIndex(listing, stamps, tuple(images / f"{n}.png" for n in ns))

    def _native_camera(self, seq_dir: Path, first_image: Path | None) -> Camera:
        return read_undistorted_calib(self.calibration_dir(seq_dir) / "undistorted_calib_0.txt")

    def _ground_truth(self, seq_dir: Path) -> Trajectory | None:
        poses = seq_dir / "GNSSPoses.txt"
        if not poses.is_file():
            return self._missing_gt(poses)
        return read_metric_gnss_poses(poses, seq_dir / "Transformations.txt")


def read_undistorted_calib(path: Path) -> Camera:
    """``Pinhole fx fy cx cy 0 0 0 0`` then ``W H`` (DSO-style; absolute pixel values)."""
    rows = read_rows(path)
    if len(rows) < 2 or rows[0][1][0] != "Pinhole" or len(rows[0][1]) < 5 or len(rows[1][1]) != 2:
        raise DatasetError(f"{path}: expected 'Pinhole fx fy cx cy 0 0 0 0' and 'W H' lines")
    (n1, first), (n2, second) = rows[0], rows[1]
    fx, fy, cx, cy, *dist = parse_floats(path, n1, first[1:], "Pinhole fx fy cx cy 0 0 0 0")
    width, height = parse_floats(path, n2, second, "W H")
    if any(dist) or fx < 1 or fy < 1:
        raise DatasetError(
            f"{path}:{n1}: expected absolute undistorted pinhole intrinsics with zero distortion"
        )
    return Camera.from_params(int(width), int(height), fx, fy, cx, cy)


def read_transformations(path: Path) -> dict[str, list[float]]:
    """Transformations.txt: each ``# name: ...`` comment line, then one CSV line of values."""
    require_file(path)
    out: dict[str, list[float]] = {}
    name = None
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        stripped = line.strip()
        if stripped.startswith("#"):
            name = stripped.lstrip("#").split(":")[0].strip()
        elif stripped and name is not None:
            tokens = [t for t in stripped.replace(",", " ").split() if t]
            out[name] = parse_floats(path, number, tokens, f"values of {name}")
            name = None
    for key in ("transform_S_AS", "transform_w_gpsw"):
        if key not in out or len(out[key]) != 7:
            raise DatasetError(
                f"{path}: missing or malformed '{key}' (expected 'tx,ty,tz,qx,qy,qz,qw')"
            )
    return out


def _pose_sim3(values: list[float]) -> Sim3:
    """'tx,ty,tz,qx,qy,qz,qw' (libartipy Pose.from_line order) -> rigid Sim3."""
    rot = matrix_from_quat_xyzw(np.asarray(values[3:7])[None])[0]
    return Sim3(rot, np.asarray(values[:3], dtype=np.float64), 1.0)


def enu_from_slam(transforms: dict[str, list[float]], gnss_scale: float) -> Sim3:
    """The similarity SLAM world (AS) -> metric ENU of libartipy's coordinate chain."""
    s_from_as = _pose_sim3(transforms["transform_S_AS"])
    enu_from_w = _pose_sim3(transforms["transform_w_gpsw"]).inverse()
    return enu_from_w.compose(Sim3(np.eye(3), np.zeros(3), gnss_scale)).compose(s_from_as)


def read_metric_gnss_poses(poses_path: Path, transformations_path: Path) -> Trajectory:
    """GNSSPoses.txt keyframe poses as metric world_from_cam0 in the ENU frame."""
    require_file(poses_path)
    transforms = read_transformations(transformations_path)
    rows = read_rows(poses_path)
    ns, values, lines, skipped = [], [], [], 0
    for number, tokens in rows:
        if len(tokens) < 9:
            raise DatasetError(
                f"{poses_path}:{number}: {len(tokens)} values, expected '{GNSS_COLUMNS}'"
            )
        try:
            parsed = [float(t) for t in tokens[1:9]]
        except ValueError:
            parse_floats(poses_path, number, tokens[1:9], GNSS_COLUMNS)  # raises, naming it
        if not np.isfinite(parsed).all():  # libartipy drops a keyframe whose pose is NaN
            skipped += 1
            continue
        norm = np.linalg.norm(parsed[3:7])
        if abs(norm - 1.0) > QUAT_NORM_TOL:
            raise DatasetError(f"{poses_path}:{number}: quaternion norm {norm:.6f}, expected 1")
        ns.append(parse_ns(poses_path, number, tokens[0]))
        values.append(parsed)
        lines.append(number)
    if skipped:
        logger.warning("%s: %d keyframes with NaN poses dropped", poses_path, skipped)
    if not values:
        raise DatasetError(
            f"{poses_path}: no keyframe poses found; expected lines '{GNSS_COLUMNS}'"
        )
    table = np.asarray(values)
    scales = table[:, 7]
    file_scale = transforms.get("GNSS scale", [None])[0]
    if file_scale is not None and not np.allclose(scales, file_scale, rtol=1e-6):
        logger.warning("%s: per-keyframe scales differ from Transformations.txt 'GNSS scale' %g; "
                       "using the per-keyframe ones (as libartipy does)", poses_path, file_scale)
    if np.any(scales <= 0):
        bad = int(np.argmax(scales <= 0))
        raise DatasetError(f"{poses_path}:{lines[bad]}: scale {scales[bad]} must be > 0")
    slam_from_cam = se3_from_rt(matrix_from_quat_xyzw(table[:, 3:7]), table[:, :3])
    enu_from_cam = np.empty_like(slam_from_cam)
    for scale in np.unique(scales):
        rows_with = scales == scale
        enu_from_cam[rows_with] = enu_from_slam(transforms, float(scale)).apply_to_poses(
            slam_from_cam[rows_with]
        )
    stamps = ns_to_seconds(np.asarray(ns, dtype=np.int64))
    check_increasing(poses_path, stamps, lines)
    return Trajectory(stamps, enu_from_cam)
