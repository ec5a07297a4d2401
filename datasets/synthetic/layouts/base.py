"""What every native-layout writer shares: the writer interface, stamps, PNG and text output."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import cv2
import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.files import atomic_write_text
from romeo_harness.datasets.base import SIDECAR_DEPTH_SCALE, sidecar_depth_path

PNG_PARAMS = [cv2.IMWRITE_PNG_COMPRESSION, 3]  # fixed: same pixels -> same bytes
TUM_DEPTH_FACTOR = 5000.0  # TUM RGB-D and ETH3D: uint16 = depth_m * 5000


@dataclass(frozen=True)
class Video:
    """One camera track of a unit: image stamps and the pose of the rendered camera.

    Attributes:
        name: video name inside the unit (the unit name, or Cambridge's 'seqN').
        stamps_ns: (N,) int64 image stamps.
        world_from_cam: maps (M,) int64 stamps in ns (any, not only image stamps) to
            (M, 4, 4) poses of the camera that took the images.
    """

    name: str
    stamps_ns: np.ndarray
    world_from_cam: Callable[[np.ndarray], np.ndarray]


class LayoutWriter(ABC):
    """Writes one unit (a sequence, or a Cambridge scene with its videos) in a native layout.

    The suite calls ``image_stamps_ns`` per video, ``write_frame`` per image, then
    ``finish`` once with every video; ``unit_dir`` is deleted before a (re)generation and
    receives the completion marker afterwards.
    """

    key: ClassVar[str]
    writes_depth: ClassVar[bool] = False

    def __init__(self, root: Path, name: str, camera: Camera,
                 options: Mapping | None = None) -> None:
        self.root = Path(root)
        self.name = name
        self.camera = camera
        self.options = dict(options or {})
        unknown = set(self.options) - set(self.allowed_options())
        if unknown:
            raise ValueError(f"{self.key}: unknown sequence options {sorted(unknown)}")

    def allowed_options(self) -> tuple[str, ...]:
        return ()

    @property
    @abstractmethod
    def unit_dir(self) -> Path:
        """The folder that is this unit (deleted on regeneration, holds the marker)."""

    def video_names(self) -> list[str]:
        return [self.name]

    @abstractmethod
    def image_stamps_ns(self, video: str, n_frames: int, fps: float,
                        rng: np.random.Generator) -> np.ndarray:
        """(n_frames,) strictly increasing int64 stamps, already rounded to what the files hold."""

    @abstractmethod
    def write_frame(self, video: str, index: int, stamp_ns: int, image: np.ndarray,
                    depth_m: np.ndarray | None, exposure_ms: float) -> None:
        """Write one image (RGB or grey uint8) and, where the layout has it, its depth."""

    @abstractmethod
    def finish(self, videos: list[Video]) -> None:
        """Write index files, calibration and ground truth."""


def jittered_stamps_ns(start_ns: int, n: int, fps: float, jitter_s: float, quantum_ns: int,
                       rng: np.random.Generator) -> np.ndarray:
    """Nominal-rate stamps with uniform jitter, rounded to ``quantum_ns`` (what the files print)."""
    period_ns = 1e9 / fps
    if jitter_s * 1e9 >= 0.4 * period_ns:
        raise ValueError("jitter must stay well below the frame period")
    offsets = np.arange(n) * period_ns + rng.uniform(-jitter_s, jitter_s, n) * 1e9
    offsets[0] = 0.0
    stamps = start_ns + np.round(offsets / quantum_ns).astype(np.int64) * quantum_ns
    if np.any(np.diff(stamps) <= 0):
        raise ValueError("stamps must increase")
    return stamps


def us_stamp_text(stamp_ns: int) -> str:
    """'1305031229.528748' from integer nanoseconds that are whole microseconds (TUM, ETH3D)."""
    if stamp_ns % 1000:
        raise ValueError(f"{stamp_ns} ns is not a whole microsecond")
    return f"{stamp_ns // 10**9}.{(stamp_ns % 10**9) // 1000:06d}"


def us_stamps_s(stamps_ns: np.ndarray) -> np.ndarray:
    """Seconds as the float a parser reads from :func:`us_stamp_text` (correctly rounded)."""
    return (np.asarray(stamps_ns, np.int64) // 1000) / 1e6


def write_png(path: Path, image: np.ndarray) -> None:
    """8-bit grey or RGB (converted to OpenCV's BGR here), or 16-bit depth."""
    path.parent.mkdir(parents=True, exist_ok=True)
    data = image[..., ::-1] if image.ndim == 3 else image
    if not cv2.imwrite(str(path), np.ascontiguousarray(data), PNG_PARAMS):
        raise OSError(f"could not write {path}")


def depth_png(depth_m: np.ndarray, factor: float = TUM_DEPTH_FACTOR) -> np.ndarray:
    """uint16 depth image; 0 = invalid (sky, or beyond the 13.1 m the format can hold)."""
    scaled = np.round(depth_m * factor)
    return np.where((scaled > 0) & (scaled <= 65535), scaled, 0).astype(np.uint16)


def write_frame_with_sidecar_depth(image_path: Path, image: np.ndarray, depth_m: np.ndarray | None) -> None:
    """The image, and for layouts without native depth its GT depth as a sidecar
    (``datasets.base.sidecar_depth_path``: uint16 metres * 256, 0 = invalid), so depth
    priors (the ORACLE) work on every synthetic sequence."""
    write_png(image_path, image)
    if depth_m is not None:
        write_png(sidecar_depth_path(image_path), depth_png(depth_m, SIDECAR_DEPTH_SCALE))


def write_text(path: Path, text: str) -> None:
    """Atomic (temporary file + rename): parallel units may write the same shared file."""
    atomic_write_text(path, text)


def prepend_lines(path: Path, lines: list[str]) -> None:
    """Add comment lines on top of a file written by romeo_harness.core.formats (native headers are longer)."""
    write_text(path, "".join(line + "\n" for line in lines) + path.read_text(encoding="utf-8"))


def fmt(value: float) -> str:
    """Shortest text that parses back to the same float (calibration values)."""
    return repr(float(value))
