"""The Sequence interface every dataset adapter returns, and the adapter base class."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from harness.camera import Camera
from harness.errors import HarnessError
from harness.trajectory import Trajectory


class DatasetError(HarnessError):
    """A dataset download is missing or malformed; the message names the file."""


class DatasetNotFound(DatasetError):
    """The root or sequence folder does not exist."""


@dataclass(frozen=True)
class Frame:
    """One image as a method receives it (after the adapter's undistort/resize/crop)."""

    index: int  # 0-based position in the (strided) sequence
    timestamp_s: float
    image: np.ndarray  # (H, W, 3) uint8 RGB
    camera: Camera
    depth_m: np.ndarray | None = None  # (H, W) float32 metres, 0 = invalid; GT where available


@dataclass(frozen=True)
class Sequence:
    """A recording: cheap to build, images read lazily and re-iterable.

    ``load_frame(i)`` reads and preprocesses frame i; iteration calls it in order, so a
    sequence can be iterated any number of times and never holds all images in memory.
    """

    dataset: str  # registry key, e.g. "kitti"
    name: str  # e.g. "00", as given on the command line
    camera: Camera  # intrinsics after preprocessing
    timestamps_s: np.ndarray  # (N,) float64, strictly increasing
    gt: Trajectory | None  # world_from_cam of the camera that took the images
    environment: Literal["indoor", "outdoor"]
    gt_is_metric: bool = True
    has_depth: bool = False
    load_frame: Callable[[int], Frame] = field(default=None, repr=False)  # type: ignore[assignment]
    frame_paths: tuple[Path, ...] = ()

    def __len__(self) -> int:
        return int(self.timestamps_s.shape[0])

    def __iter__(self) -> Iterator[Frame]:
        for i in range(len(self)):
            yield self.load_frame(i)


class DatasetAdapter(ABC):
    """Reads one benchmark's native download layout.

    Subclasses set ``name`` (the registry key) and ``environment``; they do every
    calibration, unit and colour-order conversion once, here at the boundary.
    """

    name: str = ""
    version: int = 1  # bump when loading changes any number that comes out

    def __init__(self, root: Path | str, **options: object) -> None:
        self.root = Path(root)
        self.options = options

    @abstractmethod
    def sequence_names(self) -> list[str]:
        """Sequence folders present under the root (any folder in the native layout)."""

    @abstractmethod
    def load(self, name: str) -> Sequence:
        """Parse calibration and ground truth now; read images lazily."""
