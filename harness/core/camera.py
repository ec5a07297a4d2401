"""Pinhole camera with optional OpenCV distortion, and the image-space transforms of it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romeo_harness.core.errors import HarnessError


class CameraError(HarnessError):
    """Invalid intrinsics or image transform."""


@dataclass(frozen=True)
class Camera:
    """Intrinsics of the images a method receives.

    Attributes:
        width, height: image size in pixels.
        K: (3, 3) float64 pinhole matrix in pixels.
        dist: OpenCV distortion (k1, k2, p1, p2[, k3]); None = already undistorted.
    """

    width: int
    height: int
    K: np.ndarray
    dist: np.ndarray | None = None

    def __post_init__(self) -> None:
        K = np.asarray(self.K, dtype=np.float64)
        if K.shape != (3, 3) or not np.isfinite(K).all() or K[0, 0] <= 0 or K[1, 1] <= 0:
            raise CameraError(f"K must be a finite (3, 3) pinhole matrix with fx, fy > 0, got {K}")
        if self.width <= 0 or self.height <= 0:
            raise CameraError(f"image size must be positive, got {self.width}x{self.height}")
        object.__setattr__(self, "K", K)
        if self.dist is not None:
            object.__setattr__(self, "dist", np.asarray(self.dist, dtype=np.float64))

    @staticmethod
    def from_params(width: int, height: int, fx: float, fy: float, cx: float, cy: float,
                    dist: np.ndarray | None = None) -> "Camera":
        K = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
        return Camera(int(width), int(height), K, dist)

    @property
    def fx(self) -> float:
        return float(self.K[0, 0])

    @property
    def fy(self) -> float:
        return float(self.K[1, 1])

    @property
    def cx(self) -> float:
        return float(self.K[0, 2])

    @property
    def cy(self) -> float:
        return float(self.K[1, 2])

    def resized(self, width: int, height: int) -> "Camera":
        """Intrinsics after resizing the image to width x height (pixel-centre convention)."""
        sx, sy = width / self.width, height / self.height
        K = self.K.copy()
        K[0, 0] *= sx
        K[1, 1] *= sy
        K[0, 2] = (K[0, 2] + 0.5) * sx - 0.5
        K[1, 2] = (K[1, 2] + 0.5) * sy - 0.5
        return Camera(width, height, K, self.dist)

    def cropped(self, left: int, top: int, width: int, height: int) -> "Camera":
        """Intrinsics after cropping a width x height window whose corner is (left, top)."""
        if left < 0 or top < 0 or left + width > self.width or top + height > self.height:
            raise CameraError(
                f"crop {width}x{height}+{left}+{top} outside image {self.width}x{self.height}"
            )
        K = self.K.copy()
        K[0, 2] -= left
        K[1, 2] -= top
        return Camera(width, height, K, self.dist)
