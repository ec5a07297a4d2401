"""Dense Gauss-Newton bundle adjustment over keyframe poses and inverse depths.

The normal equations split into a small pose block B, a diagonal depth block C (a pixel's
inverse depth appears only in its own keyframe's outgoing edges) and their coupling E.
The depths are eliminated with the Schur complement, the 6K x 6K pose system is solved
densely, and the depths are recovered pixel-wise (docs: dense-ba). An optional depth
prior term (RoMeO Eq. 1) only adds to C and to the depth gradient, so the structure is
unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from methods.vo.lie import se3_exp
from methods.vo.projective import reproject


@dataclass(frozen=True)
class BAConfig:
    """Solver settings; the defaults suit 1/8-resolution grids with residuals in pixels."""

    huber_px: float = 2.0  # robust kernel width on the flow residual
    pose_damping: float = 1e-4  # LM: added to the pose diagonal, absolute ...
    pose_damping_rel: float = 1e-3  # ... and relative to it
    depth_damping: float = 1e-4  # added to C, keeps textureless pixels well posed
    min_inv_depth: float = 1e-3  # clamp after the update (1 km at unit scale)
    max_inv_depth: float = 10.0


@dataclass(frozen=True)
class DepthPrior:
    """Per-pixel depth targets d* and weights (RoMeO: C_i * lambda * w); (N, H, W) each."""

    depth: torch.Tensor
    weight: torch.Tensor


@dataclass(frozen=True)
class BAResult:
    cam_from_world: torch.Tensor  # (N, 4, 4)
    inv_depth: torch.Tensor  # (N, H, W)
    residual_px: float  # weighted RMS flow residual before the last update
    n_valid: int  # residual entries with weight > 0 in the last iteration


def _huber_weight(residual: torch.Tensor, delta: float) -> torch.Tensor:
    norm = torch.linalg.norm(residual, dim=-1, keepdim=True)
    return torch.where(norm <= delta, torch.ones_like(norm), delta / norm.clamp_min(1e-12))


def bundle_adjust(
    cam_from_world: torch.Tensor,
    inv_depth: torch.Tensor,
    intrinsics: torch.Tensor,
    ii: torch.Tensor,
    jj: torch.Tensor,
    target: torch.Tensor,
    weight: torch.Tensor,
    fixed: torch.Tensor,
    iterations: int = 2,
    config: BAConfig = BAConfig(),
    depth_prior: DepthPrior | None = None,
    update_depth: bool = True,
) -> BAResult:
    """Gauss-Newton on ``sum_e w ||target_e - proj_e(G, rho)||^2`` (+ depth prior).

    Args:
        cam_from_world: (N, 4, 4) float64 poses; inv_depth: (N, H, W).
        intrinsics: (4,) fx, fy, cx, cy at the depth grid's resolution.
        ii, jj: (E,) edges i -> j; target, weight: (E, H*W, 2) pixel targets in j and
            their confidence in [0, 1].
        fixed: (N,) bool, poses held constant (the gauge).
        update_depth: False = pose-only BA (non-keyframes, depths held fixed).
    """
    poses, rho = cam_from_world.clone(), inv_depth.clone()
    n, h, w = rho.shape
    p = h * w
    free = torch.nonzero(~fixed).flatten()
    residual_px, n_valid = float("nan"), 0
    for _ in range(iterations):
        rep = reproject(poses, rho, intrinsics, ii, jj, jacobians=True)
        r = target - rep.coords  # (E, P, 2)
        wgt = weight * rep.valid[..., None] * _huber_weight(r, config.huber_px)
        n_valid = int((wgt > 0).sum())
        residual_px = float(torch.sqrt((wgt * r * r).sum() / wgt.sum().clamp_min(1e-12)))
        if free.numel() == 0 and not update_depth:
            break
        Ji, Jj, Jr = rep.jac_i, rep.jac_j, rep.jac_rho
        WJi, WJj = wgt[..., None] * Ji, wgt[..., None] * Jj  # (E, P, 2, 6)
        # Pose blocks (E, 6, 6) and gradients (E, 6), summed over pixels and both axes.
        Hii = torch.einsum("epki,epkj->eij", WJi, Ji)
        Hij = torch.einsum("epki,epkj->eij", WJi, Jj)
        Hjj = torch.einsum("epki,epkj->eij", WJj, Jj)
        gi = torch.einsum("epki,epk->ei", WJi, r)
        gj = torch.einsum("epki,epk->ei", WJj, r)
        B = torch.zeros(n, n, 6, 6, dtype=poses.dtype)
        B.index_put_((ii, ii), Hii, accumulate=True)
        B.index_put_((ii, jj), Hij, accumulate=True)
        B.index_put_((jj, ii), Hij.transpose(1, 2), accumulate=True)
        B.index_put_((jj, jj), Hjj, accumulate=True)
        g_pose = torch.zeros(n, 6, dtype=poses.dtype)
        g_pose.index_add_(0, ii, gi)
        g_pose.index_add_(0, jj, gj)
        B = B.permute(0, 2, 1, 3).reshape(6 * n, 6 * n)
        g_pose = g_pose.reshape(-1)

        if update_depth:
            C = torch.zeros(n, p, dtype=poses.dtype)
            C.index_add_(0, ii, (wgt * Jr * Jr).sum(-1))
            g_rho = torch.zeros(n, p, dtype=poses.dtype)
            g_rho.index_add_(0, ii, (wgt * Jr * r).sum(-1))
            if depth_prior is not None:
                rho_flat = rho.reshape(n, p)
                jac_d = -1.0 / rho_flat**2  # d(1/rho)/d rho
                w_d = depth_prior.weight.reshape(n, p)
                C = C + w_d * jac_d**2
                g_rho = g_rho + w_d * jac_d * (depth_prior.depth.reshape(n, p) - 1.0 / rho_flat)
            C = C + config.depth_damping
            # Coupling E: pose k (6 rows) x inverse depth (ii[e], pixel) for k in {i, j}.
            Ei = torch.einsum("epki,epk->epi", WJi, Jr)  # (E, P, 6)
            Ej = torch.einsum("epki,epk->epi", WJj, Jr)
            E = _coupling(n, p, ii, jj, Ei, Ej, poses.dtype)
            C_inv = 1.0 / C.reshape(-1)
            S = B - (E * C_inv) @ E.T
            rhs = g_pose - E @ (C_inv * g_rho.reshape(-1))
        else:
            S, rhs = B, g_pose

        dxi = torch.zeros(6 * n, dtype=poses.dtype)
        if free.numel():
            idx = (6 * free[:, None] + torch.arange(6)).reshape(-1)
            S_ff = S[idx][:, idx]
            diag = torch.diagonal(S_ff)
            S_ff = S_ff + torch.diag(config.pose_damping + config.pose_damping_rel * diag)
            dxi[idx] = torch.linalg.solve(S_ff, rhs[idx])
        if update_depth:
            drho = C_inv * (g_rho.reshape(-1) - E.T @ dxi)
            rho = (rho.reshape(-1) + drho).reshape(n, h, w)
            rho = rho.clamp(config.min_inv_depth, config.max_inv_depth)
        poses = se3_exp(dxi.reshape(n, 6)) @ poses
    return BAResult(poses, rho, residual_px, n_valid)


def _coupling(
    n: int, p: int, ii: torch.Tensor, jj: torch.Tensor, Ei: torch.Tensor, Ej: torch.Tensor, dtype: torch.dtype
) -> torch.Tensor:
    """Dense (6N, N*P) coupling matrix between pose rows and inverse-depth columns."""
    E = torch.zeros(n * 6, n * p, dtype=dtype)
    cols = (ii[:, None] * p + torch.arange(p)[None, :])  # (E, P): rho of keyframe ii[e]
    for pose_index, block in ((ii, Ei), (jj, Ej)):
        rows = pose_index[:, None, None] * 6 + torch.arange(6)[None, None, :]  # (E, 1, 6)
        rows = rows.expand(-1, p, -1)
        E.index_put_((rows.reshape(-1), cols[..., None].expand(-1, -1, 6).reshape(-1)), block.reshape(-1), accumulate=True)
    return E
