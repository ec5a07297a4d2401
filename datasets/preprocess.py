"""Undistort -> resize -> crop: one pipeline for images, depth maps and the camera.

Every adapter hands its native camera and options here, so the intrinsics a method gets
always describe the pixels it gets. Geometry conventions:

- undistortion uses ``cv2.initUndistortRectifyMap`` + ``cv2.remap`` (bilinear for images,
  nearest for depth, so no depth is invented across edges); the new pinhole matrix is the
  original K unless ``new_intrinsics`` is given (DROID/DPVO call ``cv2.undistort(img, K,
  dist)``, i.e. new K = K);
- resizing uses ``cv2.resize`` (bilinear, DROID's default; nearest for depth) and
  ``Camera.resized``, whose pixel-centre convention is the one ``cv2.resize`` samples with;
- cropping removes whole pixels per side and shifts the principal point (``Camera.cropped``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.config import ConfigError


@dataclass(frozen=True)
class Preprocess:
    """A fixed undistort/resize/crop for one sequence; ``camera`` is the output camera.

    Attributes:
        native: camera of the stored images (``dist`` None = already undistorted).
        undistort: remap to a pinhole camera when ``native.dist`` is non-zero.
        new_K: (3, 3) pinhole matrix after undistortion; None = ``native.K``.
        resize_wh: (W, H) after undistortion, or None.
        crop_ltrb: pixels removed at the left, top, right, bottom after resizing.
    """

    native: Camera
    undistort: bool = True
    new_K: np.ndarray | None = None
    resize_wh: tuple[int, int] | None = None
    crop_ltrb: tuple[int, int, int, int] = (0, 0, 0, 0)

    @staticmethod
    def from_options(native: Camera, options: object) -> "Preprocess":
        """Build from a ``DatasetOptions`` (fields undistort, new_intrinsics, resize, crop)."""
        new_K = None
        if getattr(options, "new_intrinsics", None) is not None:
            fx, fy, cx, cy = options.new_intrinsics
            new_K = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
        prep = Preprocess(
            native,
            undistort=bool(getattr(options, "undistort", True)),
            new_K=new_K,
            resize_wh=getattr(options, "resize", None),
            crop_ltrb=tuple(getattr(options, "crop", (0, 0, 0, 0))),
        )
        prep.camera  # noqa: B018 - validate the crop against the image size now
        return prep

    @property
    def remaps(self) -> bool:
        """Whether undistortion actually moves pixels (distortion present and enabled)."""
        dist = self.native.dist
        return self.undistort and dist is not None and bool(np.any(dist != 0))

    @cached_property
    def undistorted_camera(self) -> Camera:
        native = self.native
        if not self.undistort:
            return native
        K = native.K if self.new_K is None else self.new_K
        return Camera(native.width, native.height, K, None)

    @cached_property
    def camera(self) -> Camera:
        camera = self.undistorted_camera
        if self.resize_wh is not None:
            camera = camera.resized(*self.resize_wh)
        left, top, right, bottom = self.crop_ltrb
        width, height = camera.width - left - right, camera.height - top - bottom
        if width < 1 or height < 1:
            raise ConfigError(
                f"crop {list(self.crop_ltrb)} (left, top, right, bottom) leaves no pixels of a "
                f"{camera.width}x{camera.height} image"
            )
        if any(self.crop_ltrb):
            camera = camera.cropped(left, top, width, height)
        return camera

    @cached_property
    def _maps(self) -> tuple[np.ndarray, np.ndarray]:
        native = self.native
        return cv2.initUndistortRectifyMap(
            native.K, native.dist, None, self.undistorted_camera.K,
            (native.width, native.height), cv2.CV_32FC1,
        )

    def image(self, image: np.ndarray) -> np.ndarray:
        """(H, W[, C]) uint8 as stored -> as the method receives it."""
        return self._apply(image, cv2.INTER_LINEAR, cv2.INTER_LINEAR)

    def depth(self, depth_m: np.ndarray) -> np.ndarray:
        """(H, W) float32 metres; nearest-neighbour everywhere so edges stay sharp. The
        resize takes the source pixel nearest to each output pixel's centre, as the image's
        does (``INTER_NEAREST`` takes the one at floor(x / scale), about half a source pixel
        off: at teddy's 640 -> 352 columns, 0.9 source px)."""
        return self._apply(depth_m, cv2.INTER_NEAREST, cv2.INTER_NEAREST_EXACT).astype(np.float32, copy=False)

    def _apply(self, array: np.ndarray, remap_interpolation: int, resize_interpolation: int) -> np.ndarray:
        if self.remaps:
            map_x, map_y = self._maps
            array = cv2.remap(array, map_x, map_y, remap_interpolation, borderMode=cv2.BORDER_CONSTANT)
        if self.resize_wh is not None and tuple(self.resize_wh) != (array.shape[1], array.shape[0]):
            array = cv2.resize(array, tuple(self.resize_wh), interpolation=resize_interpolation)
        left, top, right, bottom = self.crop_ltrb
        if any(self.crop_ltrb):
            array = array[top: array.shape[0] - bottom, left: array.shape[1] - right]
        return np.ascontiguousarray(array)
