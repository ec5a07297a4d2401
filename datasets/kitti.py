"""KITTI Odometry (Geiger et al., CVPR 2012): car, outdoor, 10 Hz rectified stereo.

Layout (``data_odometry_*.zip`` unpacked): ``[dataset/]sequences/XX/{image_2/NNNNNN.png,
calib.txt, times.txt}`` and ``[dataset/]poses/XX.txt`` (00-10 only).

Pitfalls handled here:

- intrinsics differ by sequence (image sizes 1241x376, 1242x375, 1226x370): read from
  each sequence's calib.txt; ``image_N`` uses ``PN``;
- the poses are ``world_from_cam0`` (the left grey camera), but image_2 comes from the
  left colour camera. The rectified projection is ``P2 = K [I | t]`` with ``t`` the
  position of camera 0's origin in camera 2 (``cam2_from_cam0 = [I | t]``,
  ``t = K^-1 P2[:, 3]``, ~6 cm along x). So ``world_from_cam2 = world_from_cam0 @
  cam0_from_cam2`` with ``cam0_from_cam2 = [I | -t]``. (The common shortcut
  ``t_x = P2[0, 3] / fx`` ignores the small ``P2[2, 3]`` term: ~3 mm.)
- poses carry no stamps: they come from times.txt (frame i = line i).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import DatasetError, DatasetNotFound
from romeo_harness.core.formats import read_kitti, read_kitti_times
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.datasets.base import (
    DatasetOptions,
    FrameIndex,
    NativeLayoutAdapter,
    image_size,
    parse_floats,
    read_rows,
    require_file,
    resolve_folder,
)

GT_SEQUENCES = tuple(f"{i:02d}" for i in range(11))  # public poses: 00-10
_DEFAULT_SIZE = (1241, 376)  # 00-02, used only by `check` when no image exists


# ``camera: auto`` takes the first of these a sequence holds: the left colour camera the
# paper's tables use, else the left grey one (KITTI ships the two pairs as separate zips).
AUTO_CAMERAS = ("image_2", "image_0", "image_3", "image_1")


@dataclass(frozen=True)
class KittiOptions(DatasetOptions):
    camera: Literal["image_0", "image_1", "image_2", "image_3", "auto"] = "image_2"


class KittiOdometry(NativeLayoutAdapter):
    """KITTI sequences by folder name under ``sequences/`` (``"00"``; ``"0"`` works too)."""

    name = "kitti"
    display_name = "KITTI Odometry"
    Config: ClassVar[type] = KittiOptions
    environment = "outdoor"

    @property
    def base(self) -> Path:
        """The folder holding ``sequences/`` and ``poses/`` (root or root/dataset)."""
        nested = self.root / "dataset"
        return nested if (nested / "sequences").is_dir() else self.root

    def sequence_names(self) -> list[str]:
        folder = self.base / "sequences"
        return sorted(p.name for p in folder.iterdir() if p.is_dir()) if folder.is_dir() else []

    def sequence_dir(self, name: str) -> Path:
        folder = self.base / "sequences"
        if not folder.is_dir():
            raise DatasetNotFound(f"{folder}: KITTI 'sequences' folder not found under {self.root}")
        if name.isdigit() and not (folder / name).is_dir():
            name = f"{int(name):02d}"
        return resolve_folder(folder, name)

    def camera_folder(self, seq_dir: Path) -> str:
        """The image folder of the configured camera (``auto``: the first present)."""
        if self.conf.camera != "auto":
            return self.conf.camera
        present = [name for name in AUTO_CAMERAS if (seq_dir / name).is_dir()]
        if not present:
            raise DatasetError(f"{seq_dir}: no image folder; {camera_hint(seq_dir)}")
        return present[0]

    def _frame_index(self, seq_dir: Path) -> FrameIndex:
        listing = seq_dir / "times.txt"
        camera = self.camera_folder(seq_dir)
        if not require_file(listing).read_bytes().strip():
            raise DatasetError(f"{listing}: empty; expected one timestamp per image of "
                               f"{camera} (an empty sequence)")
        stamps = read_kitti_times(listing)
        images = seq_dir / camera
        if not images.is_dir():
            raise DatasetError(f"{images}: not found; {camera_hint(seq_dir)}")
        paths = tuple(images / f"{i:06d}.png" for i in range(stamps.shape[0]))
        beyond = images / f"{stamps.shape[0]:06d}.png"
        if beyond.exists():
            n_images = sum(1 for _ in images.glob("[0-9][0-9][0-9][0-9][0-9][0-9].png"))
            raise DatasetError(
                f"{listing}: {stamps.shape[0]} rows but {images} holds {n_images} images "
                f"({beyond.name} has no timestamp); expected one row per image")
        return FrameIndex(listing, stamps, paths)

    def _native_camera(self, seq_dir: Path, first_image: Path | None) -> Camera:
        projection = read_calib(seq_dir / "calib.txt")[f"P{self.camera_folder(seq_dir)[-1]}"]
        width, height = image_size(first_image) if first_image is not None else _DEFAULT_SIZE
        K = projection[:, :3]
        return Camera.from_params(width, height, K[0, 0], K[1, 1], K[0, 2], K[1, 2])

    def _ground_truth(self, seq_dir: Path) -> Trajectory | None:
        path = self.base / "poses" / f"{seq_dir.name}.txt"
        if not path.is_file():
            if seq_dir.name in GT_SEQUENCES:
                return self._missing_gt(path)
            return None  # 11-21: no public ground truth
        return self._gt_to_camera(seq_dir, read_kitti(path, times=seq_dir / "times.txt"))

    def _gt_to_camera(self, seq_dir: Path, gt: Trajectory) -> Trajectory:
        """Camera-0 poses (the poses file's, or a ``groundtruth`` file's) -> the chosen
        camera's, with its P's 4th column."""
        projection = read_calib(seq_dir / "calib.txt")[f"P{self.camera_folder(seq_dir)[-1]}"]
        return Trajectory(gt.timestamps_s, gt.world_from_cam @ cam0_from_camera(projection))


def camera_hint(seq_dir: Path) -> str:
    """Which camera folders a sequence has and how to pick one: a download of the grey
    images only (data_odometry_gray.zip) has image_0 and image_1, not image_2.

    >>> camera_hint(Path("/no/such/sequences/00"))
    'sequences/00 has no image_0..image_3 folder'
    """
    shown = f"{seq_dir.parent.name}/{seq_dir.name}"
    present = sorted(p.name for p in seq_dir.glob("image_[0-3]") if p.is_dir())
    if not present:
        return f"{shown} has no image_0..image_3 folder"
    if len(present) == 1:
        return (f"{shown} has {present[0]} only; set camera: {present[0]} "
                f"(--dataset-set camera={present[0]})")
    return f"{shown} has {', '.join(present)}; set camera: to one of them"


def read_calib(path: Path) -> dict[str, np.ndarray]:
    """calib.txt ``P0:``..``P3:`` (3x4, row-major) and ``Tr:`` lines; all P's required."""
    out: dict[str, np.ndarray] = {}
    for number, tokens in read_rows(path):
        key = tokens[0].rstrip(":")
        if not tokens[0].endswith(":"):
            raise DatasetError(f"{path}:{number}: expected 'KEY: 12 values', got '{tokens[0]}'")
        values = parse_floats(path, number, tokens[1:], f"{key}: 12 values (row-major 3x4)")
        if len(values) != 12:
            raise DatasetError(f"{path}:{number}: {key} has {len(values)} values, expected 12")
        out[key] = np.asarray(values).reshape(3, 4)
    missing = [k for k in ("P0", "P1", "P2", "P3") if k not in out]
    if missing:
        raise DatasetError(
            f"{path}: missing {', '.join(missing)} (expected lines 'P0: ...' to 'P3: ...')"
        )
    for key in ("P0", "P1", "P2", "P3"):
        K = out[key][:, :3]
        if K[0, 0] <= 0 or K[1, 1] <= 0 or abs(K[2, 2] - 1) > 1e-9 or K[1, 0] or K[2, 0] or K[2, 1]:
            raise DatasetError(f"{path}: {key} is not a rectified projection K [I | t]")
    return out


def cam0_from_camera(projection: np.ndarray) -> np.ndarray:
    """(4, 4) ``cam0_from_camN`` of a rectified KITTI camera from its ``PN``.

    ``PN = K [I | t]`` maps cam0 points, so ``camN_from_cam0 = [I | t]``, t = K^-1 PN[:, 3].

    >>> p2 = np.array([[718.856, 0, 607.1928, 45.38225], [0, 718.856, 185.2157, -0.1130160],
    ...                [0, 0, 1, 0.003779761]])
    >>> np.round(cam0_from_camera(p2)[:3, 3], 4)
    array([-0.0599,  0.0011, -0.0038])
    """
    t = np.linalg.solve(projection[:, :3], projection[:, 3])
    cam0_from_cam = np.eye(4)
    cam0_from_cam[:3, 3] = -t
    return cam0_from_cam
