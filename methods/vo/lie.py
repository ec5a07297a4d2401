"""SE(3) exponential, logarithm and adjoint in torch, batched, as 4x4 matrices.

Written here because none of the pinned dependencies provides batched SE(3) maps in
torch (pypose, kornia and roma would each add a dependency, and a torch-version
constraint, for about forty lines). Tangent vectors are ordered (translation v,
rotation w), the ordering of the bundle-adjustment notes (methods/vo/README.md).
"""

from __future__ import annotations

import torch

_SMALL = 1e-8


def hat(w: torch.Tensor) -> torch.Tensor:
    """(..., 3) -> (..., 3, 3) skew-symmetric matrices with hat(w) @ x = w x x."""
    zero = torch.zeros_like(w[..., 0])
    return torch.stack(
        [
            torch.stack([zero, -w[..., 2], w[..., 1]], -1),
            torch.stack([w[..., 2], zero, -w[..., 0]], -1),
            torch.stack([-w[..., 1], w[..., 0], zero], -1),
        ],
        -2,
    )


def _coefficients(theta: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """sin(t)/t, (1-cos t)/t^2, (t - sin t)/t^3 with Taylor series near 0."""
    small = theta < 1e-4
    t = torch.where(small, torch.ones_like(theta), theta)
    t2 = theta * theta
    a = torch.where(small, 1 - t2 / 6, torch.sin(t) / t)
    b = torch.where(small, 0.5 - t2 / 24, (1 - torch.cos(t)) / (t * t))
    c = torch.where(small, 1.0 / 6 - t2 / 120, (t - torch.sin(t)) / (t * t * t))
    return a, b, c


def so3_exp(w: torch.Tensor) -> torch.Tensor:
    """Rodrigues' formula: (..., 3) rotation vectors -> (..., 3, 3)."""
    theta = torch.linalg.norm(w, dim=-1)
    a, b, _ = _coefficients(theta)
    W = hat(w)
    eye = torch.eye(3, dtype=w.dtype, device=w.device).expand(W.shape)
    return eye + a[..., None, None] * W + b[..., None, None] * (W @ W)


def se3_exp(xi: torch.Tensor) -> torch.Tensor:
    """(..., 6) tangent (v, w) -> (..., 4, 4) rigid transforms."""
    v, w = xi[..., :3], xi[..., 3:]
    theta = torch.linalg.norm(w, dim=-1)
    a, b, c = _coefficients(theta)
    W = hat(w)
    W2 = W @ W
    eye = torch.eye(3, dtype=xi.dtype, device=xi.device).expand(W.shape)
    R = eye + a[..., None, None] * W + b[..., None, None] * W2
    V = eye + b[..., None, None] * W + c[..., None, None] * W2
    out = torch.zeros(xi.shape[:-1] + (4, 4), dtype=xi.dtype, device=xi.device)
    out[..., :3, :3] = R
    out[..., :3, 3] = (V @ v[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def so3_log(R: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) -> (..., 3) rotation vectors (angle < pi - 1e-6 assumed)."""
    skew = torch.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    trace = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    theta = torch.atan2(0.5 * torch.linalg.norm(skew, dim=-1), 0.5 * (trace - 1))
    a, _, _ = _coefficients(theta)
    return skew / (2 * a[..., None])


def se3_log(T: torch.Tensor) -> torch.Tensor:
    """(..., 4, 4) -> (..., 6) tangent (v, w); inverse of :func:`se3_exp`."""
    w = so3_log(T[..., :3, :3])
    theta = torch.linalg.norm(w, dim=-1)
    a, b, _ = _coefficients(theta)
    W = hat(w)
    eye = torch.eye(3, dtype=T.dtype, device=T.device).expand(W.shape)
    # V^-1 = I - W/2 + (1 - a / (2 b)) / theta^2 W^2, with its limit 1/12 at 0.
    small = theta < 1e-4
    t2 = torch.where(small, torch.ones_like(theta), theta * theta)
    d = torch.where(small, torch.full_like(theta, 1.0 / 12), (1 - a / (2 * b)) / t2)
    V_inv = eye - 0.5 * W + d[..., None, None] * (W @ W)
    v = (V_inv @ T[..., :3, 3:4])[..., 0]
    return torch.cat([v, w], -1)


def se3_inverse(T: torch.Tensor) -> torch.Tensor:
    """Closed-form inverse of (..., 4, 4) rigid transforms."""
    R_t = T[..., :3, :3].transpose(-1, -2)
    out = torch.zeros_like(T)
    out[..., :3, :3] = R_t
    out[..., :3, 3] = -(R_t @ T[..., :3, 3:4])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def se3_adjoint(T: torch.Tensor) -> torch.Tensor:
    """(..., 6, 6) adjoint for (v, w) ordering: Exp(Adj(T) xi) = T Exp(xi) T^-1."""
    R, t = T[..., :3, :3], T[..., :3, 3]
    out = torch.zeros(T.shape[:-2] + (6, 6), dtype=T.dtype, device=T.device)
    out[..., :3, :3] = R
    out[..., :3, 3:] = hat(t) @ R
    out[..., 3:, 3:] = R
    return out
