"""Metric3D (v1/v2) monocular metric depth: not available from an installable library.

The paper's ablation "DPT -> Metric3D" and its DROID-Metric3D baseline use Metric3D
(Yin et al. 2023; Hu et al. 2024). Its model code (ConvNeXt or DINOv2 encoders with
the RAFT-style iterative depth-normal decoder, built on mmcv/mmengine configs) is
published only as a source repository loaded through torch.hub, which downloads code
and weights; no wheel on PyPI ships it, and transformers 5.23.0 has no Metric3D model.
So this slot refuses with :class:`MethodUnavailable` and says what it would take.
"""

from __future__ import annotations

import numpy as np

from romeo_harness.methods.base import MethodUnavailable
from romeo_harness.methods.priors.mono import MonoDepthConfig, MonoDepthModel
from romeo_harness.methods.priors.weights import weights_root


class Metric3D(MonoDepthModel):
    """Always refuses: construction raises MethodUnavailable saying what it would take."""

    name = "metric3d"
    is_oracle = False

    def __init__(self, config: MonoDepthConfig, environment: str, device: str = "cpu") -> None:
        where = config.weights or str(weights_root() / "metric3d_v2_vit_small")
        raise MethodUnavailable(
            "Metric3D cannot be built here: its architecture (DINOv2/ConvNeXt encoder plus "
            "the RAFT-style depth-normal decoder, with its canonical-camera focal-length "
            "transform) ships only in the Metric3D source repository via torch.hub, not in "
            "any installable library (transformers has no Metric3D model). To use it, vendor "
            "the model code from that repository into the project, with its mmcv/mmengine "
            f"dependencies, and put its weights (e.g. metric_depth_vit_small_800k.pth) at {where}; "
            "otherwise use prior model dpt_hybrid, depth_anything_v2 or oracle"
        )

    def predict(self, image: np.ndarray, frame_index: int,
                gt_depth_m: np.ndarray | None = None) -> np.ndarray:
        raise MethodUnavailable("Metric3D is not available (see Metric3D.__init__)")
