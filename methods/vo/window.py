"""A read-only view of the engine's keyframe window, for code outside the engine.

Depth priors (RoMeO's gate and MVS) and the global BA need the window's keyframes, poses,
inverse depths and edges, but must not edit them behind the engine's back: a view holds
read-only numpy arrays (sharing memory with the engine's tensors, so building one copies
nothing) and changes go through the engine's own calls (``VOEngine.set_keyframe_depth``).

A view is a snapshot: the engine replaces its tensors after every BA iteration, so ask the
engine for a new view (``engine.window``) after it has run.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from romeo_harness.core.camera import Camera


def read_only(array) -> np.ndarray:
    """A non-writable numpy view of ``array`` (a numpy array or a CPU tensor); no copy."""
    view = np.asarray(array).view()
    view.flags.writeable = False
    return view


def window_pairs(n_keyframes: int, edge_radius: int) -> tuple[tuple[int, int], ...]:
    """Position pairs (a, b) into the window, both directions, 0 < |a - b| <= edge_radius."""
    return tuple((a, b) for a in range(n_keyframes) for b in range(n_keyframes)
                 if a != b and abs(a - b) <= edge_radius)


@dataclass(frozen=True)
class KeyframeView:
    """One keyframe as the engine holds it, read-only."""

    frame_index: int
    grey: np.ndarray  # (H, W) float32 working-resolution image in [0, 1]
    cam_from_world: np.ndarray  # (4, 4) float64
    inv_depth: np.ndarray  # (h, w) float64 on the depth grid
    keep: np.ndarray | None = None  # (h, w) bool: pixels flow and BA still use (None: all)

    def __post_init__(self) -> None:
        for name in ("grey", "cam_from_world", "inv_depth", "keep"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, read_only(value))


@dataclass(frozen=True)
class EdgeView:
    """The flow model's last measurement of edge i -> j, on i's depth grid, read-only."""

    target: np.ndarray  # (h, w, 2) grid coordinates in j where i's cells land
    confidence: np.ndarray  # (h, w) in [0, 1]

    def __post_init__(self) -> None:
        object.__setattr__(self, "target", read_only(self.target))
        object.__setattr__(self, "confidence", read_only(self.confidence))


@dataclass(frozen=True)
class WindowView:
    """The optimisation window: keyframes oldest first, their edges and the grid camera.

    Indexing and iteration go over the keyframes (``view[-1]`` is the newest); ``edges``
    is keyed by (frame index of i, frame index of j).
    """

    keyframes: tuple[KeyframeView, ...]
    grid_shape: tuple[int, int]  # (h, w) of the inverse-depth grid
    intrinsics: tuple[float, float, float, float]  # fx, fy, cx, cy on that grid
    working_camera: Camera  # the images' camera (cropped to multiples of the grid factor)
    edge_radius: int  # edges join keyframes at most this far apart in the window
    n_keyframes: int  # keyframes created so far, also those that left the window
    edges: Mapping[tuple[int, int], EdgeView] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "keyframes", tuple(self.keyframes))
        object.__setattr__(self, "edges", MappingProxyType(dict(self.edges)))

    def __len__(self) -> int:
        return len(self.keyframes)

    def __iter__(self) -> Iterator[KeyframeView]:
        return iter(self.keyframes)

    def __getitem__(self, index):
        return self.keyframes[index]

    @property
    def frame_indices(self) -> tuple[int, ...]:
        return tuple(kf.frame_index for kf in self.keyframes)

    def pairs(self) -> tuple[tuple[int, int], ...]:
        """The window's edges as position pairs (a, b), as the engine optimises them."""
        return window_pairs(len(self.keyframes), self.edge_radius)

    def poses(self) -> np.ndarray:
        """(N, 4, 4) cam_from_world of the keyframes (a new, writable array)."""
        return np.stack([kf.cam_from_world for kf in self.keyframes])

    def inv_depths(self) -> np.ndarray:
        """(N, h, w) inverse depths of the keyframes (a new, writable array)."""
        return np.stack([kf.inv_depth for kf in self.keyframes])
