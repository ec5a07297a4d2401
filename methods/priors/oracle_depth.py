"""ORACLE monocular depth: ground-truth depth plus a controlled, realistic noise model.

It reads ground truth, so a run with it bounds what a depth prior can do and is never
a result about a depth model; every result it produces must carry the ORACLE tag
(``is_oracle``). The error model and its named profiles: :mod:`methods.priors.noise`.
"""

from __future__ import annotations

import numpy as np

from romeo_harness.methods.base import MethodError
from romeo_harness.methods.priors.mono import MonoDepthConfig, MonoDepthModel, check_rgb
from romeo_harness.methods.priors.noise import noisy_depth


class OracleDepth(MonoDepthModel):
    """ORACLE (uses ground truth): GT depth degraded by ``config.resolved_noise()``.

    Deterministic: frame k's prediction depends only on (``config.seed``, k) and the GT
    map, never on the order of calls.
    """

    name = "oracle"
    is_oracle = True

    def __init__(self, config: MonoDepthConfig | None = None, environment: str = "unknown",
                 device: str = "cpu") -> None:
        config = config or MonoDepthConfig(model="oracle")
        self.config = config
        self.noise = config.resolved_noise()
        self.environment = environment

    def predict(self, image: np.ndarray, frame_index: int,
                gt_depth_m: np.ndarray | None = None) -> np.ndarray:
        if gt_depth_m is None:
            raise MethodError(
                f"ORACLE mono depth (prior model 'oracle'), frame {frame_index}: needs the "
                "frame's ground-truth depth (gt_depth_m) and got None; use a dataset with GT "
                "depth (synthetic, TUM-RGBD, ETH3D) or a learned model (dpt_hybrid, "
                "depth_anything_v2)"
            )
        gt = np.asarray(gt_depth_m)
        if image is not None and np.asarray(image).size:
            check_rgb(image, "ORACLE mono depth")
            if gt.shape != np.asarray(image).shape[:2]:
                raise MethodError(
                    f"ORACLE mono depth, frame {frame_index}: GT depth shape {gt.shape} does "
                    f"not match the image's {np.asarray(image).shape[:2]}"
                )
        return noisy_depth(gt, self.noise, self.config.seed, frame_index)
