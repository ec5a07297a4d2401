"""The engine's depth-prior hooks: how keyframe depths are initialised and regularised.

A ``DepthSource`` decides a new keyframe's initial inverse depth, which depth targets the
BA is pulled towards, and is called after every BA iteration and after every keyframe's
optimisation (RoMeO decides its gate there, and may replace the newest keyframe's depth
with an MVS depth). The hooks see the engine only as :class:`WindowAccess`: a read-only
view of the window, and one call that changes a keyframe's depth. DROID-VO's source is
:class:`ConstantDepth`.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import torch

from romeo_harness.methods.vo.ba import DepthPrior
from romeo_harness.methods.vo.window import WindowView


class WindowAccess(Protocol):
    """What a depth source may do with the engine (``VOEngine`` provides it)."""

    @property
    def window(self) -> WindowView:
        """The current window, read-only."""

    def set_keyframe_depth(self, frame_index: int, depth_m: np.ndarray,
                           keep: np.ndarray | None = None) -> None:
        """Replace a window keyframe's depth (metres on the grid) and optionally the mask
        of pixels the flow and BA still use."""


class DepthSource(Protocol):
    """How keyframe depths are initialised and regularised (RoMeO plugs in here)."""

    # The last BA iteration of a keyframe at which after_iteration may act: the engine
    # ends a keyframe's rounds early (converged) only after it. A source without the
    # attribute gets every round.
    last_hook_iteration: int

    def initial_inv_depth(self, frame_index: int, image: np.ndarray, grid_shape: tuple[int, int],
                          previous: np.ndarray | None) -> np.ndarray:
        """(h, w) inverse depth of a new keyframe; ``previous`` is the last keyframe's
        inverse depth carried into this keyframe's view at its tracked pose (NaN where no
        point lands), None for the first keyframe."""

    def prior(self, keyframe_indices: list[int], confidence: torch.Tensor) -> DepthPrior | None:
        """Targets and weights for the window's keyframes; ``confidence`` (N, h, w) is each
        keyframe's mean flow confidence over its outgoing edges (the paper's Sigma)."""

    def after_iteration(self, engine: WindowAccess, iteration: int) -> bool:
        """Called after BA iteration ``iteration`` (1-based) of the newest keyframe; True
        when the source changed keyframe depths, so the next round re-measures its edges."""

    def after_keyframe(self, engine: WindowAccess) -> None:
        """Called once the newest keyframe's optimisation is complete."""


class ConstantDepth:
    """DROID-VO's initialisation without a prior: a constant inverse depth for the first
    keyframe; later ones take the previous keyframe's depths carried into their view,
    holes filled with the median (a constant depth for every new keyframe would start
    each one far from its scene, where the classical flow cannot recover)."""

    last_hook_iteration = 0  # its hooks never act

    def __init__(self, init_inv_depth: float) -> None:
        self.init_inv_depth = init_inv_depth

    def initial_inv_depth(self, frame_index, image, grid_shape, previous):
        if previous is None or not np.isfinite(previous).any():
            return np.full(grid_shape, self.init_inv_depth, dtype=np.float64)
        return np.where(np.isfinite(previous), previous, float(np.nanmedian(previous)))

    def prior(self, keyframe_indices, confidence):
        return None

    def after_iteration(self, engine, iteration):
        return False

    def after_keyframe(self, engine):
        return None
