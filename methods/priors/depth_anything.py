"""Depth-Anything-V2, metric variant: monocular depth in metres from a local checkpoint.

The architecture is transformers' ``DepthAnythingForDepthEstimation`` (DINOv2 encoder,
DPT decoder). Only the *metric* checkpoints are accepted (``depth_estimation_type:
metric``; sigmoid output times ``max_depth``: 20 m for the indoor Hypersim model, 80 m
for the outdoor Virtual-KITTI model); the relative ones carry no metric scale.

Preprocessing as the model was trained: RGB in [0, 1], resized keeping the aspect ratio
so that both sides are at least ``input_size`` (518) and multiples of the 14 px patch,
bicubic, normalised with the ImageNet mean and std. The prediction is resized back to
the input size bilinearly.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from romeo_harness.methods.base import MethodError
from romeo_harness.methods.priors.mono import (
    ENVIRONMENTS,
    MonoDepthConfig,
    MonoDepthModel,
    check_rgb,
    finite_depth,
)
from romeo_harness.methods.priors.weights import load_transformers_model, resolve_weights

IMAGENET_MEAN = np.array([0.485, 0.456, 0.406], np.float32)
IMAGENET_STD = np.array([0.229, 0.224, 0.225], np.float32)
DEFAULT_INPUT_SIZE = 518  # the lower bound Depth-Anything-V2 was trained and evaluated at
DEFAULT_WEIGHTS = {  # folders under the weights root, by environment
    "indoor": "depth_anything_v2_metric_indoor_small",
    "outdoor": "depth_anything_v2_metric_outdoor_small",
}
WEIGHTS_SOURCE = {
    "indoor": "the transformers-format Depth-Anything-V2-Metric-Indoor-Small-hf checkpoint",
    "outdoor": "the transformers-format Depth-Anything-V2-Metric-Outdoor-Small-hf checkpoint",
}
ORIGINAL_PREFIXES = ("pretrained.", "depth_head.")  # the original release's parameter names


def network_size(height: int, width: int, lower_bound: int, multiple: int = 14) -> tuple[int, int]:
    """(h, w) of the network input: aspect kept, both sides >= lower_bound, multiples.

    >>> network_size(240, 320, 518)
    (518, 686)
    """
    scale = max(lower_bound / height, lower_bound / width)

    def snap(x: float) -> int:
        y = round(x / multiple) * multiple
        return int(y if y >= lower_bound else math.ceil(x / multiple) * multiple)

    return snap(height * scale), snap(width * scale)


class DepthAnythingV2(MonoDepthModel):
    """Depth-Anything-V2 metric depth (metres) from a local checkpoint."""

    name = "depth_anything_v2"
    is_oracle = False

    def __init__(self, config: MonoDepthConfig, environment: str, device: str = "cpu") -> None:
        self.config = config
        self.environment = environment
        self.device = device
        if config.weights is None and environment not in ENVIRONMENTS:
            raise MethodError(
                "Depth-Anything-V2: environment must be indoor or outdoor to pick the default "
                f"metric checkpoint, got {environment!r}; or set weights=PATH"
            )
        default = DEFAULT_WEIGHTS.get(environment, DEFAULT_WEIGHTS["indoor"])
        source = WEIGHTS_SOURCE.get(environment, WEIGHTS_SOURCE["indoor"])
        path = resolve_weights(config.weights, default, "Depth-Anything-V2 metric", source)
        self.weights_path = path
        self.model = load_transformers_model(
            path, "DepthAnythingForDepthEstimation", self._no_default_config,
            "Depth-Anything-V2", ORIGINAL_PREFIXES, device,
        )
        kind = getattr(self.model.config, "depth_estimation_type", "relative")
        if kind != "metric":
            raise MethodError(
                f"{path}: a {kind!r} Depth-Anything checkpoint has no metric scale; use a "
                "metric one (depth_estimation_type: metric in its config.json)"
            )
        self.input_size = config.input_size or DEFAULT_INPUT_SIZE
        self.patch = int(self.model.config.patch_size)

    def _no_default_config(self):
        raise MethodError(
            f"Depth-Anything-V2: a bare state-dict file needs config.json beside it (the metric "
            f"checkpoints differ in size and max_depth); put the checkpoint's config.json next "
            f"to {self.config.weights}"
        )

    def preprocess(self, image: np.ndarray) -> np.ndarray:
        """(H, W, 3) uint8 RGB -> (1, 3, h, w) float32 network input."""
        rgb = check_rgb(image, "Depth-Anything-V2").astype(np.float32) / 255.0
        h, w = network_size(rgb.shape[0], rgb.shape[1], self.input_size, self.patch)
        resized = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_CUBIC)
        normalised = (resized - IMAGENET_MEAN) / IMAGENET_STD
        return np.ascontiguousarray(normalised.transpose(2, 0, 1)[None])

    def predict(self, image: np.ndarray, frame_index: int,
                gt_depth_m: np.ndarray | None = None) -> np.ndarray:
        import torch

        h, w = np.asarray(image).shape[:2]
        pixels = torch.from_numpy(self.preprocess(image)).to(self.device)
        with torch.inference_mode():
            out = self.model(pixel_values=pixels).predicted_depth  # (1, h', w') metres
        depth = cv2.resize(out[0].float().cpu().numpy(), (w, h), interpolation=cv2.INTER_LINEAR)
        return finite_depth(depth, self.config, f"Depth-Anything-V2 ({self.weights_path})")
