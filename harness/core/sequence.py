"""What a dataset adapter hands a method: a lazily read ``Sequence`` of ``Frame``s.

These types live in the core because every layer speaks them: adapters build them,
methods read them, the run layer's frame loop passes them on.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.trajectory import Trajectory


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
    notes: tuple[str, ...] = ()  # caveats a report should print (e.g. "SfM GT, approx. metric")

    def __len__(self) -> int:
        return int(self.timestamps_s.shape[0])

    def __iter__(self) -> Iterator[Frame]:
        for i in range(len(self)):
            yield self.load_frame(i)
