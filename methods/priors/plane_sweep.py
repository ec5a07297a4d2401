"""Plane-sweep multi-view stereo with a ZNCC cost volume and a cost-volume confidence.

For a reference view and posed source views (RoMeO: the newest keyframe and the two
before it), every pixel is tested against ``n_hypotheses`` fronto-parallel planes
uniform in inverse depth over the given range. A reference pixel ``p`` at inverse
depth ``q`` lands in source view s at ``K (R K^-1 p + q t)`` (dehomogenised), with
``(R, t) = src_from_ref``; so one matrix product per view and a broadcast over the
hypotheses give every sampling position.

- **Cost**: 1 - ZNCC between the reference window and the source window warped by the
  hypothesis (``window_px`` square). Zero-mean normalised correlation is invariant to
  affine changes of brightness, so exposure changes between keyframes do not bias it.
  Windows with grey std below ``min_texture`` (textureless) get a neutral cost of 1;
  windows not fully inside a source image (or behind it) do not count for that view.
- **Aggregation** over views that see the window: mean (default) or min.
- **Pooling**: the sweep runs at a modest resolution (width <= ``max_width_px``) and the
  cost volume is averaged over each output cell, so every cell's decision pools the
  matching evidence of all pixels it covers (the engine wants 1/8-resolution grids).
- **Winner and refinement**: the arg-min hypothesis, refined by the vertex of the
  parabola through it and its two neighbours (offset clamped to half a step).
- **Confidence** (MVSNet's photometric confidence): the probability mass of
  ``softmax(-cost / temperature)`` within ``confidence_radius`` hypotheses of the
  winner. A flat cost (textureless, unseen) gives about ``(2 r + 1) / n`` and a single
  sharp minimum gives about 1. It is scaled by the fraction of hypotheses that some
  source view sees, and halved when the winner is at the end of the range (the true
  depth may lie outside it).
"""

from __future__ import annotations

import cv2
import numpy as np
import torch
import torch.nn.functional as F

from romeo_harness.methods.priors.mvs import MVSConfig, MVSModel, MVSViews, check_views


class _BoxMean:
    """Mean over a size x size window, shrinking at the image borders, by running sums
    (about 3x faster than ``avg_pool2d`` on CPU for a whole cost volume)."""

    def __init__(self, shape: tuple[int, int], size: int, device: torch.device) -> None:
        self.size = size
        self.count = self._sum(torch.ones((1, 1, *shape), device=device))

    def _sum(self, x: torch.Tensor) -> torch.Tensor:
        k, r = self.size, self.size // 2
        cs = F.pad(x, (r + 1, r, 0, 0)).cumsum(-1)
        x = cs[..., k:] - cs[..., :-k]
        cs = F.pad(x, (0, 0, r + 1, r)).cumsum(-2)
        return cs[..., k:, :] - cs[..., :-k, :]

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return self._sum(x) / self.count


def _scaled_intrinsics(k: tuple[float, float, float, float], sx: float, sy: float) -> np.ndarray:
    """(3, 3) K after resizing by (sx, sy), pixel centres at integer coordinates."""
    fx, fy, cx, cy = k
    return np.array([[fx * sx, 0.0, (cx + 0.5) * sx - 0.5],
                     [0.0, fy * sy, (cy + 0.5) * sy - 0.5],
                     [0.0, 0.0, 1.0]])


def _resize(image: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    if image.shape == shape:
        return image
    return cv2.resize(image, (shape[1], shape[0]), interpolation=cv2.INTER_AREA)


class PlaneSweepMVS(MVSModel):
    """Classical plane-sweep MVS (see the module docstring); deterministic, CPU-friendly."""

    name = "plane_sweep"
    is_oracle = False

    def __init__(self, config: MVSConfig | None = None, environment: str = "unknown",
                 device: str = "cpu") -> None:
        self.config = config or MVSConfig()
        self.device = torch.device(device)

    def estimate(self, ref_image, src_images, ref_cam_from_world, src_cam_from_world,
                 intrinsics, inv_depth_range, out_shape, *, frame_index: int = 0,
                 gt_depth_m=None) -> tuple[np.ndarray, np.ndarray]:
        views = check_views("plane-sweep MVS", ref_image, src_images, ref_cam_from_world,
                            src_cam_from_world, intrinsics, inv_depth_range, out_shape)
        with torch.inference_mode():
            cost, coverage, hypotheses = self.cost_volume(views)
            return self._decide(cost, coverage, hypotheses, views.out_shape)

    def compute_shape(self, image_shape: tuple[int, int],
                      out_shape: tuple[int, int]) -> tuple[int, int]:
        """(h, w) the sweep runs at: width <= max_width_px, never below the output's."""
        h, w = image_shape
        width = min(w, max(self.config.max_width_px, out_shape[1]))
        scale = width / w
        return max(out_shape[0], round(h * scale)), width

    def cost_volume(self, views: MVSViews) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Aggregated cost (D, h, w), 1 where some view sees the window else 0 (D, h, w),
        and the (D,) inverse-depth hypotheses, at the compute resolution."""
        cfg = self.config
        hc, wc = self.compute_shape(views.ref_image.shape, views.out_shape)
        sy, sx = hc / views.ref_image.shape[0], wc / views.ref_image.shape[1]
        K = _scaled_intrinsics(views.intrinsics, sx, sy)
        K_inv = np.linalg.inv(K)
        lo, hi = views.inv_depth_range
        dev = self.device  # every tensor of the sweep is created there
        hypotheses = torch.linspace(lo, hi, cfg.n_hypotheses, dtype=torch.float64, device=dev)
        n = cfg.n_hypotheses

        box = _BoxMean((hc, wc), cfg.window_px, dev)
        ref = torch.as_tensor(_resize(views.ref_image, (hc, wc)), device=dev)[None, None]
        mu_r = box(ref)
        var_r = (box(ref * ref) - mu_r**2).clamp_min(0.0)
        textured_r = var_r > cfg.min_texture**2
        v, u = np.mgrid[0:hc, 0:wc].astype(np.float64)
        pixels = np.stack([u.ravel(), v.ravel(), np.ones(hc * wc)])  # (3, N)
        ref_from_world_inv = np.linalg.inv(views.ref_cam_from_world)
        q = hypotheses.float()[:, None]  # (D, 1)
        r = cfg.window_px // 2  # a window is inside when its centre is this far in

        cost_sum = torch.zeros((n, 1, hc, wc), device=dev)
        cost_min = torch.full((n, 1, hc, wc), float("inf"), device=dev)
        seen = torch.zeros((n, 1, hc, wc), device=dev)
        for src_image, src_pose in zip(views.src_images, views.src_cam_from_world):
            src_from_ref = src_pose @ ref_from_world_inv
            A = K @ src_from_ref[:3, :3] @ K_inv
            b = K @ src_from_ref[:3, 3]
            Ap = torch.as_tensor((A @ pixels).astype(np.float32), device=dev)  # (3, N)
            bt = torch.as_tensor(b.astype(np.float32), device=dev)
            z = Ap[2][None] + q * bt[2]  # (D, N): homogeneous K (R K^-1 p + q t)
            z_safe = torch.where(z > 1e-6, z, torch.ones_like(z))
            x_px = (Ap[0][None] + q * bt[0]) / z_safe
            y_px = (Ap[1][None] + q * bt[1]) / z_safe
            inside = ((z > 1e-6) & (x_px >= r) & (x_px <= wc - 1 - r)
                      & (y_px >= r) & (y_px <= hc - 1 - r))
            grid = torch.stack([x_px * (2.0 / max(wc - 1, 1)) - 1.0,
                                y_px * (2.0 / max(hc - 1, 1)) - 1.0], -1)
            grid = grid.reshape(n, hc, wc, 2)
            src = torch.as_tensor(_resize(src_image, (hc, wc)), device=dev)[None, None]
            warped = F.grid_sample(src.expand(n, 1, hc, wc), grid, mode="bilinear",
                                   padding_mode="border", align_corners=True)  # (D, 1, h, w)
            mu_s = box(warped)
            var_s = (box(warped * warped) - mu_s**2).clamp_min(0.0)
            cov = box(warped * ref) - mu_s * mu_r
            zncc = cov / torch.sqrt((var_s * var_r).clamp_min(1e-12))
            visible = inside.reshape(n, 1, hc, wc)
            usable = visible & textured_r & (var_s > cfg.min_texture**2)
            cost = torch.where(usable, 1.0 - zncc.clamp(-1.0, 1.0), torch.ones_like(zncc))
            cost_sum += torch.where(visible, cost, torch.zeros_like(cost))
            unseen = torch.full_like(cost, float("inf"))
            cost_min = torch.minimum(cost_min, torch.where(visible, cost, unseen))
            seen += visible.float()
        if cfg.aggregation == "mean":
            cost = torch.where(seen > 0, cost_sum / seen.clamp_min(1.0), torch.ones_like(cost_sum))
        else:
            cost = torch.where(seen > 0, cost_min, torch.ones_like(cost_min))
        coverage = (seen > 0).float()
        return cost[:, 0], coverage[:, 0], hypotheses.float()

    def _decide(self, cost: torch.Tensor, coverage: torch.Tensor, hypotheses: torch.Tensor,
                out_shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Pool to the output grid, pick and refine the winner, compute the confidence."""
        cfg = self.config
        n = cost.shape[0]
        if tuple(cost.shape[1:]) != tuple(out_shape):
            cost = F.adaptive_avg_pool2d(cost[None], out_shape)[0]
            coverage = F.adaptive_avg_pool2d(coverage[None], out_shape)[0]
        best = cost.argmin(dim=0)  # (h, w)
        idx = best[None]
        c0 = cost.gather(0, idx)[0]
        c_prev = cost.gather(0, (idx - 1).clamp_min(0))[0]
        c_next = cost.gather(0, (idx + 1).clamp_max(n - 1))[0]
        interior = (best > 0) & (best < n - 1)
        curvature = c_prev - 2 * c0 + c_next
        ok = interior & (curvature > 1e-6)
        offset = torch.where(ok, 0.5 * (c_prev - c_next) / curvature.clamp_min(1e-6),
                             torch.zeros_like(c0)).clamp(-0.5, 0.5)
        step = (hypotheses[-1] - hypotheses[0]) / (n - 1)
        inv_depth = hypotheses[best] + offset * step

        prob = torch.softmax(-cost / cfg.temperature, dim=0)
        k = torch.arange(n, device=cost.device)[:, None, None]
        near = (k - best[None]).abs() <= cfg.confidence_radius
        confidence = (prob * near).sum(dim=0)
        confidence = confidence * coverage.mean(dim=0)  # unseen hypotheses count against
        confidence = torch.where(interior, confidence, 0.5 * confidence)
        depth = 1.0 / inv_depth.clamp_min(float(hypotheses[0]))
        return (depth.cpu().numpy().astype(np.float32),
                confidence.clamp(0.0, 1.0).cpu().numpy().astype(np.float32))
