"""MaGNet (Bae et al., CVPR 2022), the paper's MVS model: not available here.

MaGNet fuses a single-view depth-probability network with multi-view matching; its
code and indoor/outdoor weights are published only as a research repository (no wheel
on PyPI, no transformers model). This slot refuses with :class:`MethodUnavailable`;
use MVS model ``plane_sweep`` (classical, runs here) or ``oracle`` instead.
"""

from __future__ import annotations

import numpy as np

from romeo_harness.methods.base import MethodUnavailable
from romeo_harness.methods.priors.mvs import MVSConfig, MVSModel
from romeo_harness.methods.priors.weights import weights_root


class MaGNet(MVSModel):
    """Always refuses: construction raises MethodUnavailable saying what it would take."""

    name = "magnet"
    is_oracle = False

    def __init__(self, config: MVSConfig, environment: str = "unknown",
                 device: str = "cpu") -> None:
        where = config.weights or str(weights_root() / f"magnet_{environment}")
        raise MethodUnavailable(
            "MaGNet cannot be built here: its architecture (the D-Net single-view depth "
            "probability network plus the F-Net multi-view matching with probabilistic depth "
            "sampling) ships only in the MaGNet research repository, in no installable "
            "library. To use it, vendor that model code into the project and put its "
            f"checkpoints (ScanNet-trained indoor, KITTI-trained outdoor) at {where}; "
            "otherwise use MVS model plane_sweep or oracle"
        )

    def estimate(self, ref_image, src_images, ref_cam_from_world, src_cam_from_world,
                 intrinsics, inv_depth_range, out_shape, *, frame_index: int = 0,
                 gt_depth_m=None) -> tuple[np.ndarray, np.ndarray]:
        raise MethodUnavailable("MaGNet is not available (see MaGNet.__init__)")
