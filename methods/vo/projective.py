"""Inverse-depth reprojection between keyframes and its Jacobians (methods/vo/README.md).

Poses are ``cam_from_world`` (N, 4, 4); ``G_ij = G_j G_i^-1`` maps camera i to camera j.
A pixel p = (u, v) of keyframe i with inverse depth rho becomes the homogeneous point
X = ((u - cx)/fx, (v - cy)/fy, 1, rho), so points at infinity (rho = 0) stay finite and
the translation enters linearly: X'_xyz = R X_xyz + t rho.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from romeo_harness.methods.vo.lie import se3_adjoint, se3_inverse

# Points closer than this (in the target camera, in units of the normalised plane) are
# behind or at the camera: they get zero weight.
MIN_DEPTH = 0.1


def pixel_grid(height: int, width: int, dtype: torch.dtype = torch.float64) -> torch.Tensor:
    """(H, W, 2) pixel coordinates (u, v) of pixel centres."""
    v, u = torch.meshgrid(
        torch.arange(height, dtype=dtype), torch.arange(width, dtype=dtype), indexing="ij"
    )
    return torch.stack([u, v], -1)


@dataclass(frozen=True)
class Reprojection:
    """Keyframe-i pixels projected into keyframe j for every edge (E edges, P pixels)."""

    coords: torch.Tensor  # (E, P, 2) projected pixel coordinates in j
    valid: torch.Tensor  # (E, P) bool: in front of camera j
    z: torch.Tensor  # (E, P) z' = rho_i Z_j: the point's depth in j over its depth in i
    jac_i: torch.Tensor | None = None  # (E, P, 2, 6) d coords / d xi_i (left perturbation)
    jac_j: torch.Tensor | None = None  # (E, P, 2, 6)
    jac_rho: torch.Tensor | None = None  # (E, P, 2)


def reproject(
    cam_from_world: torch.Tensor,
    inv_depth: torch.Tensor,
    intrinsics: torch.Tensor,
    ii: torch.Tensor,
    jj: torch.Tensor,
    jacobians: bool = False,
) -> Reprojection:
    """Project every pixel of keyframe ii[e] into keyframe jj[e].

    Args:
        cam_from_world: (N, 4, 4) poses.
        inv_depth: (N, H, W) inverse depth per keyframe pixel.
        intrinsics: (4,) fx, fy, cx, cy at the resolution of ``inv_depth``.
        ii, jj: (E,) source and target keyframe indices.
    """
    n, h, w = inv_depth.shape
    fx, fy, cx, cy = intrinsics.unbind()
    uv = pixel_grid(h, w, inv_depth.dtype).reshape(-1, 2)
    x_n = (uv[:, 0] - cx) / fx
    y_n = (uv[:, 1] - cy) / fy
    rho = inv_depth.reshape(n, -1)[ii]  # (E, P)
    G_ij = cam_from_world[jj] @ se3_inverse(cam_from_world[ii])  # (E, 4, 4)
    R, t = G_ij[:, :3, :3], G_ij[:, :3, 3]
    X = torch.stack([x_n.expand_as(rho), y_n.expand_as(rho), torch.ones_like(rho)], -1)  # (E, P, 3)
    Xp = X @ R.transpose(1, 2) + t[:, None, :] * rho[..., None]  # (E, P, 3)
    z = Xp[..., 2]
    valid = z > MIN_DEPTH
    z_safe = torch.where(valid, z, torch.ones_like(z))
    u = fx * Xp[..., 0] / z_safe + cx
    v = fy * Xp[..., 1] / z_safe + cy
    coords = torch.stack([u, v], -1)
    if not jacobians:
        return Reprojection(coords, valid, z)
    # Closed-form d(u, v)/d xi_j for a left perturbation of G_j, xi = (v, w):
    # dX'/dv = rho I and dX'/dw = -hat(X'), chained with the pinhole derivative.
    x, y = Xp[..., 0] / z_safe, Xp[..., 1] / z_safe  # normalised coordinates in j
    inv_z = 1.0 / z_safe
    zero = torch.zeros_like(z)
    jac_j = torch.stack(
        [
            torch.stack([fx * rho * inv_z, zero, -fx * rho * x * inv_z, -fx * x * y, fx * (1 + x * x), -fx * y], -1),
            torch.stack([zero, fy * rho * inv_z, -fy * rho * y * inv_z, -fy * (1 + y * y), fy * x * y, fy * x], -1),
        ],
        -2,
    )  # (E, P, 2, 6)
    # Left perturbation of G_i acts as G_ij <- G_ij Exp(-xi_i) = Exp(-Adj(G_ij) xi_i) G_ij.
    e, p = rho.shape
    jac_i = -torch.bmm(jac_j.reshape(e, p * 2, 6), se3_adjoint(G_ij)).reshape(e, p, 2, 6)
    # d X'/d rho = t: chained with the pinhole derivative.
    jac_rho = torch.stack(
        [fx * inv_z * (t[:, None, 0] - x * t[:, None, 2]), fy * inv_z * (t[:, None, 1] - y * t[:, None, 2])], -1
    )  # (E, P, 2)
    return Reprojection(coords, valid, z, jac_i, jac_j, jac_rho)
