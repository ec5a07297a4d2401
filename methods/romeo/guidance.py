"""RoMeO's depth guidance as the engine's ``DepthSource``: what the engine asks of depth.

- Initialisation: a new keyframe's inverse depth is the monocular metric prior pooled to
  the 1/8 grid (instead of DROID's constant), which is what gives the poses metric scale.
- Eq. 1: the prior term C_i * lambda * w_i * ||d_i - d*_i||^2, with d* the mono prior (or
  the MVS depth once it replaced it) and w_i the keyframe's mean flow confidence;
  ``prior_noise: disparity`` scales each cell's weight by (1 m / d*)^4, the inverse
  variance of a sensor that measures disparity (:func:`disparity_noise_weight`).
- Eq. 2: the adaptive gate C_i (:mod:`methods.romeo.gate`); ``regularization`` "always" or
  "never" are the paper's ablations. "oracle" is a diagnostic, ORACLE: after the same
  warm-up, C_i = 1 iff the prior's AbsRel against the ground-truth depth is at most
  ``oracle_abs_rel``, the gate a perfect detector would be (it needs GT depth).
- Eq. 3: after BA iteration 8 of a keyframe, if the last three keyframes move enough at
  the right angle (:mod:`methods.romeo.mvs_trigger`), an MVS depth from them replaces the
  keyframe's depth and d*, and its 20 % least confident pixels are dropped from later flow
  and BA.

State is kept only for keyframes still in the engine's window (bounded memory). The hooks
read the window through ``engine.window`` (read-only) and replace a depth only through
``engine.set_keyframe_depth``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import torch

from romeo_harness.methods.romeo.gate import (
    BRIGHTNESS_MODELS,
    GATE_RESOLUTIONS,
    AdaptiveGate,
    photometric_error,
)
from romeo_harness.methods.romeo.mvs_trigger import mvs_condition
from romeo_harness.methods.vo import (
    ConstantDepth,
    DepthPrior,
    KeyframeView,
    WindowAccess,
    WindowView,
)
from romeo_harness.methods.vo.flow import grid_centre_taps

REGULARIZATION_MODES = ("adaptive", "always", "never", "oracle")
PRIOR_SAMPLINGS = ("block", "centre")
PRIOR_NOISE_MODELS = ("uniform", "disparity")
GATE_REFERENCES = ("initial", "keyframe")


@dataclass(frozen=True)
class GuidanceConfig:
    """The paper's hyperparameters (design.md, "RoMeO, as the paper describes it")."""

    regularization: str = "adaptive"  # adaptive (Eq. 2) | always | never (ablations) | oracle
    oracle_abs_rel: float = 0.15  # regularization oracle: a prior above this AbsRel is off
    lam: float = 0.05  # lambda of Eq. 1
    gate_warmup_keyframes: int = 12  # C_i = 0 while the initial graph is built
    alpha_outdoor: float = 1.75
    alpha_indoor: float = 1.5
    # How eta is measured and what eta' is compared with. The paper: the 1/8 grid and
    # eta_init of the initial graph. "keyframe": the same keyframe's eta with its BA depth
    # after the first iteration (a reference that shares the keyframe's scene content).
    gate_resolution: str = "grid"  # grid | full
    gate_reference: str = "initial"  # initial | keyframe
    gate_brightness: str = "none"  # none | affine: gain and offset fitted per edge first
    # Also log eta' and eta for both resolutions and both references per keyframe (the
    # prior-corruption sweeps score every rule on one run); costs 3 more eta per keyframe.
    gate_diagnostics: bool = False
    # Where the prior is read on the 1/8 grid: "block" (the mean inverse depth of each 8x8
    # block) or "centre" (bilinear at the cell's centre, where the flow is read: valid
    # pixels only). A learned prior is smooth and the two agree; a depth sensor's image is
    # sharp, and a block straddling a depth edge averages two surfaces (fr3/teddy at
    # 320x240, always regularised, uniform noise: Sim(3) scale 1.012 with blocks, 1.009 at
    # centres; ATE/RTE 1.45 and 1.30 in make table-real).
    prior_sampling: str = "block"
    # The prior's noise model, which sets how the depth term weights each cell. "uniform":
    # lam everywhere, the paper's Eq. 1 (one noise level in metres for every depth).
    # "disparity": a sensor that measures disparity (structured light, stereo) has a
    # constant noise in inverse depth, so its depth noise grows as depth squared (the
    # Kinect: Khoshelham & Elberink 2012) and the term's inverse variance weight falls as
    # depth^-4: lam (1 m / d*)^4, lam being the weight of a cell 1 m away.
    prior_noise: str = "uniform"
    use_mvs: bool = True
    mvs_after_iteration: int = 8  # Eq. 3 is checked after this BA iteration of a keyframe
    mvs_min_translation_m: float = 0.1
    mvs_angle_deg: tuple[float, float] = (10.0, 30.0)
    mvs_drop_fraction: float = 0.2  # lowest MVS confidence dropped from flow and BA
    mvs_depth_margin: float = 2.0  # hypotheses span the keyframe's inverse depths x/÷ this

    def __post_init__(self) -> None:
        choices = {"regularization": REGULARIZATION_MODES, "gate_resolution": GATE_RESOLUTIONS,
                   "prior_sampling": PRIOR_SAMPLINGS, "prior_noise": PRIOR_NOISE_MODELS,
                   "gate_brightness": BRIGHTNESS_MODELS, "gate_reference": GATE_REFERENCES}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"guidance.{name} must be one of {allowed}, got {getattr(self, name)!r}")


class MonoDepth(Protocol):
    name: str

    def predict(self, image: np.ndarray, frame_index: int, gt_depth_m: np.ndarray | None) -> np.ndarray: ...


class MultiViewStereo(Protocol):
    name: str

    def estimate(self, ref_image, src_images, ref_cam_from_world, src_cam_from_world, intrinsics,
                 inv_depth_range, out_shape) -> tuple[np.ndarray, np.ndarray]: ...


def pool_inverse_depth(depth_m: np.ndarray, factor: int, grid_shape: tuple[int, int]) -> np.ndarray:
    """Mean inverse depth of each factor x factor cell; cells without a valid depth take
    the median of the others (a depth model always answers, but an oracle may not)."""
    h, w = grid_shape
    inv, valid = _inverse_where_valid(np.asarray(depth_m, np.float64)[: h * factor, : w * factor])
    cells = inv.reshape(h, factor, w, factor).sum((1, 3))
    counts = valid.reshape(h, factor, w, factor).sum((1, 3))
    return _median_filled(np.where(counts > 0, cells / np.maximum(counts, 1), np.nan))


def _inverse_where_valid(depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(1 / depth, 0 where invalid) and the valid mask (finite, positive)."""
    valid = np.isfinite(depth) & (depth > 0)
    return np.where(valid, 1.0 / np.where(valid, depth, 1.0), 0.0), valid


def _median_filled(rho: np.ndarray) -> np.ndarray:
    """Grid inverse depths with NaN (cells without a valid pixel) set to the others' median."""
    if np.isnan(rho).all():
        raise ValueError("the depth prior has no valid pixel")
    return np.where(np.isnan(rho), np.nanmedian(rho), rho)


def pool_valid(depth_m: np.ndarray, factor: int, grid_shape: tuple[int, int]) -> np.ndarray:
    """(h, w) bool: grid cells holding at least one valid depth pixel (a sensor's holes
    leave cells without any; their depth term gets zero weight, not the median's guess)."""
    h, w = grid_shape
    depth = np.asarray(depth_m, np.float64)[: h * factor, : w * factor]
    valid = np.isfinite(depth) & (depth > 0)
    return valid.reshape(h, factor, w, factor).any(axis=(1, 3))


def sample_inverse_depth_at_centres(depth_m: np.ndarray, factor: int,
                                    grid_shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(inverse depth, valid) of each grid cell read bilinearly at its centre, factor
    (u + 0.5) - 0.5, from the valid pixels among the four around it (their weights
    renormalised); a cell with none of the four valid is invalid and takes the median of
    the others, as :func:`pool_inverse_depth` fills its empty cells."""
    h, w = grid_shape
    depth = np.asarray(depth_m, np.float64)[: h * factor, : w * factor]
    (rows, wy), (cols, wx) = grid_centre_taps(h * factor, factor), grid_centre_taps(w * factor, factor)
    taps = depth[rows.reshape(-1)][:, cols.reshape(-1)].reshape(h, 2, w, 2)
    weights = wy[:, :, None, None] * wx[None, None, :, :]
    inverse, valid = _inverse_where_valid(taps)
    total = (weights * valid).sum((1, 3))
    cells = total > 0
    rho = np.where(cells, (weights * inverse).sum((1, 3)) / np.maximum(total, 1e-12), np.nan)
    return _median_filled(rho), cells


def disparity_noise_weight(depth_m: torch.Tensor) -> torch.Tensor:
    """(1 m / depth)^4: a disparity sensor's inverse variance in depth, relative to 1 m
    (noise sigma_rho constant in inverse depth is sigma_rho depth^2 in depth)."""
    return depth_m.clamp(min=1e-6) ** -4


def prior_abs_rel(depth_m: np.ndarray, gt_depth_m: np.ndarray | None) -> float:
    """Mean |d - d_gt| / d_gt over the pixels with ground truth (NaN without any)."""
    if gt_depth_m is None:
        return float("nan")
    gt = np.asarray(gt_depth_m, np.float64)
    valid = np.isfinite(gt) & (gt > 0)
    if not valid.any():
        return float("nan")
    return float(np.mean(np.abs(np.asarray(depth_m, np.float64)[valid] - gt[valid]) / gt[valid]))


@dataclass
class _KeyframeGuidance:
    mono_inv_depth: torch.Tensor  # (h, w) the prior at initialisation
    target_depth: torch.Tensor  # (h, w) d*: mono, or MVS once it replaced it
    gate: bool = False
    eta_prime: float = float("nan")
    mvs: bool = False
    gt_depth_m: np.ndarray | None = None  # for an ORACLE MVS only (working resolution)
    prior_abs_rel: float = float("nan")  # the prior's AbsRel against GT depth, where known
    gate_terms: dict[str, float] = field(default_factory=dict)  # gate_diagnostics only
    valid: torch.Tensor | None = None  # (h, w) 1/0: cells the target has depth for (None: all)


@dataclass
class GuidanceLog:
    """Per-keyframe decisions, for diagnostics and the ablation tables.

    ``eta_prime`` is NaN where the gate did not decide (warm-up, or not the adaptive mode);
    ``prior_abs_rel`` is the mono prior's AbsRel against the frame's ground-truth depth
    (NaN without GT depth): the truth the prior-corruption sweeps score the gate against.
    """

    frames: list[int] = field(default_factory=list)
    gate: list[bool] = field(default_factory=list)
    eta_prime: list[float] = field(default_factory=list)
    mvs: list[bool] = field(default_factory=list)
    prior_abs_rel: list[float] = field(default_factory=list)
    eta_init: float = float("nan")
    alpha: float = float("nan")  # the gate's threshold factor for this sequence's environment
    # gate_diagnostics: name -> per-keyframe values (NaN where the gate did not decide)
    # and the initial references per resolution.
    gate_terms: dict[str, list[float]] = field(default_factory=dict)
    eta_init_by_resolution: dict[str, float] = field(default_factory=dict)

    def arrays(self) -> dict[str, np.ndarray]:
        terms = {f"guidance_{name}": np.asarray(values, np.float64)
                 for name, values in self.gate_terms.items()}
        terms |= {f"guidance_eta_init_{res}": np.asarray([value], np.float64)
                  for res, value in self.eta_init_by_resolution.items()}
        return terms | {
            "guidance_frames": np.asarray(self.frames, np.int64),
            "guidance_gate": np.asarray(self.gate, bool),
            "guidance_eta_prime": np.asarray(self.eta_prime, np.float64),
            "guidance_mvs": np.asarray(self.mvs, bool),
            "guidance_prior_abs_rel": np.asarray(self.prior_abs_rel, np.float64),
            "guidance_eta_init": np.asarray([self.eta_init], np.float64),
            "guidance_alpha": np.asarray([self.alpha], np.float64),
        }


_GATE_TERMS = tuple(f"eta_{kind}_{res}" for kind in ("prime", "ba", "final") for res in GATE_RESOLUTIONS)


class RomeoDepth:
    """The engine's DepthSource for RoMeO; call :meth:`set_frame` before each engine.track."""

    def __init__(self, mono: MonoDepth, config: GuidanceConfig, environment: str,
                 grid_factor: int, mvs: MultiViewStereo | None = None) -> None:
        self.mono, self.mvs, self.config = mono, mvs, config
        self.grid_factor = grid_factor
        alpha = config.alpha_outdoor if environment == "outdoor" else config.alpha_indoor
        self.gate = AdaptiveGate(alpha, config.gate_warmup_keyframes)
        self.keyframes: dict[int, _KeyframeGuidance] = {}
        self.log = GuidanceLog(alpha=alpha)
        self._frame: tuple[int, np.ndarray, np.ndarray | None] | None = None
        self._depth_seen = False  # a frame of this sequence has brought a depth image

    def set_frame(self, frame_index: int, image: np.ndarray, gt_depth_m: np.ndarray | None) -> None:
        """The frame the engine is about to track (the mono model runs only if it becomes
        a keyframe: non-keyframes never carry depth in this engine)."""
        self._frame = (frame_index, image, gt_depth_m)
        self._depth_seen |= gt_depth_m is not None

    # ------------------------------------------------------------ DepthSource

    @property
    def last_hook_iteration(self) -> int:
        """The gate is decided at iteration 1, the MVS check at ``mvs_after_iteration``."""
        return self.config.mvs_after_iteration if self.config.use_mvs and self.mvs is not None else 1

    def initial_inv_depth(self, frame_index, image, grid_shape, previous):
        if self._frame is None or self._frame[0] != frame_index:
            raise RuntimeError(f"RomeoDepth.set_frame was not called for frame {frame_index}")
        _, rgb, gt_depth = self._frame
        if self._measured_nothing(gt_depth):
            # A sensor's depth stream drops frames (TUM's is associated within 20 ms, and
            # fr3/teddy's frame 148 has no depth image that near): such a keyframe starts
            # as DROID-VO's do and has no depth term (no guidance state: no gate, no MVS).
            return ConstantDepth(1.0).initial_inv_depth(frame_index, rgb, grid_shape, previous)
        depth = self.mono.predict(rgb, frame_index, gt_depth)
        if self.config.prior_sampling == "centre":
            rho, cells = sample_inverse_depth_at_centres(depth, self.grid_factor, grid_shape)
        else:
            rho, cells = pool_inverse_depth(depth, self.grid_factor, grid_shape), None
        masked = getattr(self.mono, "masks_invalid", False)
        if masked and cells is None:
            cells = pool_valid(depth, self.grid_factor, grid_shape)
        rho_t = torch.as_tensor(rho, dtype=torch.float64)
        always = self.config.regularization == "always"
        h, w = grid_shape[0] * self.grid_factor, grid_shape[1] * self.grid_factor
        keep_gt = gt_depth is not None and self.mvs is not None and getattr(self.mvs, "is_oracle", False)
        self.keyframes[frame_index] = _KeyframeGuidance(
            rho_t, 1.0 / rho_t, gate=always, gt_depth_m=gt_depth[:h, :w] if keep_gt else None,
            prior_abs_rel=prior_abs_rel(depth, gt_depth),
            valid=torch.as_tensor(cells, dtype=torch.float64) if masked else None)
        return rho

    def _measured_nothing(self, gt_depth: np.ndarray | None) -> bool:
        """A sensor prior's keyframe without a valid depth pixel, in a sequence that has
        brought depth before (a sequence without any still gets the sensor's error)."""
        if not getattr(self.mono, "masks_invalid", False) or not self._depth_seen:
            return False
        return gt_depth is None or not (np.isfinite(gt_depth) & (gt_depth > 0)).any()

    def prior(self, keyframe_indices, confidence):
        self._forget(keyframe_indices)
        if self.config.regularization == "never":
            return None
        states = [self.keyframes.get(k) for k in keyframe_indices]
        gates = torch.tensor([s is not None and s.gate for s in states], dtype=torch.float64)
        if not gates.any():
            return None
        depth = torch.stack([s.target_depth if s is not None else torch.ones_like(confidence[0])
                             for s in states])
        weight = gates[:, None, None] * self.config.lam * confidence
        if self.config.prior_noise == "disparity":
            weight = weight * disparity_noise_weight(depth)
        for position, state in enumerate(states):
            if state is not None and state.valid is not None:
                weight[position] = weight[position] * state.valid
        return DepthPrior(depth=depth, weight=weight)

    def after_iteration(self, engine: WindowAccess, iteration: int) -> bool:
        window = engine.window
        newest = window[-1]
        state = self.keyframes.get(newest.frame_index)
        if state is None:
            return False
        if iteration == 1 and self.config.regularization == "adaptive" and self.gate.active:
            self._decide_gate(window, state)
        if (iteration == 1 and self.config.regularization == "oracle"
                and window.n_keyframes > self.config.gate_warmup_keyframes):
            state.gate = bool(state.prior_abs_rel <= self.config.oracle_abs_rel)  # NaN: off
        if (iteration == self.config.mvs_after_iteration and self.config.use_mvs
                and self.mvs is not None and len(window) >= 3
                and window.n_keyframes > self.config.gate_warmup_keyframes):
            return self._maybe_mvs(engine, state)
        return False

    def after_keyframe(self, engine: WindowAccess) -> None:
        window = engine.window
        newest = window[-1]
        state = self.keyframes.get(newest.frame_index)
        if (self.config.regularization == "adaptive" and not self.gate.active
                and window.n_keyframes >= self.config.gate_warmup_keyframes):
            initial = {res: self._eta(window, len(window) - 1, None, res) for res in self._resolutions}
            self.gate.set_initial(initial[self.config.gate_resolution])
            self.log.eta_init = self.gate.eta_init if self.gate.active else float("nan")
            if self.gate.active and self.config.gate_diagnostics:
                self.log.eta_init_by_resolution = dict(initial)
        if state is not None and self.config.gate_diagnostics and self.gate.active:
            for res in GATE_RESOLUTIONS:  # the keyframe's eta with its final BA depth
                state.gate_terms[f"eta_final_{res}"] = self._eta(window, len(window) - 1, None, res)
        if state is not None:
            self.log.frames.append(newest.frame_index)
            self.log.gate.append(state.gate)
            self.log.eta_prime.append(state.eta_prime)
            self.log.mvs.append(state.mvs)
            self.log.prior_abs_rel.append(state.prior_abs_rel)
            if self.config.gate_diagnostics:
                for name in _GATE_TERMS:
                    self.log.gate_terms.setdefault(name, []).append(state.gate_terms.get(name, float("nan")))

    @property
    def _resolutions(self) -> tuple[str, ...]:
        """Where eta is measured: the configured resolution, or both for the diagnostics."""
        return GATE_RESOLUTIONS if self.config.gate_diagnostics else (self.config.gate_resolution,)

    def _eta(self, window: WindowView, position: int, inv_depth, resolution: str) -> float:
        return photometric_error(window, position, inv_depth, resolution, self.config.gate_brightness)

    def _decide_gate(self, window: WindowView, state: _KeyframeGuidance) -> None:
        """C_i of the newest keyframe (Eq. 2) by the configured resolution and reference;
        with ``gate_diagnostics`` every term of every rule is kept beside it."""
        newest = len(window) - 1
        chosen = self.config.gate_resolution
        terms = {}
        for res in self._resolutions:
            terms[f"eta_prime_{res}"] = self._eta(window, newest, state.mono_inv_depth, res)
            if self.config.gate_diagnostics or self.config.gate_reference == "keyframe":
                terms[f"eta_ba_{res}"] = self._eta(window, newest, None, res)
        state.eta_prime = terms[f"eta_prime_{chosen}"]
        own = self.config.gate_reference == "keyframe"
        state.gate = self.gate.decide(state.eta_prime, terms[f"eta_ba_{chosen}"] if own else None)
        if self.config.gate_diagnostics:
            state.gate_terms = terms

    # ------------------------------------------------------------ MVS

    def _maybe_mvs(self, engine: WindowAccess, state: _KeyframeGuidance) -> bool:
        """Eq. 3 on the last three keyframes; if it holds and the MVS answers for most of
        the grid, the newest keyframe's depth and d* become the MVS depth (through the
        engine) and its least confident pixels leave flow and BA."""
        window = engine.window
        k2, k1, k = window[-3:]
        if not mvs_condition(k2.cam_from_world, k1.cam_from_world, k.cam_from_world,
                             self.config.mvs_min_translation_m, self.config.mvs_angle_deg):
            return False
        depth, confidence = self._mvs_depth(window, k, (k1, k2), state)
        valid = np.isfinite(depth) & (depth > 0)
        if valid.mean() < 0.5:
            return False  # the MVS found too little: keep the BA depth
        depth = np.where(valid, depth, np.median(depth[valid]))
        keep = np.asarray(confidence) > np.quantile(np.asarray(confidence), self.config.mvs_drop_fraction)
        engine.set_keyframe_depth(k.frame_index, depth, keep & valid)
        state.target_depth = torch.as_tensor(depth, dtype=torch.float64)
        state.valid = None  # the MVS depth covers the keyframe
        state.mvs = True
        return True

    def _mvs_depth(self, window: WindowView, ref: KeyframeView, sources: tuple[KeyframeView, ...],
                   state: _KeyframeGuidance) -> tuple[np.ndarray, np.ndarray]:
        """(h, w) float64 MVS depth of ``ref`` from ``sources`` and its confidence."""
        margin = self.config.mvs_depth_margin
        inv_range = (float(np.percentile(ref.inv_depth, 2)) / margin,
                     float(np.percentile(ref.inv_depth, 98)) * margin)
        cam = window.working_camera
        depth, confidence = self.mvs.estimate(
            ref.grey, [s.grey for s in sources], ref.cam_from_world,
            [s.cam_from_world for s in sources], (cam.fx, cam.fy, cam.cx, cam.cy), inv_range,
            window.grid_shape, frame_index=ref.frame_index, gt_depth_m=state.gt_depth_m)
        return np.asarray(depth, np.float64), confidence

    def _forget(self, keyframe_indices: list[Any]) -> None:
        if not keyframe_indices:
            return
        oldest = min(keyframe_indices)
        for index in [k for k in self.keyframes if k < oldest]:
            del self.keyframes[index]
