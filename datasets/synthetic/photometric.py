"""Sensor model: auto-exposure drift, vignetting, optics blur, shot + read noise, 8-bit output.

Real sequences violate brightness constancy through exposure changes and vignetting and
carry signal-dependent noise; a VO front end tuned on clean renders would not transfer.
Everything is seeded: the same radiance, gain and generator give the same bytes.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import cv2
import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.datasets.synthetic.motion import Sinusoids

# ITU-R BT.601 luma, the weights OpenCV's RGB2GRAY uses.
LUMA = np.array([0.299, 0.587, 0.114], np.float32)


@dataclass(frozen=True)
class SensorConfig:
    """Camera response of one pseudo-benchmark (all optional in the suite YAML).

    Attributes:
        grey: write single-channel images (EuRoC, 4Seasons).
        exposure_ms: mean exposure time; motion blur integrates over it.
        exposure_sway: peak relative change of exposure (auto-exposure), e.g. 0.2 = +-20 %.
        exposure_freq_hz: frequency band of the exposure changes.
        brightness: overall gain applied to the radiance.
        blur_subframes: renders averaged over the exposure (odd; 1 = no motion blur).
        vignetting: relative brightness loss at the image corners.
        optics_blur_px: Gaussian sigma of the lens point-spread function (0 = none).
        shot_noise: variance of the Poisson-like noise per unit signal (signal in [0, 1]).
        read_noise: standard deviation of the Gaussian read noise (in [0, 1] units).
    """

    grey: bool = False
    exposure_ms: float = 5.0
    exposure_sway: float = 0.15
    exposure_freq_hz: tuple[float, float] = (0.05, 0.3)
    brightness: float = 1.0
    blur_subframes: int = 1
    vignetting: float = 0.2
    optics_blur_px: float = 0.5
    shot_noise: float = 4e-4
    read_noise: float = 1.5 / 255

    def __post_init__(self) -> None:
        if self.blur_subframes < 1 or self.blur_subframes % 2 == 0:
            raise ValueError(f"blur_subframes must be odd and >= 1, got {self.blur_subframes}")
        object.__setattr__(self, "exposure_freq_hz", tuple(self.exposure_freq_hz))

    @classmethod
    def from_dict(cls, values: dict) -> "SensorConfig":
        known = {f.name for f in fields(cls)}
        unknown = set(values) - known
        if unknown:
            raise ValueError(f"unknown sensor keys {sorted(unknown)}; known: {sorted(known)}")
        return cls(**values)

    @staticmethod
    def clean() -> "SensorConfig":
        """No exposure change, vignetting, blur or noise: for photometric tests."""
        return SensorConfig(exposure_sway=0.0, vignetting=0.0, optics_blur_px=0.0, shot_noise=0.0,
                            read_noise=0.0)


@dataclass(frozen=True)
class Exposure:
    """Auto-exposure over time: exposure_ms(t) = mean * exp(sway(t))."""

    mean_ms: float
    sway: Sinusoids

    @staticmethod
    def draw(rng: np.random.Generator, conf: SensorConfig) -> "Exposure":
        sway = Sinusoids.draw(rng, [np.log1p(conf.exposure_sway)], conf.exposure_freq_hz)
        return Exposure(conf.exposure_ms, sway)

    def exposure_ms(self, t_s: np.ndarray) -> np.ndarray:
        return self.mean_ms * np.exp(self.sway.value(np.atleast_1d(t_s))[:, 0])

    def relative_gain(self, t_s: float) -> float:
        return float(np.exp(self.sway.value(np.array([t_s]))[0, 0]))


def subframe_offsets_s(conf: SensorConfig, exposure_ms: float) -> np.ndarray:
    """Times of the averaged renders relative to the frame stamp, centred on it."""
    if conf.blur_subframes == 1:
        return np.zeros(1)
    return (np.linspace(-0.5, 0.5, conf.blur_subframes)) * exposure_ms * 1e-3


def vignette(camera: Camera, strength: float) -> np.ndarray:
    """(H, W) float32 gain: 1 at the principal point, 1 - strength at the farthest corner."""
    u = np.arange(camera.width) - camera.cx
    v = np.arange(camera.height) - camera.cy
    r2 = u[None, :] ** 2 + v[:, None] ** 2
    return (1.0 - strength * r2 / r2.max()).astype(np.float32)


def develop(radiance: np.ndarray, gain: float, conf: SensorConfig, vignetting_gain: np.ndarray,
            rng: np.random.Generator) -> np.ndarray:
    """Turn linear radiance into the 8-bit image a camera would write.

    Args:
        radiance: (H, W, 3) float32 in [0, 1].
        gain: exposure gain of this frame (brightness x relative exposure).
        conf: sensor settings.
        vignetting_gain: (H, W) from :func:`vignette`.
        rng: generator for this frame's noise.

    Returns:
        (H, W, 3) uint8 RGB, or (H, W) uint8 when ``conf.grey``.
    """
    signal = radiance * np.float32(gain) * vignetting_gain[..., None]
    if conf.optics_blur_px > 0:
        signal = cv2.GaussianBlur(signal, (0, 0), conf.optics_blur_px,
                                  borderType=cv2.BORDER_REFLECT)
    if conf.grey:
        signal = signal @ LUMA
    if conf.shot_noise > 0 or conf.read_noise > 0:
        sigma = np.sqrt(conf.shot_noise * np.clip(signal, 0.0, None) + conf.read_noise**2)
        signal = signal + sigma * rng.standard_normal(signal.shape, dtype=np.float32)
    return np.round(np.clip(signal, 0.0, 1.0) * 255.0).astype(np.uint8)
