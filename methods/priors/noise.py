"""Noise model that turns ground-truth depth into a realistic monocular prediction (ORACLE).

The ORACLE mono-depth prior (:mod:`methods.priors.oracle_depth`) reads ground-truth depth
and degrades it with the error modes of learned monocular metric depth models, so that
experiments can dial the prior's quality (the paper's robustness claims are about prior
noise). Applied in this order to a GT depth map ``d`` (metres, <= 0 or non-finite =
no ground truth):

1. **Blur at depth discontinuities.** Networks regress smooth maps, so at occlusion
   boundaries they return depths between foreground and background ("flying pixels").
   Pixels within ``edge_blur_px`` of a jump in log depth larger than ``edge_threshold``
   take a Gaussian-smoothed depth (normalised over valid pixels).
2. **Wrong depth where GT is missing.** Sky, windows and sensor holes get a plausible,
   finite, wrong depth: ``invalid_far_factor`` (drawn per frame) times the frame's 99th
   percentile of valid depth, so they read as "far background" like a network's output.
3. **Wrong regions.** About ``blob_rate`` random elliptic blobs per frame (Poisson;
   reflections, glass, texture illusions) whose depth is multiplied by a factor
   ``exp(+-U(log lo, log hi))`` from ``blob_factor``; their borders are feathered.
4. **Range compression** ``d_med (d / d_med) ** depth_exponent`` about the frame's
   median valid depth: exponents below 1 pull near and far depths towards the median,
   as scale-ambiguous models do on unfamiliar scenes; the median itself is unchanged.
5. **Low-frequency warp**: ``exp(field)`` with a smooth random field (bicubic
   interpolation of a coarse Gaussian grid, ``warp_cells`` cells on the short side),
   zero mean and standard deviation ``warp_sigma`` in log depth: the slowly varying
   scale errors of global-context models (tilted floors, bent walls).
6. **Per-pixel multiplicative noise** ``exp(n)``: Gaussian ``n`` with standard deviation
   ``pixel_sigma``, spatially correlated over ``pixel_corr_px`` (networks output no
   white noise; 0 gives i.i.d. pixels).
7. **Global scale and shift**: ``scale_bias`` times a per-frame log-normal scale
   (``frame_scale_sigma``: scale jitter from frame to frame), then an inverse-depth
   offset ``inv_shift_per_m`` (the error of a wrong shift in a disparity-to-depth
   conversion such as DPT's ``1 / (scale * disparity + shift)``, which bends far
   depths most) and a depth offset ``shift_m``.
8. Clipped to ``[min_depth_m, max_depth_m]``: the output is finite and positive.

Severity (:func:`corrupted_noise`): for the prior-corruption sweeps, one corruption kind
at a time (``jitter``: per-frame scale, ``blobs``: wrong-depth regions, ``edges``: bleeding
at discontinuities, ``warp``: low-frequency warp, ``scale``: global scale bias) is dialled
from 0 (the ``good`` profile) to 1 (beyond ``bad`` for that kind) on top of ``good``.

All randomness comes from ``np.random.default_rng([seed, frame_index])``, so the same
(seed, frame) gives the same map bit for bit, independent of call order.

Named profiles (:data:`NOISE_PROFILES`, :func:`noise_profile`):

- ``default`` (= ``NoiseConfig()``): a DPT-Hybrid-class model with a fixed metric
  conversion, aiming at AbsRel ~ 0.1 and delta1 ~ 0.9 on valid pixels. For calibration:
  DPT-Hybrid *fine-tuned* on the target dataset reaches AbsRel 0.110 / delta1 0.904 on
  NYUv2 and AbsRel 0.062 / delta1 0.959 on KITTI (Ranftl et al., "Vision Transformers
  for Dense Prediction", ICCV 2021, Tables 4-5). Zero-shot use with one fixed
  scale/shift per environment, as in RoMeO, is no better than that, so the default sits
  at the NYUv2 level. A log-normal error with std 0.135 alone would give AbsRel 0.108
  and delta1 0.90; the default spreads about that much over its terms: frame scale
  0.05, warp 0.09, pixel 0.06 (0.12 together), range exponent 0.9, a 3 px boundary band
  and one wrong blob (factor 1.3-2) per frame. On rendered rooms this measures AbsRel
  0.10, delta1 0.93, median ratio 1.0; ``tests/methods_vo/test_mono_priors.py`` keeps
  AbsRel in [0.07, 0.14] and delta1 in [0.85, 0.97].
- ``biased``: the default with ``scale_bias = 1.5``: a 1.5x global metric-scale error
  (a model used with the wrong environment's constants, or on an unfamiliar camera);
  median ratio 1.5, AbsRel ~ 0.5.
- ``good``: a strong, in-domain model: AbsRel ~ 0.025 (frame scale 0.01, warp 0.02,
  pixel 0.02, 1 px boundary band, no blobs, no range compression).
- ``bad``: a model far out of its domain: AbsRel ~ 0.3, delta1 ~ 0.4 (scale 0.8, frame
  scale 0.1, a 0.02 1/m inverse-depth shift, range exponent 0.8, warp 0.25 over 3
  cells, pixel 0.1, 5 px boundary band, three blobs per frame with factors 1.5-3);
  median ratio ~ 0.77 on rooms 2-3 m deep (scale and shift together).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import cv2
import numpy as np

from romeo_harness.methods.base import MethodError


class PriorConfigError(MethodError, ValueError):
    """A prior's config value is out of range (a ValueError too, so config loading
    reports it with the key's path)."""


@dataclass(frozen=True)
class NoiseConfig:
    """Error model of the ORACLE mono-depth prior; defaults = the ``default`` profile.

    Magnitudes in log depth are standard deviations (0.1 ~ 10 % relative error).
    """

    scale_bias: float = 1.0  # global multiplicative scale error (median of pred / gt)
    frame_scale_sigma: float = 0.05  # per-frame log-scale jitter
    shift_m: float = 0.0  # additive depth offset (metres)
    inv_shift_per_m: float = 0.0  # additive inverse-depth offset (1 / metres)
    depth_exponent: float = 0.9  # range compression about the median (1 = none)
    warp_sigma: float = 0.09  # low-frequency log-depth field, standard deviation
    warp_cells: int = 4  # coarse cells along the short image side (field smoothness)
    pixel_sigma: float = 0.06  # per-pixel log-depth noise, standard deviation
    pixel_corr_px: float = 1.5  # its correlation length (Gaussian sigma, px); 0 = i.i.d.
    edge_blur_px: float = 3.0  # half-width of the smoothed band at discontinuities; 0 = off
    edge_threshold: float = 0.15  # |log d_a - log d_b| between neighbours that is a jump
    blob_rate: float = 1.0  # mean number of wrong-depth blobs per frame (Poisson)
    blob_radius: tuple[float, float] = (0.05, 0.15)  # blob radius range, fraction of short side
    blob_factor: tuple[float, float] = (1.3, 2.0)  # |depth factor| range inside a blob
    invalid_far_factor: tuple[float, float] = (1.5, 3.0)  # no-GT pixels: x 99th pct depth
    min_depth_m: float = 0.05  # output floor
    max_depth_m: float = 1000.0  # output ceiling

    def __post_init__(self) -> None:
        positive = ("scale_bias", "min_depth_m", "max_depth_m", "depth_exponent")
        for name in positive:
            if not getattr(self, name) > 0:
                raise PriorConfigError(
                    f"NoiseConfig.{name} must be > 0, got {getattr(self, name)}"
                )
        non_negative = ("frame_scale_sigma", "warp_sigma", "pixel_sigma", "pixel_corr_px",
                        "edge_blur_px", "edge_threshold", "blob_rate")
        for name in non_negative:
            if not getattr(self, name) >= 0:
                raise PriorConfigError(
                    f"NoiseConfig.{name} must be >= 0, got {getattr(self, name)}"
                )
        if self.warp_cells < 1:
            raise PriorConfigError(f"NoiseConfig.warp_cells must be >= 1, got {self.warp_cells}")
        if self.min_depth_m >= self.max_depth_m:
            raise PriorConfigError(
                f"NoiseConfig: min_depth_m ({self.min_depth_m}) must be below max_depth_m "
                f"({self.max_depth_m})"
            )
        for name, low in (("blob_radius", 0.0), ("blob_factor", 1.0), ("invalid_far_factor", 0.0)):
            lo, hi = getattr(self, name)
            if not (low < lo <= hi):
                raise PriorConfigError(
                    f"NoiseConfig.{name} must be (lo, hi) with {low} < lo <= hi, got {(lo, hi)}"
                )


_DEFAULT = NoiseConfig()

NOISE_PROFILES: dict[str, NoiseConfig] = {
    "default": _DEFAULT,
    "biased": dataclasses.replace(_DEFAULT, scale_bias=1.5),
    "good": NoiseConfig(
        frame_scale_sigma=0.01, depth_exponent=1.0, warp_sigma=0.02, pixel_sigma=0.02,
        pixel_corr_px=1.0, edge_blur_px=1.0, blob_rate=0.0,
    ),
    "bad": NoiseConfig(
        scale_bias=0.8, frame_scale_sigma=0.1, inv_shift_per_m=0.02, depth_exponent=0.8,
        warp_sigma=0.25, warp_cells=3, pixel_sigma=0.1, pixel_corr_px=2.0, edge_blur_px=5.0,
        blob_rate=3.0, blob_radius=(0.08, 0.25), blob_factor=(1.5, 3.0),
    ),
}


# ----------------------------------------------------------------------------- severity

# One corruption kind at a time on top of ``good``: severity 0 is ``good`` itself, 1 lies
# beyond ``bad`` for that kind (each field's value at 1 is given beside ``bad``'s). The
# kind's fields move linearly from ``good``'s value to the value at 1; nothing else changes.
CORRUPTION_AT_ONE: dict[str, dict[str, float]] = {
    "jitter": {"frame_scale_sigma": 0.4},  # per-frame log-scale; bad 0.1
    "blobs": {"blob_rate": 6.0},  # wrong blobs per frame (larger and wronger than bad's); bad 3
    "edges": {"edge_blur_px": 12.0},  # bleeding band half-width (px); bad 5
    "warp": {"warp_sigma": 0.4},  # smooth log-depth field over 3 cells; bad 0.25
    "scale": {"scale_bias": 2.0},  # global scale; bad 0.8, biased 1.5
}
_FIXED_WITH_KIND: dict[str, dict[str, object]] = {
    "blobs": {"blob_radius": (0.1, 0.3), "blob_factor": (2.0, 4.0)},  # bad: (0.08, 0.25), (1.5, 3)
    "warp": {"warp_cells": 3},  # bad's coarse field
}
CORRUPTION_KINDS: tuple[str, ...] = tuple(CORRUPTION_AT_ONE)


def corrupted_noise(kind: str, severity: float) -> NoiseConfig:
    """``good`` with one corruption kind dialled to ``severity`` in [0, 1] (0 = ``good``).

    Raises:
        PriorConfigError: unknown kind (the message lists them) or severity outside [0, 1].
    """
    if kind not in CORRUPTION_AT_ONE:
        raise PriorConfigError(
            f"unknown corruption kind {kind!r}; known: {', '.join(CORRUPTION_KINDS)}"
        )
    if not 0.0 <= float(severity) <= 1.0:
        raise PriorConfigError(f"corruption severity must be in [0, 1], got {severity}")
    good = NOISE_PROFILES["good"]
    values: dict[str, object] = {}
    for name, at_one in CORRUPTION_AT_ONE[kind].items():
        at_zero = float(getattr(good, name))
        values[name] = at_zero + float(severity) * (at_one - at_zero)
    if severity > 0:
        values.update(_FIXED_WITH_KIND.get(kind, {}))
    return dataclasses.replace(good, **values)


def noise_profile(name: str) -> NoiseConfig:
    """The named profile (``default``, ``biased``, ``good``, ``bad``).

    Raises:
        PriorConfigError: unknown name (the message lists the known ones).
    """
    if name not in NOISE_PROFILES:
        raise PriorConfigError(
            f"unknown noise profile {name!r}; known: {', '.join(sorted(NOISE_PROFILES))}"
        )
    return NOISE_PROFILES[name]


# ----------------------------------------------------------------------------- fields


def _smooth_field(rng: np.random.Generator, shape: tuple[int, int], cells: int) -> np.ndarray:
    """(H, W) zero-mean, unit-std smooth field: a bicubic-upsampled coarse Gaussian grid."""
    h, w = shape
    short = min(h, w)
    rows = max(1, round(cells * h / short)) + 3  # +3: bicubic support beyond the borders
    cols = max(1, round(cells * w / short)) + 3
    coarse = rng.normal(size=(rows, cols)).astype(np.float32)
    # Sample the interior of the coarse grid so the border cells do not look different.
    ys = 1.0 + (np.arange(h, dtype=np.float32) + 0.5) / h * (rows - 3) - 0.5
    xs = 1.0 + (np.arange(w, dtype=np.float32) + 0.5) / w * (cols - 3) - 0.5
    map_x, map_y = np.meshgrid(xs, ys)
    field = cv2.remap(coarse, map_x, map_y, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
    return _standardised(field)


def _standardised(field: np.ndarray) -> np.ndarray:
    std = float(field.std())
    return (field - field.mean()) / std if std > 1e-12 else np.zeros_like(field)


def _correlated_noise(rng: np.random.Generator, shape: tuple[int, int],
                      corr_px: float) -> np.ndarray:
    white = rng.normal(size=shape).astype(np.float32)
    if corr_px <= 0:
        return white
    return _standardised(cv2.GaussianBlur(white, (0, 0), corr_px))


def _masked_blur(depth: np.ndarray, valid: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur of ``depth`` over valid pixels only (normalised convolution)."""
    weight = cv2.GaussianBlur(valid.astype(np.float32), (0, 0), sigma)
    blurred = cv2.GaussianBlur(np.where(valid, depth, 0.0).astype(np.float32), (0, 0), sigma)
    return np.where(weight > 1e-6, blurred / np.maximum(weight, 1e-6), depth)


def _discontinuity_band(log_d: np.ndarray, valid: np.ndarray, threshold: float,
                        radius_px: float) -> np.ndarray:
    """(H, W) bool: pixels within ``radius_px`` of a jump in log depth above threshold."""
    jump = np.zeros(log_d.shape, bool)
    dx = np.abs(np.diff(log_d, axis=1)) > threshold
    dx &= valid[:, 1:] & valid[:, :-1]
    dy = np.abs(np.diff(log_d, axis=0)) > threshold
    dy &= valid[1:, :] & valid[:-1, :]
    jump[:, 1:] |= dx
    jump[:, :-1] |= dx
    jump[1:, :] |= dy
    jump[:-1, :] |= dy
    size = 2 * int(np.ceil(radius_px)) + 1
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    return cv2.dilate(jump.astype(np.uint8), kernel).astype(bool)


def _blob_mask(rng: np.random.Generator, shape: tuple[int, int],
               radius: tuple[float, float]) -> np.ndarray:
    """(H, W) float32 in [0, 1]: one feathered random ellipse."""
    h, w = shape
    short = min(h, w)
    centre = (float(rng.uniform(0, w - 1)), float(rng.uniform(0, h - 1)))
    r = float(rng.uniform(*radius)) * short
    aspect = float(rng.uniform(0.5, 1.0))
    angle = float(rng.uniform(0.0, 180.0))
    mask = np.zeros(shape, np.float32)
    axes = (max(1, round(r)), max(1, round(r * aspect)))
    cv2.ellipse(mask, (round(centre[0]), round(centre[1])), axes, angle, 0, 360, 1.0, -1)
    return cv2.GaussianBlur(mask, (0, 0), max(1.0, 0.15 * r))


# ----------------------------------------------------------------------------- model


def noisy_depth(gt_depth_m: np.ndarray, config: NoiseConfig, seed: int,
                frame_index: int) -> np.ndarray:
    """Apply the noise model (module docstring, steps 1-8) to one GT depth map.

    Args:
        gt_depth_m: (H, W) float ground-truth z-depth in metres; <= 0 or non-finite
            where unknown (sky, holes).
        config: the error model.
        seed, frame_index: the random stream is ``default_rng([seed, frame_index])``.

    Returns:
        (H, W) float32 depth in metres, finite, in [min_depth_m, max_depth_m].

    Raises:
        MethodError: the map is not 2-D, or has no valid pixel at all.
    """
    gt = np.asarray(gt_depth_m, dtype=np.float64)
    if gt.ndim != 2 or min(gt.shape) < 2:
        raise MethodError(f"ground-truth depth must be an (H, W) map, got shape {gt.shape}")
    valid = np.isfinite(gt) & (gt > 0)
    if not valid.any():
        raise MethodError(
            f"frame {frame_index}: ground-truth depth has no valid pixel (all <= 0 or "
            "non-finite); the ORACLE mono-depth prior needs GT depth"
        )
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, int(frame_index) & 0xFFFFFFFF])
    shape = gt.shape
    depth = np.where(valid, gt, 0.0)

    # 1. smooth transitions across occlusion boundaries
    if config.edge_blur_px > 0:
        log_d = np.log(np.where(valid, depth, 1.0))
        band = _discontinuity_band(log_d, valid, config.edge_threshold, config.edge_blur_px)
        smooth = _masked_blur(depth, valid, max(0.5, config.edge_blur_px / 2))
        depth = np.where(band & valid, smooth, depth)

    # 2. no ground truth: far, finite, wrong
    far = float(np.percentile(gt[valid], 99)) * float(rng.uniform(*config.invalid_far_factor))
    depth = np.where(valid, depth, far)

    # 3. wrong regions
    for _ in range(int(rng.poisson(config.blob_rate))):
        mask = _blob_mask(rng, shape, config.blob_radius)
        magnitude = rng.uniform(np.log(config.blob_factor[0]), np.log(config.blob_factor[1]))
        sign = -1.0 if rng.random() < 0.5 else 1.0  # nearer or farther than the truth
        depth = depth * np.exp(sign * magnitude * mask)

    log_depth = np.log(np.maximum(depth, 1e-6))
    # 4. range compression about the median of the valid pixels
    log_median = float(np.median(log_depth[valid]))
    log_depth = log_median + config.depth_exponent * (log_depth - log_median)
    # 5. low-frequency warp
    if config.warp_sigma > 0:
        log_depth += config.warp_sigma * _smooth_field(rng, shape, config.warp_cells)
    # 6. per-pixel noise
    if config.pixel_sigma > 0:
        log_depth += config.pixel_sigma * _correlated_noise(rng, shape, config.pixel_corr_px)
    # 7. global scale and shifts
    log_depth += np.log(config.scale_bias) + config.frame_scale_sigma * float(rng.normal())
    depth = np.exp(log_depth)
    if config.inv_shift_per_m != 0:
        inv = np.maximum(1.0 / depth + config.inv_shift_per_m, 1.0 / config.max_depth_m)
        depth = 1.0 / inv
    depth = depth + config.shift_m
    # 8. finite and positive
    return np.clip(depth, config.min_depth_m, config.max_depth_m).astype(np.float32)
