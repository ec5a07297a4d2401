"""ORACLE MVS: ground-truth depth of the reference view, with noise and a confidence.

It reads ground truth, so a run with it bounds what an MVS prior can do and is never a
result about an MVS model; its results must carry the ORACLE tag (``is_oracle``). The
error model is :class:`methods.priors.mvs.OracleMVSNoise`, per output cell:

- GT inverse depth is averaged over the valid pixels of each cell; a cell with valid
  GT on under half its pixels has no answer: far end of the range, confidence 0;
- inliers: depth times ``exp(N(0, pixel_sigma))``, confidence ~ U(inlier_confidence);
- outliers (``outlier_fraction``): inverse depth ~ U(range), confidence
  ~ U(outlier_confidence), except a ``mislabelled_fraction`` of them that get an
  inlier-like confidence (an MVS network is sometimes confidently wrong);
- like a sweep, the answer lies in ``inv_depth_range``: cells whose GT is outside it
  are clipped to it with confidence 0.

Deterministic: the random stream is ``default_rng([seed, frame_index])``.
"""

from __future__ import annotations

import cv2
import numpy as np

from romeo_harness.methods.base import MethodError
from romeo_harness.methods.priors.mvs import MVSConfig, MVSModel, check_views


class OracleMVS(MVSModel):
    """ORACLE (uses ground truth): GT depth with outliers, noise and an imperfect confidence."""

    name = "oracle"
    is_oracle = True

    def __init__(self, config: MVSConfig | None = None, environment: str = "unknown",
                 device: str = "cpu") -> None:
        config = config or MVSConfig(model="oracle")
        self.config = config
        self.noise = config.oracle

    def estimate(self, ref_image, src_images, ref_cam_from_world, src_cam_from_world,
                 intrinsics, inv_depth_range, out_shape, *, frame_index: int = 0,
                 gt_depth_m=None) -> tuple[np.ndarray, np.ndarray]:
        views = check_views("ORACLE MVS", ref_image, src_images, ref_cam_from_world,
                            src_cam_from_world, intrinsics, inv_depth_range, out_shape)
        if gt_depth_m is None:
            raise MethodError(
                f"ORACLE MVS (MVS model 'oracle'), frame {frame_index}: needs the reference "
                "view's ground-truth depth (gt_depth_m) and got None; use a dataset with GT "
                "depth or MVS model plane_sweep"
            )
        gt = np.asarray(gt_depth_m, dtype=np.float64)
        if gt.shape != views.ref_image.shape:
            raise MethodError(
                f"ORACLE MVS, frame {frame_index}: GT depth shape {gt.shape} does not match the "
                f"reference image's {views.ref_image.shape}"
            )
        h, w = views.out_shape
        lo, hi = views.inv_depth_range
        valid = np.isfinite(gt) & (gt > 0)
        inv = np.where(valid, 1.0 / np.where(valid, gt, 1.0), 0.0)
        cell_valid = cv2.resize(valid.astype(np.float64), (w, h), interpolation=cv2.INTER_AREA)
        cell_inv = cv2.resize(inv, (w, h), interpolation=cv2.INTER_AREA)
        cell_inv = cell_inv / np.maximum(cell_valid, 1e-9)
        known = cell_valid >= 0.5

        rng = np.random.default_rng([int(self.config.seed) & 0xFFFFFFFF,
                                     int(frame_index) & 0xFFFFFFFF])
        nz = self.noise
        noisy_inv = cell_inv * np.exp(-nz.pixel_sigma * rng.normal(size=(h, w)))
        outlier = rng.random((h, w)) < nz.outlier_fraction
        noisy_inv = np.where(outlier, rng.uniform(lo, hi, size=(h, w)), noisy_inv)
        confident = ~outlier | (rng.random((h, w)) < nz.mislabelled_fraction)
        confidence = np.where(confident, rng.uniform(*nz.inlier_confidence, size=(h, w)),
                              rng.uniform(*nz.outlier_confidence, size=(h, w)))
        in_range = (cell_inv >= lo) & (cell_inv <= hi)
        confidence = np.where(known & (in_range | outlier), confidence, 0.0)
        noisy_inv = np.where(known, np.clip(noisy_inv, lo, hi), lo)
        return (1.0 / noisy_inv).astype(np.float32), confidence.astype(np.float32)
