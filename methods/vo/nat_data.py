"""Training data for noise-augmented training: TartanAir folders and the project's sequences.

Both become :class:`TrainingSequence` objects (grey images, metric depth, camera poses
``world_from_cam`` in the project's camera convention: x right, y down, z forward), from
which :class:`ClipSampler` draws short clips at a small working resolution.

TartanAir layout (the official download, one trajectory per folder)::

    <root>/<env>/<Easy|Hard>/P000/image_left/000000_left.png
                                 /depth_left/000000_left_depth.npy   (float32 metres, z-depth)
                                 /pose_left.txt                      (tx ty tz qx qy qz qw per line)

``pose_left.txt`` gives the left camera's pose in the world as position and xyzw
quaternion, with both the world and the camera body in TartanAir's NED axes (x forward,
y right, z down). The camera's optical axes are (right, down, forward) = (y, z, x) of the
body, so ``world_from_cam = M @ world_from_body_ned @ M^T`` with ``M`` the cyclic axis
permutation below; the world is re-expressed the same way (M is a rotation, det +1).
TartanAir's pinhole camera is fx = fy = 320, cx = 320, cy = 240 at 640 x 480.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence as SequenceABC
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import cv2
import numpy as np

from romeo_harness.core.association import interpolate_poses
from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import DatasetError, DatasetNotFound
from romeo_harness.core.geometry import invert_se3, matrix_from_quat_xyzw, se3_from_rt
from romeo_harness.core.sequence import Sequence
from romeo_harness.methods.vo.flow import to_grey

logger = logging.getLogger(__name__)

# Rows: camera x (right), y (down), z (forward) in NED body axes (forward, right, down).
CAM_FROM_NED = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
TARTANAIR_SIZE = (640, 480)  # (W, H) of the published images
TARTANAIR_INTRINSICS = (320.0, 320.0, 320.0, 240.0)  # fx, fy, cx, cy at TARTANAIR_SIZE
TARTANAIR_DIFFICULTIES = ("Easy", "Hard")


class TrainingSequence(Protocol):
    """Frames with ground-truth depth and poses, indexable in time order."""

    name: str
    camera: Camera  # intrinsics of the images ``frame`` returns

    def __len__(self) -> int: ...

    def frame(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(H, W) float32 grey in [0, 1], (H, W) float32 depth in metres (0 = invalid),
        (4, 4) float64 ``world_from_cam``."""


def world_from_cam_from_ned(pose_rows: np.ndarray) -> np.ndarray:
    """TartanAir ``tx ty tz qx qy qz qw`` rows (NED world and body) -> (N, 4, 4) poses.

    The result maps camera coordinates (x right, y down, z forward) to a world with the
    same axis convention (world x = NED east, y = down, z = north).

    >>> straight = np.array([[0, 0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 0, 1.0]])  # 1 m north
    >>> world_from_cam_from_ned(straight)[1, :3, 3]  # forward is the camera's +z
    array([0., 0., 1.])
    """
    rows = np.asarray(pose_rows, np.float64)
    world_from_body = se3_from_rt(matrix_from_quat_xyzw(rows[:, 3:7]), rows[:, :3])
    m = np.eye(4)
    m[:3, :3] = CAM_FROM_NED
    return m @ world_from_body @ m.T


def _resized_camera(size: tuple[int, int], native_size: tuple[int, int],
                    intrinsics: tuple[float, float, float, float]) -> Camera:
    native = Camera.from_params(native_size[0], native_size[1], *intrinsics)
    return native if size == native_size else native.resized(*size)


class TartanAirSequence:
    """One TartanAir trajectory folder (``.../<env>/<Easy|Hard>/P000``).

    Images smaller than 640 x 480 (a downsampled copy) get the intrinsics scaled with
    the pixel-centre convention.
    """

    def __init__(self, path: Path | str,
                 intrinsics: tuple[float, float, float, float] = TARTANAIR_INTRINSICS) -> None:
        self.path = Path(path)
        pose_file = self.path / "pose_left.txt"
        if not pose_file.is_file():
            raise DatasetNotFound(f"{pose_file}: missing (not a TartanAir trajectory folder)")
        self.images = sorted((self.path / "image_left").glob("*_left.png"))
        self.depths = sorted((self.path / "depth_left").glob("*_left_depth.npy"))
        try:
            rows = np.loadtxt(pose_file, ndmin=2)
        except ValueError as exc:
            raise DatasetError(f"{pose_file}: not a table of numbers ({exc})") from None
        if rows.shape[1] != 7:
            raise DatasetError(f"{pose_file}: expected 7 columns (tx ty tz qx qy qz qw), "
                               f"got {rows.shape[1]}")
        if not self.images:
            raise DatasetError(f"{self.path / 'image_left'}: no *_left.png images")
        if not (len(self.images) == len(self.depths) == len(rows)):
            raise DatasetError(
                f"{self.path}: {len(self.images)} images, {len(self.depths)} depth files and "
                f"{len(rows)} poses; TartanAir has one of each per frame"
            )
        for image, depth in zip(self.images, self.depths):
            if image.name.split("_")[0] != depth.name.split("_")[0]:
                raise DatasetError(f"{depth}: does not belong to {image.name}")
        self.world_from_cam = world_from_cam_from_ned(rows)
        parts = self.path.parts
        self.name = "/".join(parts[-3:]) if len(parts) >= 3 else self.path.name
        first = cv2.imread(str(self.images[0]), cv2.IMREAD_UNCHANGED)
        if first is None:
            raise DatasetError(f"{self.images[0]}: unreadable image")
        self.camera = _resized_camera((first.shape[1], first.shape[0]), TARTANAIR_SIZE, intrinsics)

    def __len__(self) -> int:
        return len(self.images)

    def frame(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        bgr = cv2.imread(str(self.images[k]), cv2.IMREAD_COLOR)
        if bgr is None:
            raise DatasetError(f"{self.images[k]}: unreadable image")
        depth = np.load(self.depths[k]).astype(np.float32)
        if depth.shape != bgr.shape[:2]:
            raise DatasetError(f"{self.depths[k]}: depth {depth.shape} but image {bgr.shape[:2]}")
        depth[~np.isfinite(depth) | (depth < 0)] = 0.0
        grey = to_grey(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
        return grey, depth, self.world_from_cam[k]


def find_tartanair_sequences(root: Path | str) -> list[TartanAirSequence]:
    """Every trajectory under ``root`` (the download root, one environment, or one P###)."""
    root = Path(root)
    if not root.is_dir():
        raise DatasetNotFound(f"{root}: TartanAir root not found")
    if (root / "pose_left.txt").is_file():
        return [TartanAirSequence(root)]
    patterns = [f"{env}{d}/P*" for env in ("*/", "") for d in TARTANAIR_DIFFICULTIES]
    folders = sorted({p for pattern in patterns for p in root.glob(pattern)
                      if (p / "pose_left.txt").is_file()})
    if not folders:
        raise DatasetNotFound(f"{root}: no <env>/<Easy|Hard>/P###/pose_left.txt below it")
    return [TartanAirSequence(p) for p in folders]


class HarnessSequence:
    """A sequence loaded by one of the project's dataset adapters, with depth and GT."""

    def __init__(self, sequence: Sequence) -> None:
        if sequence.gt is None or not sequence.has_depth:
            raise DatasetError(f"{sequence.dataset}/{sequence.name}: training needs ground-truth "
                               "depth and poses (synthetic, TUM-RGBD, ETH3D)")
        self.sequence = sequence
        self.name = f"{sequence.dataset}/{sequence.name}"
        self.camera = sequence.camera
        self.world_from_cam = interpolate_poses(sequence.gt, sequence.timestamps_s).world_from_cam

    def __len__(self) -> int:
        return len(self.sequence)

    def frame(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        frame = self.sequence.load_frame(k)
        if frame.depth_m is None:
            raise DatasetError(f"{self.name}: frame {k} has no depth")
        return to_grey(frame.image), frame.depth_m.astype(np.float32), self.world_from_cam[k]


def load_harness_sequences(adapter: Any, names: SequenceABC[str] | None = None) -> list[HarnessSequence]:
    """The named sequences (default: all) that a dataset adapter reads (the caller picks the
    adapter from the run layer's registry; this module imports no dataset)."""
    chosen = list(names) if names else adapter.sequence_names()
    return [HarnessSequence(adapter.load(name)) for name in chosen]


# --------------------------------------------------------------------------- clips


@dataclass(frozen=True)
class ClipConfig:
    length: int = 3  # frames per clip
    max_gap: int = 2  # consecutive clip frames are 1..max_gap frames apart
    size: tuple[int, int] = (64, 96)  # (H, W) working resolution, multiples of 8
    normalise_scale: bool = True  # divide depths and translations by the clip's median depth

    def __post_init__(self) -> None:
        if self.length < 2 or self.max_gap < 1:
            raise ValueError("clips need length >= 2 and max_gap >= 1")
        if self.size[0] % 8 or self.size[1] % 8 or min(self.size) < 8:
            raise ValueError(f"size must be multiples of 8, got {self.size}")


@dataclass(frozen=True)
class Clip:
    """Frames of one sequence at the working resolution."""

    images: np.ndarray  # (N, H, W) float32 grey in [0, 1]
    depths: np.ndarray  # (N, H, W) float32, 0 = invalid (scene units after normalisation)
    world_from_cam: np.ndarray  # (N, 4, 4) float64
    camera: Camera  # intrinsics at (H, W)
    source: str  # "sequence name: frame indices"


class ClipSampler:
    """Draws clips uniformly over sequences, start frames and frame gaps."""

    def __init__(self, sequences: SequenceABC[TrainingSequence], config: ClipConfig = ClipConfig()
                 ) -> None:
        self.config = config
        self.sequences = [s for s in sequences if len(s) >= config.length]
        if not self.sequences:
            raise DatasetError(f"no training sequence has the {config.length} frames a clip needs")

    def sample(self, rng: np.random.Generator) -> Clip:
        seq = self.sequences[int(rng.integers(len(self.sequences)))]
        n = self.config.length
        max_gap = max(1, min(self.config.max_gap, (len(seq) - 1) // (n - 1)))
        gap = int(rng.integers(1, max_gap + 1))
        start = int(rng.integers(0, len(seq) - gap * (n - 1)))
        return self.clip(seq, [start + gap * k for k in range(n)])

    def clip(self, seq: TrainingSequence, indices: SequenceABC[int]) -> Clip:
        height, width = self.config.size
        images, depths, poses = [], [], []
        for k in indices:
            grey, depth, pose = seq.frame(k)
            images.append(cv2.resize(grey, (width, height), interpolation=cv2.INTER_AREA))
            depths.append(cv2.resize(depth, (width, height), interpolation=cv2.INTER_NEAREST))
            poses.append(pose)
        depth_stack = np.stack(depths).astype(np.float32)
        world_from_cam = np.stack(poses)
        # Express the clip relative to its first camera: the same scene in every start pose.
        world_from_cam = invert_se3(world_from_cam[0]) @ world_from_cam
        if self.config.normalise_scale:
            valid = depth_stack[0] > 0
            scale = float(np.median(depth_stack[0][valid])) if valid.any() else 1.0
            depth_stack = depth_stack / scale
            world_from_cam[:, :3, 3] /= scale
        camera = seq.camera if (seq.camera.width, seq.camera.height) == (width, height) \
            else seq.camera.resized(width, height)
        return Clip(np.stack(images).astype(np.float32), depth_stack, world_from_cam, camera,
                    f"{seq.name}: frames {', '.join(map(str, indices))}")
