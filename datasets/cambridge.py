"""Cambridge Landmarks (Kendall et al., ICCV 2015): handheld phone video, outdoor, SfM GT.

Layout per scene: ``<Scene>/{dataset_train.txt, dataset_test.txt, reconstruction.nvm,
seqN/frameXXXXX.png}``. A split file has 3 header lines, then
``seqN/frameXXXXX.png X Y Z W P Q R``: XYZ is the camera centre in the world and WPQR the
quaternion (w, x, y, z) of the world-to-camera rotation R, so ``world_from_cam = [R^T | c]``
(on ShopFacade the camera x axis computed this way follows the sideways walk).

For VO a sequence is one video, ``"<Scene>/seqN"``: the frames of both splits (option
``split``) ordered by frame number. A bare ``"<Scene>"`` means one video of it:
``scene_sequences[<Scene>]`` if configured, else the video with most test frames (the
paper does not say which one it ran).

There are no timestamps: ``t = frame_number / frame_rate_hz``. The frames are the
dataset's 2 Hz subsampling of the phone video (PoseNet paper, Sec. 5), not the raw
30 Hz: on ShopFacade consecutive frames are a median 0.75 m apart, i.e. a 1.5 m/s walk at
2 Hz (22 m/s at 30 Hz). Intrinsics: the NVM focal length (median over the video's images;
its radial term is ignored), principal point at the image centre; ``focal_px``
overrides. Paths written by other tools (``D:/.../ShopFacade/seq2/frame00001.png``) are
reduced to their trailing ``seqN/frameXXXXX.png``.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import DatasetError, DatasetNotFound
from romeo_harness.core.formats import QUAT_NORM_TOL
from romeo_harness.core.geometry import matrix_from_quat_xyzw, se3_from_rt, wxyz_to_xyzw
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
)

logger = logging.getLogger(__name__)

SPLIT_FILES = {"train": ("dataset_train.txt",), "test": ("dataset_test.txt",),
               "all": ("dataset_train.txt", "dataset_test.txt")}
ROW_LAYOUT = "seqN/frameXXXXX.png X Y Z W P Q R"
_IMAGE = re.compile(r"([^/\\]+)[/\\]([^/\\]*?(\d+)\.\w+)$")  # (seq, file, frame number)
_DEFAULT_SIZE = (1920, 1080)  # used only by `check` when no image exists


@dataclass(frozen=True)
class SplitRow:
    seq: str
    file: str
    frame: int
    centre_m: np.ndarray  # (3,) camera centre in the world
    quat_wxyz: np.ndarray  # (4,) world-to-camera rotation
    source: Path
    line: int


@dataclass(frozen=True)
class CambridgeOptions(DatasetOptions):
    frame_rate_hz: float = 2.0  # the dataset's subsampling of the video (see module doc)
    split: Literal["all", "train", "test"] = "all"
    focal_px: float | None = None  # overrides the NVM focal length
    scene_sequences: dict[str, str] | None = None  # "<Scene>" -> "seqN"


class CambridgeLandmarks(NativeLayoutAdapter):
    """Cambridge videos by ``"<Scene>/seqN"`` (or ``"<Scene>"``, see module doc)."""

    name = "cambridge"
    display_name = "Cambridge"
    Config: ClassVar[type] = CambridgeOptions
    environment = "outdoor"
    notes = ("Cambridge GT is an SfM reconstruction scaled by its authors: approximately metric",)

    def sequence_names(self) -> list[str]:
        if not self.root.is_dir():
            return []
        names = []
        for scene in sorted(p for p in self.root.iterdir() if p.is_dir()):
            if any((scene / f).is_file() for f in SPLIT_FILES["all"]):
                try:
                    seqs = {row.seq for row in self._rows(scene)}
                except DatasetError:
                    seqs = set()
                names += [f"{scene.name}/{s}" for s in sorted(seqs, key=_natural)] or [scene.name]
        return names

    def sequence_dir(self, name: str) -> Path:
        scene, _, seq = name.partition("/")
        scene_dir = resolve_folder(self.root, scene)
        if not seq:
            seq = (self.conf.scene_sequences or {}).get(scene) or self._default_seq(scene_dir)
            logger.info("Cambridge %s: using video %s", scene, seq)
        return scene_dir / seq

    def _default_seq(self, scene_dir: Path) -> str:
        for split in ("test", "all"):
            rows = self._rows(scene_dir, split, required=False)
            if rows:
                seqs = [r.seq for r in rows]
                return max(sorted(set(seqs), key=_natural), key=seqs.count)
        raise DatasetNotFound(f"{scene_dir}: no dataset_test.txt or dataset_train.txt")

    def _rows(self, scene_dir: Path, split: str | None = None,
              required: bool = True) -> list[SplitRow]:
        files = [scene_dir / f for f in SPLIT_FILES[split or self.conf.split]]
        present = [f for f in files if f.is_file()]
        if required and len(present) < len(files):
            require_file(next(f for f in files if not f.is_file()))
        return [row for f in present for row in read_split_file(f)]

    def _seq_rows(self, seq_dir: Path) -> list[SplitRow]:
        rows = [r for r in self._rows(seq_dir.parent) if r.seq == seq_dir.name]
        if not rows:
            listed = sorted({r.seq for r in self._rows(seq_dir.parent)}, key=_natural)
            raise DatasetNotFound(
                f"{seq_dir}: no frames of {seq_dir.name} in the {self.conf.split} split "
                f"(videos listed: {', '.join(listed) or 'none'})"
            )
        rows.sort(key=lambda r: r.frame)
        frames = [r.frame for r in rows]
        dup = np.flatnonzero(np.diff(frames) == 0)
        if dup.size:
            raise DatasetError(
                f"{seq_dir.parent}: frame {rows[dup[0]].file} of {seq_dir.name} is listed twice"
            )
        return rows

    def _display_dir(self, seq_dir: Path) -> Path:
        return seq_dir.parent  # the split files live in the scene folder

    def _frame_index(self, seq_dir: Path) -> FrameIndex:
        rows = self._seq_rows(seq_dir)
        stamps = np.array([r.frame for r in rows], dtype=np.float64) / self.conf.frame_rate_hz
        sources = sorted({r.source.name for r in rows})
        listing = seq_dir.parent / " + ".join(sources)  # the split file(s) listing this video
        check_increasing(listing, stamps, [r.line for r in rows])
        return FrameIndex(listing, stamps, tuple(seq_dir / r.file for r in rows))

    def _native_camera(self, seq_dir: Path, first_image: Path | None) -> Camera:
        width, height = image_size(first_image) if first_image is not None else _DEFAULT_SIZE
        focal = self.conf.focal_px
        if focal is None:
            focal = nvm_focal_px(seq_dir.parent / "reconstruction.nvm", seq_dir.name)
        # Principal point at the image centre, in pixel-centre coordinates (Camera's).
        return Camera.from_params(width, height, focal, focal, (width - 1) / 2, (height - 1) / 2)

    def _ground_truth(self, seq_dir: Path) -> Trajectory | None:
        rows = self._seq_rows(seq_dir)
        stamps = np.array([r.frame for r in rows], dtype=np.float64) / self.conf.frame_rate_hz
        return Trajectory(stamps, world_from_cam_of_rows(rows))


def read_split_file(path: Path) -> list[SplitRow]:
    """Rows of dataset_train.txt / dataset_test.txt (3 header lines skipped, checked)."""
    rows_with_headers = read_rows(path)  # checks existence and encoding
    for number, tokens in rows_with_headers[:3]:
        if number > 3:
            break
        if len(tokens) == 8 and _IMAGE.search(tokens[0]):
            raise DatasetError(f"{path}:{number}: a data line inside the 3 header lines")
    rows = []
    for number, tokens in read_rows(path, skip_lines=3):
        if len(tokens) != 8:
            raise DatasetError(f"{path}:{number}: {len(tokens)} values, expected '{ROW_LAYOUT}'")
        match = _IMAGE.search(tokens[0])
        if match is None:
            raise DatasetError(f"{path}:{number}: '{tokens[0]}' is not 'seqN/frameXXXXX.png'")
        values = parse_floats(path, number, tokens[1:], ROW_LAYOUT)
        quat = np.asarray(values[3:])
        if abs(np.linalg.norm(quat) - 1.0) > QUAT_NORM_TOL:
            norm = np.linalg.norm(quat)
            raise DatasetError(f"{path}:{number}: quaternion norm {norm:.6f}, expected 1")
        rows.append(SplitRow(match.group(1), match.group(2), int(match.group(3)),
                             np.asarray(values[:3]), quat, path, number))
    return rows


def world_from_cam_of_rows(rows: list[SplitRow]) -> np.ndarray:
    """(N, 4, 4) ``[R^T | c]`` from camera centres and world-to-camera quaternions."""
    cam_from_world_rot = matrix_from_quat_xyzw(wxyz_to_xyzw(np.stack([r.quat_wxyz for r in rows])))
    centres = np.stack([r.centre_m for r in rows])
    return se3_from_rt(np.swapaxes(cam_from_world_rot, 1, 2), centres)


def nvm_focal_px(path: Path, seq: str) -> float:
    """Median NVM_V3 focal length over the images of one video (``seqN/...`` names)."""
    require_file(path, " (or set focal_px)")
    lines = iter(enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1))
    number, header = next(lines, (1, ""))
    if not header.startswith("NVM_V3"):
        raise DatasetError(f"{path}:{number}: expected 'NVM_V3' header")
    count = None
    focals = []
    for number, line in lines:
        tokens = line.split()
        if not tokens:
            continue
        if count is None:
            count = int(parse_floats(path, number, tokens[:1], "number of cameras")[0])
            continue
        if len(tokens) < 10:
            raise DatasetError(
                f"{path}:{number}: expected '<image> <focal> qw qx qy qz cx cy cz r 0'"
            )
        if tokens[0].replace("\\", "/").split("/")[-2:-1] == [seq]:
            focals.append(parse_floats(path, number, tokens[1:2], "<image> <focal> ...")[0])
        count -= 1
        if count == 0:
            break
    if not focals:
        raise DatasetError(f"{path}: no camera of {seq} (set focal_px)")
    return float(np.median(focals))


def _natural(text: str) -> tuple:
    return tuple(int(t) if t.isdigit() else t for t in re.split(r"(\d+)", text))
