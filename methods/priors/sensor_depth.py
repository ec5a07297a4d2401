"""``sensor`` monocular prior: the dataset's own depth images (an RGB-D sensor), unchanged.

On datasets that ship depth with their images (TUM-RGBD's Kinect, ETH3D's depth maps and
layouts like them) the depth image is a real measurement with real noise: holes, edge
artefacts, quantisation, a range limit. It is privileged input (no monocular camera has
it), not an oracle: nothing is derived from the ground truth poses or through a noise
model. Results say so with ``[SENSOR DEPTH]`` in tables. The ORACLE prior
(:mod:`methods.priors.oracle_depth`) on the same data is that depth through a synthetic
noise model, and keeps its ORACLE label.

The depth reaches the method as the adapter delivers it (``Frame.depth_m``): registered to
the colour camera and put through the same undistortion, resizing and crop as the image,
so that pixel (u, v) of both is one ray. Invalid pixels stay 0; RoMeO's guidance pools
only valid pixels and gives the depth term zero weight on grid cells with none
(:func:`methods.romeo.guidance.pool_valid`). A keyframe with no depth image at all (the
sensor's stream dropped the frame) has no depth term, once the sequence has brought depth
before (:class:`methods.romeo.guidance.RomeoDepth`); here it is an error.
"""

from __future__ import annotations

import numpy as np

from romeo_harness.methods.base import MethodError
from romeo_harness.methods.priors.mono import MonoDepthConfig, MonoDepthModel


class SensorDepth(MonoDepthModel):
    """The frame's sensor depth map as the prior; 0 (or non-finite) marks invalid pixels."""

    name = "sensor"
    is_oracle = False
    masks_invalid = True  # returns 0 where the sensor measured nothing

    def __init__(self, config: MonoDepthConfig | None = None, environment: str = "unknown",
                 device: str = "cpu") -> None:
        self.config = config or MonoDepthConfig(model="sensor")
        self.environment = environment

    def predict(self, image: np.ndarray, frame_index: int,
                gt_depth_m: np.ndarray | None = None) -> np.ndarray:
        if gt_depth_m is None:
            raise MethodError(
                f"sensor depth prior (mono.model 'sensor'), frame {frame_index}: the dataset "
                "delivers no depth image for this frame; use a dataset that ships depth "
                "(TUM-RGBD, ETH3D) or a learned model (dpt_hybrid, depth_anything_v2)")
        depth = np.asarray(gt_depth_m, dtype=np.float32)
        if image is not None and np.asarray(image).size and depth.shape != np.asarray(image).shape[:2]:
            raise MethodError(f"sensor depth prior, frame {frame_index}: depth shape {depth.shape} "
                              f"does not match the image's {np.asarray(image).shape[:2]}")
        valid = np.isfinite(depth) & (depth > 0)
        if not valid.any():
            raise MethodError(f"sensor depth prior, frame {frame_index}: the depth image has no valid pixel")
        return np.where(valid, depth, 0.0).astype(np.float32)
