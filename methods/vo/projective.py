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
    jac_j: torch.Tensor | None = None  # (E, P, 2, 6) d coords / d xi_j (left perturbation)
    jac_rho: torch.Tensor | None = None  # (E, P, 2)
    adjoint: torch.Tensor | None = None  # (E, 6, 6) Adj(G_ij): jac_i = -jac_j Adj(G_ij)

    @property
    def jac_i(self) -> torch.Tensor:
        """(E, P, 2, 6) d coords / d xi_i. A left perturbation of G_i acts as G_ij <- G_ij
        Exp(-xi_i) = Exp(-Adj(G_ij) xi_i) G_ij, so it is jac_j times -Adj(G_ij); the BA
        uses that product per edge (6 x 6) and never forms this per pixel."""
        e, p = self.jac_j.shape[:2]
        return -torch.bmm(self.jac_j.reshape(e, p * 2, 6), self.adjoint).reshape(e, p, 2, 6)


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
    bearing = torch.stack([(uv[:, 0] - cx) / fx, (uv[:, 1] - cy) / fy, torch.ones_like(uv[:, 0])], -1)
    rho = inv_depth.reshape(n, -1)[ii]  # (E, P)
    G_ij = cam_from_world[jj] @ se3_inverse(cam_from_world[ii])  # (E, 4, 4)
    R, t = G_ij[:, :3, :3], G_ij[:, :3, 3]
    Xp = torch.matmul(bearing, R.transpose(1, 2)) + t[:, None, :] * rho[..., None]  # (E, P, 3)
    z = Xp[..., 2]
    valid = z > MIN_DEPTH
    inv_z = torch.where(valid, z, torch.ones_like(z)).reciprocal()
    x, y = Xp[..., 0] * inv_z, Xp[..., 1] * inv_z  # normalised coordinates in j
    coords = torch.stack([fx * x + cx, fy * y + cy], -1)
    if not jacobians:
        return Reprojection(coords, valid, z)
    # Closed-form d(u, v)/d xi_j for a left perturbation of G_j, xi = (v, w):
    # dX'/dv = rho I and dX'/dw = -hat(X'), chained with the pinhole derivative.
    e, p = rho.shape
    rho_z = rho * inv_z
    jac_j = torch.zeros(e, p, 2, 6, dtype=inv_depth.dtype)
    jac_j[..., 0, 0] = fx * rho_z
    jac_j[..., 0, 2] = -fx * rho_z * x
    jac_j[..., 0, 3] = -fx * x * y
    jac_j[..., 0, 4] = fx * (1 + x * x)
    jac_j[..., 0, 5] = -fx * y
    jac_j[..., 1, 1] = fy * rho_z
    jac_j[..., 1, 2] = -fy * rho_z * y
    jac_j[..., 1, 3] = -fy * (1 + y * y)
    jac_j[..., 1, 4] = fy * x * y
    jac_j[..., 1, 5] = fy * x
    # d X'/d rho = t: chained with the pinhole derivative.
    jac_rho = torch.stack(
        [fx * inv_z * (t[:, None, 0] - x * t[:, None, 2]), fy * inv_z * (t[:, None, 1] - y * t[:, None, 2])], -1
    )  # (E, P, 2)
    return Reprojection(coords, valid, z, jac_j, jac_rho, se3_adjoint(G_ij))
