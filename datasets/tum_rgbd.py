"""TUM RGB-D (Sturm et al., IROS 2012): handheld Kinect, indoor, GT from motion capture.

Layout per sequence folder ``rgbd_dataset_freiburgN_<name>/``: ``rgb.txt`` and
``depth.txt`` (``timestamp filename`` lines), ``rgb/*.png`` (640x480 colour),
``depth/*.png`` (uint16, metres x 5000, registered to the colour camera) and
``groundtruth.txt`` (TUM trajectory format, world_from_cam, ~100 Hz).

The download carries no intrinsics: they depend on the Kinect (fr1, fr2, fr3) and are
inferred from the folder name (values from the TUM web page, as in datasets.md), unless
``intrinsics``/``distortion`` options or a ``calibration.txt`` in the folder say otherwise.
fr1 and fr2 images are distorted and undistorted here; depth maps get the same remap
(nearest neighbour), since they are registered to the colour image.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import DatasetError
from romeo_harness.core.formats import read_tum
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.datasets.base import (
    DatasetOptions,
    FrameIndex,
    NativeLayoutAdapter,
    check_increasing,
    image_size,
    parse_floats,
    read_rows,
    require_file,
    resolve_folder,
    subfolders_with,
)

# fx fy cx cy and OpenCV (k1 k2 p1 p2 k3), TUM "file formats / intrinsic parameters" page.
TUM_CAMERAS: dict[str, tuple[tuple[float, float, float, float], tuple[float, ...] | None]] = {
    "fr1": ((517.3, 516.5, 318.6, 255.3), (0.2624, -0.9531, -0.0054, 0.0026, 1.1633)),
    "fr2": ((520.9, 521.0, 325.1, 249.7), (0.2312, -0.7849, -0.0033, -0.0001, 0.9172)),
    "fr3": ((535.4, 539.2, 320.1, 247.6), None),  # fr3 images are already undistorted
}
_FREIBURG = re.compile(r"freiburg([123])")
_SHORT = re.compile(r"^(?:rgbd_dataset_)?(?:fr|freiburg)([123])[/_](.+)$")


@dataclass(frozen=True)
class TumLayoutOptions(DatasetOptions):
    """Options of the TUM-style layouts (TUM RGB-D, ETH3D SLAM)."""

    intrinsics: tuple[float, ...] | None = None  # fx fy cx cy override
    depth_max_dt_s: float = 0.02  # rgb/depth association tolerance (TUM associate.py)
    gt_duplicates: Literal["error", "first"] = "error"  # repeated GT stamps
    recordings: dict[str, str | None] | None = None  # scene name -> folder name

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.intrinsics is not None and len(self.intrinsics) != 4:
            raise ValueError(f"intrinsics must be [fx, fy, cx, cy], got {list(self.intrinsics)}")


class TumLayoutAdapter(NativeLayoutAdapter):
    """rgb.txt / depth.txt / groundtruth.txt folders; subclasses supply the camera."""

    Config: ClassVar[type] = TumLayoutOptions
    default_size: ClassVar[tuple[int, int]] = (640, 480)

    def sequence_names(self) -> list[str]:
        return subfolders_with(self.root, "rgb.txt")

    def sequence_dir(self, name: str) -> Path:
        return resolve_folder(self.root, name, self.conf.recordings)

    def _frame_index(self, seq_dir: Path) -> FrameIndex:
        listing = seq_dir / "rgb.txt"
        stamps, paths, lines = _read_file_list(listing, seq_dir)
        check_increasing(listing, stamps, lines)
        depth_listing = seq_dir / "depth.txt"
        depth_paths, count = None, None
        if self.conf.load_depth and depth_listing.is_file():
            depth_stamps, depth_files, _ = _read_file_list(depth_listing, seq_dir)
            depth_paths = _associate(stamps, depth_stamps, depth_files, self.conf.depth_max_dt_s)
            count = len(depth_files)
        return FrameIndex(listing, stamps, tuple(paths), depth_paths, depth_listing, count)

    def _ground_truth(self, seq_dir: Path) -> Trajectory | None:
        path = seq_dir / "groundtruth.txt"
        if not path.is_file():
            return self._missing_gt(path)
        return read_tum(path, duplicates=self.conf.gt_duplicates)

    def _size(self, first_image: Path | None) -> tuple[int, int]:
        return image_size(first_image) if first_image is not None else self.default_size


@dataclass(frozen=True)
class TumRgbdOptions(TumLayoutOptions):
    camera: Literal["fr1", "fr2", "fr3"] | None = None  # None: from the folder name
    distortion: tuple[float, ...] | None = None  # OpenCV k1 k2 p1 p2 [k3]; with intrinsics
    # TUM's own fr2/desk ground truth repeats a timestamp (line 10863): keep the first.
    gt_duplicates: Literal["error", "first"] = "first"


class TumRgbd(TumLayoutAdapter):
    """TUM RGB-D sequences by folder name, e.g. ``rgbd_dataset_freiburg1_desk`` or ``fr1/desk``."""

    name = "tum_rgbd"
    display_name = "TUM-RGBD"
    Config: ClassVar[type] = TumRgbdOptions
    environment = "indoor"

    def sequence_dir(self, name: str) -> Path:
        short = _SHORT.match(name)
        if short and not (self.root / name).is_dir():
            name = f"rgbd_dataset_freiburg{short.group(1)}_{short.group(2).replace('/', '_')}"
        return super().sequence_dir(name)

    def _native_camera(self, seq_dir: Path, first_image: Path | None) -> Camera:
        width, height = self._size(first_image)
        conf = self.conf
        if conf.intrinsics is not None:
            dist = None if conf.distortion is None else np.asarray(conf.distortion)
            return Camera.from_params(width, height, *conf.intrinsics, dist=dist)
        calib = seq_dir / "calibration.txt"
        if calib.is_file():  # a user's (or the synthetic generator's) own calibration
            return Camera.from_params(width, height, *read_calibration_txt(calib))
        key = conf.camera
        if key is None:
            match = _FREIBURG.search(seq_dir.name)
            if match is None:
                raise DatasetError(
                    f"{seq_dir}: cannot tell the TUM camera from the folder name (expected "
                    "'rgbd_dataset_freiburgN_...'); set camera=fr1|fr2|fr3 or "
                    "intrinsics=[fx,fy,cx,cy]"
                )
            key = f"fr{match.group(1)}"
        params, dist = TUM_CAMERAS[key]
        dist = None if dist is None else np.array(dist)
        return Camera.from_params(width, height, *params, dist=dist)


def read_calibration_txt(path: Path) -> tuple[float, float, float, float]:
    """ETH3D-style ``calibration.txt``: one line ``fx fy cx cy`` (trailing newline optional)."""
    rows = read_rows(path)
    expected = "fx fy cx cy"
    if len(rows) != 1 or len(rows[0][1]) != 4:
        got = sum(len(tokens) for _, tokens in rows)
        raise DatasetError(f"{path}: expected one line '{expected}', got {got} values")
    number, tokens = rows[0]
    fx, fy, cx, cy = parse_floats(path, number, tokens, expected)
    return fx, fy, cx, cy


def _read_file_list(path: Path, seq_dir: Path) -> tuple[np.ndarray, list[Path], list[int]]:
    """``timestamp filename`` lines (rgb.txt, depth.txt) -> stamps (s), paths, line numbers."""
    require_file(path)
    stamps, paths, lines = [], [], []
    for number, tokens in read_rows(path):
        if len(tokens) != 2:
            raise DatasetError(
                f"{path}:{number}: {len(tokens)} values, expected 'timestamp filename'"
            )
        stamps.append(parse_floats(path, number, tokens[:1], "timestamp filename")[0])
        paths.append(seq_dir / tokens[1])
        lines.append(number)
    return np.asarray(stamps, dtype=np.float64), paths, lines


def _associate(stamps_s: np.ndarray, other_s: np.ndarray, other_paths: list[Path],
               max_dt_s: float) -> tuple[Path | None, ...]:
    """For each stamp, the path of the nearest other stamp within max_dt_s, else None."""
    if other_s.size == 0:
        return (None,) * stamps_s.size
    order = np.argsort(other_s)
    other_s = other_s[order]
    right = np.clip(np.searchsorted(other_s, stamps_s), 0, other_s.size - 1)
    left = np.maximum(right - 1, 0)
    nearer_left = np.abs(other_s[left] - stamps_s) <= np.abs(other_s[right] - stamps_s)
    pick = np.where(nearer_left, left, right)
    ok = np.abs(other_s[pick] - stamps_s) <= max_dt_s
    return tuple(other_paths[order[j]] if good else None for j, good in zip(pick, ok))
