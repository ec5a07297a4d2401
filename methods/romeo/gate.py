"""RoMeO's adaptive gate C_i (the paper's Eq. 2): regularise a keyframe's depth towards its
prior only when the prior is consistent with the images.

eta(i) is the confidence-weighted mean squared intensity difference between keyframe i and
its neighbours j in the window, with i's pixels carried into j by the pose-depth
reprojection of Eq. 1. After the initial graph (the first 12 keyframes, gate off) is
optimised, eta of the latest keyframe with its BA depth is eta_init. Every later keyframe
gets eta' from its *initial monocular* depth and the poses after the first BA iteration,
and C_i = 1 iff eta' < alpha * eta_init (alpha 1.75 outdoor, 1.5 indoor).

The engine works on grey images, so "colour" here is grey intensity in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import torch

from romeo_harness.methods.vo import WindowView
from romeo_harness.methods.vo.projective import reproject


def grid_image(grey: np.ndarray, grid_shape: tuple[int, int]) -> np.ndarray:
    """The image at the depth grid's resolution (area average), where Eq. 2's pixels p_i live."""
    return cv2.resize(grey, (grid_shape[1], grid_shape[0]), interpolation=cv2.INTER_AREA)


GATE_RESOLUTIONS = ("grid", "full")
BRIGHTNESS_MODELS = ("none", "affine")


def photometric_error(window: WindowView, position: int,
                      inv_depth: np.ndarray | torch.Tensor | None = None,
                      resolution: str = "grid", brightness: str = "none") -> float:
    """eta for window keyframe ``position`` over its outgoing edges (NaN if none overlap).

    ``grid`` (the default, as the paper's p_i and d_i live on the 1/8 grid): the images are
    area-averaged to the grid, so eta measures gross misregistration (a wrong depth scale
    moves pixels by whole grid cells) rather than sub-pixel texture alignment. ``full``:
    the working-resolution images, with the grid's inverse depth upsampled bilinearly.
    Pixels are weighted by the flow confidence of the edge's last measurement (1 for an
    edge not yet measured). ``brightness="affine"`` first fits gain and offset per edge
    (weighted least squares of i's intensities on the warped j's), so an exposure change
    between the two images is not counted as misregistration.

    Args:
        window: the engine's read-only window (``engine.window``).
        inv_depth: (h, w) inverse depth to evaluate instead of the keyframe's current one.
        resolution: ``grid`` or ``full``.
        brightness: ``none`` or ``affine``.
    """
    if resolution not in GATE_RESOLUTIONS:
        raise ValueError(f"gate resolution must be one of {GATE_RESOLUTIONS}, got {resolution!r}")
    if brightness not in BRIGHTNESS_MODELS:
        raise ValueError(f"gate brightness model must be one of {BRIGHTNESS_MODELS}, got {brightness!r}")
    pairs = [(a, b) for a, b in window.pairs() if a == position]
    if not pairs:
        return float("nan")
    poses = torch.from_numpy(window.poses())
    rho = torch.from_numpy(window.inv_depths())
    if inv_depth is not None:
        rho[position] = torch.as_tensor(inv_depth, dtype=torch.float64)
    if resolution == "grid":
        h, w = window.grid_shape
        intrinsics = torch.tensor(window.intrinsics, dtype=torch.float64)

        def image(kf):
            return grid_image(kf.grey, window.grid_shape)
    else:
        h, w = window[position].grey.shape
        cam = window.working_camera
        intrinsics = torch.tensor((cam.fx, cam.fy, cam.cx, cam.cy), dtype=torch.float64)
        rho = torch.from_numpy(np.stack([cv2.resize(r, (w, h), interpolation=cv2.INTER_LINEAR)
                                         for r in rho.numpy()]))

        def image(kf):
            return kf.grey
    source = window[position]
    source_image = image(source)
    ii = torch.tensor([a for a, _ in pairs])
    jj = torch.tensor([b for _, b in pairs])
    rep = reproject(poses, rho, intrinsics, ii, jj)
    total, weight_sum = 0.0, 0.0
    for e, (_, b) in enumerate(pairs):
        coords = rep.coords[e].reshape(h, w, 2).numpy().astype(np.float32)
        inside = (rep.valid[e].reshape(h, w).numpy() & (coords[..., 0] >= 0) & (coords[..., 0] <= w - 1)
                  & (coords[..., 1] >= 0) & (coords[..., 1] <= h - 1))
        warped = cv2.remap(image(window[b]), coords[..., 0], coords[..., 1],
                           cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        edge = window.edges.get((source.frame_index, window[b].frame_index))
        confidence = np.ones((h, w)) if edge is None else edge_confidence(edge.confidence, (h, w))
        weight = confidence * inside
        if brightness == "affine":
            warped = _affine_fit(warped, source_image, weight)
        total += float((weight * (source_image - warped) ** 2).sum())
        weight_sum += float(weight.sum())
    return total / weight_sum if weight_sum > 0 else float("nan")


def _affine_fit(warped: np.ndarray, source: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """gain * warped + offset, fitted to ``source`` by weighted least squares."""
    total = float(weight.sum())
    if total <= 0:
        return warped
    mean_w, mean_s = float((weight * warped).sum()) / total, float((weight * source).sum()) / total
    var = float((weight * (warped - mean_w) ** 2).sum()) / total
    if var < 1e-12:
        return warped - mean_w + mean_s
    gain = float((weight * (warped - mean_w) * (source - mean_s)).sum()) / total / var
    return gain * (warped - mean_w) + mean_s


def edge_confidence(confidence: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The grid's flow confidence at ``shape`` (each cell's value over its pixels)."""
    if confidence.shape == shape:
        return confidence
    return cv2.resize(np.asarray(confidence, np.float32), (shape[1], shape[0]),
                      interpolation=cv2.INTER_NEAREST)


@dataclass
class AdaptiveGate:
    """State of Eq. 2 over a sequence: eta_init once the initial graph is done, then a
    decision per keyframe."""

    alpha: float
    warmup_keyframes: int = 12
    eta_init: float | None = None

    @property
    def active(self) -> bool:
        return self.eta_init is not None

    def set_initial(self, eta_init: float) -> None:
        if not np.isfinite(eta_init) or eta_init <= 0:
            return  # no overlap yet: keep waiting, regularisation stays off
        self.eta_init = float(eta_init)

    def decide(self, eta_prime: float, reference: float | None = None) -> bool:
        """C_i for a new keyframe whose prior gives photometric error ``eta_prime``,
        against ``reference`` (default: eta_init); False while either is unknown."""
        reference = self.eta_init if reference is None else reference
        if reference is None or not np.isfinite(reference) or not np.isfinite(eta_prime):
            return False
        return eta_prime < self.alpha * reference
