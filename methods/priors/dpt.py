"""DPT-Hybrid monocular depth (MiDaS disparity) with RoMeO's metric conversion.

The paper initialises depth with DPT-Hybrid (Ranftl et al., ICCV 2021) and turns its
affine-invariant disparity into metres with fixed constants per environment:
``depth = 1 / (scale * disparity + shift)``; indoor scale 0.000305, shift 0.1378;
outdoor scale 0.00006016, shift 0.00579 (:data:`methods.priors.mono.DPT_CONVERSION`).
Depth is therefore at most ``1 / shift`` (7.3 m indoor, 173 m outdoor).

The architecture is transformers' ``DPTForDepthEstimation`` with the DPT-Hybrid config
(ViT-B/16 on a BiT-R50 stem); weights load from a local path (transformers layout, as
in the ``Intel/dpt-hybrid-midas`` checkpoint; see :mod:`methods.priors.weights`).

Preprocessing follows that checkpoint: RGB in [0, 1], bicubic resize to the config's
square ``image_size`` (384; transformers' DPT reshapes tokens to a square grid, so the
input is square), normalised with mean 0.5 and std 0.5. The disparity is resized back
to the input size bilinearly (no overshoot below zero) before the conversion.
"""

from __future__ import annotations

import logging
from typing import Any

import cv2
import numpy as np

from romeo_harness.methods.base import MethodError
from romeo_harness.methods.priors.mono import (
    DPT_CONVERSION,
    MonoDepthConfig,
    MonoDepthModel,
    check_environment,
    check_rgb,
    finite_depth,
)
from romeo_harness.methods.priors.weights import (
    import_transformers,
    load_transformers_model,
    resolve_weights,
)

logger = logging.getLogger(__name__)

DEFAULT_WEIGHTS = "dpt_hybrid_midas"  # folder under the weights root
WEIGHTS_SOURCE = (
    "the transformers-format Intel/dpt-hybrid-midas checkpoint, converted from MiDaS' "
    "dpt_hybrid-midas-501f0c75.pt"
)
# Parameter prefixes of the original MiDaS/DPT release (timm ViT + 'scratch' decoder).
MIDAS_PREFIXES = ("pretrained.", "scratch.")


def dpt_hybrid_config() -> Any:
    """The published DPT-Hybrid architecture as a transformers ``DPTConfig``."""
    transformers = import_transformers("DPT-Hybrid")
    return transformers.DPTConfig(
        is_hybrid=True,  # BiT-R50 stem: depths (3, 4, 9), 'same' padding (its defaults)
        neck_hidden_sizes=(256, 512, 768, 768),
        reassemble_factors=(1, 1, 1, 0.5),
        backbone_featmap_shape=(1, 1024, 24, 24),
        image_size=384,
    )


def _square_size(image_size: Any) -> int:
    if isinstance(image_size, (list, tuple)):
        if len(set(image_size)) != 1:
            raise MethodError(
                f"DPT: expected a square image_size in the model config, got {image_size}"
            )
        return int(image_size[0])
    return int(image_size)


class DptHybrid(MonoDepthModel):
    """DPT-Hybrid disparity turned into metres with the paper's per-environment constants."""

    name = "dpt_hybrid"
    is_oracle = False

    def __init__(self, config: MonoDepthConfig, environment: str, device: str = "cpu") -> None:
        check_environment(environment, "DPT-Hybrid")
        self.config = config
        self.environment = environment
        if config.dpt_scale is not None:
            self.scale, self.shift = float(config.dpt_scale), float(config.dpt_shift)
        else:
            self.scale, self.shift = DPT_CONVERSION[environment]
        self.device = device
        path = resolve_weights(config.weights, DEFAULT_WEIGHTS, "DPT-Hybrid", WEIGHTS_SOURCE)
        self.weights_path = path
        self.model = load_transformers_model(
            path, "DPTForDepthEstimation", dpt_hybrid_config, "DPT-Hybrid", MIDAS_PREFIXES, device
        )
        if not self.model.config.is_hybrid:
            logger.warning("%s is not DPT-Hybrid; the conversion constants are DPT-Hybrid's", path)
        self.input_size = _square_size(self.model.config.image_size)
        if config.input_size is not None and config.input_size != self.input_size:
            raise MethodError(
                f"{path}: DPT runs at its config's square image_size {self.input_size}; "
                f"input_size={config.input_size} is not supported (leave it unset)"
            )

    def preprocess(self, image: np.ndarray) -> np.ndarray:
        """(H, W, 3) uint8 RGB -> (1, 3, S, S) float32 network input."""
        rgb = check_rgb(image, "DPT-Hybrid").astype(np.float32) / 255.0
        size = self.input_size
        resized = cv2.resize(rgb, (size, size), interpolation=cv2.INTER_CUBIC)
        normalised = (resized - 0.5) / 0.5
        return np.ascontiguousarray(normalised.transpose(2, 0, 1)[None])

    def disparity(self, image: np.ndarray) -> np.ndarray:
        """(H, W) float32 raw network output (relative disparity, >= 0) at the image size."""
        import torch

        h, w = np.asarray(image).shape[:2]
        pixels = torch.from_numpy(self.preprocess(image)).to(self.device)
        with torch.inference_mode():
            out = self.model(pixel_values=pixels).predicted_depth  # (1, S, S)
        disp = out[0].float().cpu().numpy()
        disp = cv2.resize(disp, (w, h), interpolation=cv2.INTER_LINEAR)
        return np.maximum(disp, 0.0).astype(np.float32)

    def predict(self, image: np.ndarray, frame_index: int,
                gt_depth_m: np.ndarray | None = None) -> np.ndarray:
        disp = self.disparity(image).astype(np.float64)
        depth = 1.0 / (self.scale * disp + self.shift)  # the paper's conversion
        return finite_depth(depth, self.config, f"DPT-Hybrid ({self.weights_path})")
