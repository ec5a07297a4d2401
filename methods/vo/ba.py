"""Dense Gauss-Newton bundle adjustment over keyframe poses and inverse depths.

The normal equations split into a small pose block B, a diagonal depth block C (a pixel's
inverse depth appears only in its own keyframe's outgoing edges) and their coupling E.
The depths are eliminated with the Schur complement, the 6K x 6K pose system is solved
densely, and the depths are recovered pixel-wise. An optional depth prior term (RoMeO
Eq. 1) only adds to C and to the depth gradient, so the structure is unchanged. The
derivation (state, residuals, Jacobians, gauge, damping): methods/vo/README.md, "The
bundle adjustment".
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from romeo_harness.methods.vo.lie import se3_exp
from romeo_harness.methods.vo.projective import reproject

KERNELS = ("huber", "cauchy")


@dataclass(frozen=True)
class BAConfig:
    """Solver settings; the defaults suit 1/8-resolution grids with residuals in pixels."""

    kernel_px: float = 0.25  # robust kernel width on the flow residual (grid pixels) ...
    kernel: str = "cauchy"  # ... of this kernel: cauchy (redescending) or huber (convex)
    pose_damping: float = 1e-4  # LM: added to the pose diagonal, absolute ...
    pose_damping_rel: float = 0.0  # ... and relative to it
    depth_damping: float = 1e-4  # added to C, keeps textureless pixels well posed
    lm_initial: float = 1e-4  # LM: first damping of every iteration, relative to the diagonal
    lm_retries: int = 4  # refused steps retried with 10x damping (0: plain damped Gauss-Newton)
    # Residuals of the cut edges (``bundle_adjust``'s ``cut_edges``; every edge of a
    # pose-only fit) beyond this many times the larger of the kernel width and their median
    # residual are ignored, each iteration (0: never). A Cauchy outlier still pulls (its
    # influence fades only as 1/r), and matches at random pixels pull together, towards
    # the image centre; a frame's pose has a nearly flat direction (rotation traded for
    # sideways translation), so one match in ten at a random pixel, exact otherwise, moved
    # frames of the synthetic TUM office 5-9 mm. The price: with exact matches the window's
    # cut also freezes pixels whose depth had not converged when their keyframe stopped
    # being the newest (exact-ORACLE euroc/V9_02: 0.018 % RTE, 0.000 % without the cut;
    # 0.008 % at 5, where DIS on kitti/91 gave 0.66 % against 0.42 % at 3).
    residual_cutoff: float = 3.0
    min_inv_depth: float = 1e-3  # clamp after the update (1 km at unit scale)
    max_inv_depth: float = 1e3

    def __post_init__(self) -> None:
        if self.kernel not in KERNELS:
            raise ValueError(f"BA kernel must be one of {KERNELS}, got {self.kernel!r}")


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
    cost_decrease: float = 0.0  # the robust cost's relative decrease over the call (0: no step taken)
    # (N, H, W) the depth block's diagonal of the last iteration (data, prior and damping):
    # how well each inverse depth is determined, in the flow's (grid px)^-2 units; None
    # for pose-only calls
    inv_depth_information: torch.Tensor | None = None


def _robust_weight(residual: torch.Tensor, delta: float, kernel: str, cutoff: torch.Tensor) -> torch.Tensor:
    """IRLS weight per residual vector (E, P, 1), 0 beyond ``cutoff`` (E, 1, 1). Huber bounds an
    outlier's pull but keeps it (ten per cent of matches 15 px off still bias the fit);
    Cauchy lets it fade as 1/r^2, which is what uncertified matches need."""
    norm = torch.linalg.norm(residual, dim=-1, keepdim=True)
    if kernel == "cauchy":
        weight = 1.0 / (1.0 + (norm / delta) ** 2)
    else:
        weight = torch.where(norm <= delta, torch.ones_like(norm), delta / norm.clamp_min(1e-12))
    return weight * (norm <= cutoff)


def _cutoff(residual: torch.Tensor, weight: torch.Tensor, cut_edges: torch.Tensor, config: BAConfig) -> torch.Tensor:
    """(E, 1, 1): :attr:`BAConfig.residual_cutoff` times the larger of the kernel width and
    the median residual of the cut edges' entries that count (inf on the other edges): far
    from the answer the median is large and nothing is cut; near it, the cut leaves the
    matches that agree."""
    cutoff = torch.full((residual.shape[0], 1, 1), float("inf"), dtype=residual.dtype)
    if config.residual_cutoff <= 0 or not bool(cut_edges.any()):
        return cutoff
    norm = torch.linalg.norm(residual[cut_edges], dim=-1)[weight[cut_edges][..., 0] > 0]
    if norm.numel() == 0:
        return cutoff
    cutoff[cut_edges] = config.residual_cutoff * max(config.kernel_px, float(norm.median()))
    return cutoff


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
    cut_edges: torch.Tensor | None = None,
) -> BAResult:
    """Gauss-Newton on ``sum_e w ||target_e - proj_e(G, rho)||^2`` (+ depth prior).

    Args:
        cam_from_world: (N, 4, 4) float64 poses; inv_depth: (N, H, W).
        intrinsics: (4,) fx, fy, cx, cy at the depth grid's resolution.
        ii, jj: (E,) edges i -> j; target, weight: (E, H*W, 2) pixel targets in j and
            their confidence in [0, 1].
        fixed: (N,) bool, poses held constant (the gauge).
        update_depth: False = pose-only BA (non-keyframes, depths held fixed).
        cut_edges: (E,) bool, edges whose far residuals are ignored
            (:attr:`BAConfig.residual_cutoff`); None: every edge of a pose-only fit, none
            otherwise (a pixel whose depth starts far off must still be able to move).
    """
    poses, rho = cam_from_world.clone(), inv_depth.clone()
    n, h, w = rho.shape
    p = h * w
    free = torch.nonzero(~fixed).flatten()
    residual_px, n_valid = float("nan"), 0
    first_cost = last_cost = None
    information = None
    cut = torch.full((ii.shape[0],), not update_depth) if cut_edges is None else cut_edges
    for _ in range(iterations):
        rep = reproject(poses, rho, intrinsics, ii, jj, jacobians=True)
        r = target - rep.coords  # (E, P, 2)
        cutoff = _cutoff(r, weight * rep.valid[..., None], cut, config)
        wgt = weight * rep.valid[..., None] * _robust_weight(r, config.kernel_px, config.kernel, cutoff)
        n_valid = int((wgt > 0).sum())
        residual_px = float(torch.sqrt((wgt * r * r).sum() / wgt.sum().clamp_min(1e-12)))
        if free.numel() == 0 and not update_depth:
            break
        system = _normal_equations(n, p, ii, jj, rep, r, wgt, rho, depth_prior, update_depth)
        if update_depth:
            information = (system.C + config.depth_damping).reshape(n, h, w)
        cost = _robust_cost(r, weight * rep.valid[..., None], rho, depth_prior, config.kernel_px, config.kernel,
                            cutoff)
        first_cost = cost if first_cost is None else first_cost
        # Levenberg-Marquardt: a step that raises the robust cost is refused and retried
        # with ten times the damping, so an iteration never makes the state worse (plain
        # Gauss-Newton overshoots along the window's weakly fixed scale and oscillates).
        damping = config.lm_initial
        for _attempt in range(config.lm_retries + 1):
            new_poses, new_rho = _step(system, poses, rho, free, damping, config, update_depth)
            if config.lm_retries == 0:
                break
            new_rep = reproject(new_poses, new_rho, intrinsics, ii, jj)
            new_cost = _robust_cost(target - new_rep.coords, weight * new_rep.valid[..., None], new_rho,
                                    depth_prior, config.kernel_px, config.kernel, cutoff)
            if new_cost <= cost:
                break
            damping *= 10.0
        else:
            break  # no damping helps: the state is (numerically) at a minimum
        poses, rho = new_poses, new_rho
        last_cost = new_cost if config.lm_retries else None
    decrease = 0.0
    if first_cost is not None and last_cost is not None and first_cost > 0:
        decrease = (first_cost - last_cost) / first_cost
    return BAResult(poses, rho, residual_px, n_valid, decrease, information)


@dataclass(frozen=True)
class _System:
    """The linearised problem of one iteration: pose blocks, depth diagonal, coupling."""

    B: torch.Tensor  # (N, N, 6, 6)
    g_pose: torch.Tensor  # (N, 6)
    C: torch.Tensor | None  # (N, P) depth diagonal (None: pose-only)
    g_rho: torch.Tensor | None  # (N, P)
    coupling: "_Coupling | None"


def _normal_equations(n, p, ii, jj, rep, r, wgt, rho, depth_prior, update_depth) -> _System:
    """Every block from d coords / d xi_j per pixel: d / d xi_i is that times -Adj(G_ij)
    (:attr:`Reprojection.jac_i`), a 6 x 6 per edge, so only one (E, P, 2, 6) product is
    ever formed and summed."""
    Jj, Jr, A = rep.jac_j, rep.jac_rho, rep.adjoint
    m = ii.shape[0]
    dtype = r.dtype
    WJj = wgt[..., None] * Jj  # (E, P, 2, 6)
    WJj_t = WJj.reshape(m, 2 * p, 6).transpose(1, 2)
    Hjj = torch.bmm(WJj_t, Jj.reshape(m, 2 * p, 6))  # (E, 6, 6): Jj^T W Jj
    g_j = torch.bmm(WJj_t, r.reshape(m, 2 * p, 1))[..., 0]  # (E, 6): Jj^T W r
    A_t = A.transpose(1, 2)
    Hij = -A_t @ Hjj  # Ji^T W Jj
    B = torch.zeros(n, n, 6, 6, dtype=dtype)
    B.index_put_((ii, ii), -Hij @ A, accumulate=True)  # Ji^T W Ji = A^T Hjj A
    B.index_put_((ii, jj), Hij, accumulate=True)
    B.index_put_((jj, ii), Hij.transpose(1, 2), accumulate=True)
    B.index_put_((jj, jj), Hjj, accumulate=True)
    g_pose = torch.zeros(n, 6, dtype=dtype)
    g_pose.index_add_(0, ii, -(A_t @ g_j[..., None])[..., 0])
    g_pose.index_add_(0, jj, g_j)
    if not update_depth:
        return _System(B, g_pose, None, None, None)
    wJr = wgt * Jr  # (E, P, 2)
    C = torch.zeros(n, p, dtype=dtype)
    C.index_add_(0, ii, (wJr * Jr).sum(-1))
    g_rho = torch.zeros(n, p, dtype=dtype)
    g_rho.index_add_(0, ii, (wJr * r).sum(-1))
    if depth_prior is not None:
        rho_flat = rho.reshape(n, p)
        jac_d = -1.0 / rho_flat**2  # d(1/rho)/d rho
        w_d = depth_prior.weight.reshape(n, p)
        C = C + w_d * jac_d**2
        g_rho = g_rho + w_d * jac_d * (depth_prior.depth.reshape(n, p) - 1.0 / rho_flat)
    # (E, P, 6) pose-depth coupling rows: Jr^T W Jj, and for pose i that times -A.
    other = wJr[..., 0, None] * Jj[..., 0, :] + wJr[..., 1, None] * Jj[..., 1, :]
    own = -torch.bmm(other, A)
    return _System(B, g_pose, C, g_rho, _Coupling.build(n, ii, jj, own, other))


def _step(system: _System, poses, rho, free, damping: float, config: BAConfig, update_depth: bool):
    """The damped Gauss-Newton step from ``system``: depths eliminated (Schur), poses
    solved densely, depths back-substituted; returns the updated (poses, rho)."""
    n, h, w = rho.shape
    if update_depth:
        C = system.C + config.depth_damping + damping * system.C
        C_inv = 1.0 / C
        S = system.B - system.coupling.schur(C_inv)
        rhs = system.g_pose - system.coupling.apply(C_inv * system.g_rho)
    else:
        S, rhs = system.B, system.g_pose
    S = S.permute(0, 2, 1, 3).reshape(6 * n, 6 * n)
    rhs = rhs.reshape(-1)
    dxi = torch.zeros(6 * n, dtype=poses.dtype)
    if free.numel():
        idx = (6 * free[:, None] + torch.arange(6)).reshape(-1)
        S_ff = S[idx][:, idx]
        diag = torch.diagonal(S_ff)
        S_ff = S_ff + torch.diag(config.pose_damping + (config.pose_damping_rel + damping) * diag)
        dxi[idx] = torch.linalg.solve(S_ff, rhs[idx])
    if update_depth:
        drho = C_inv * (system.g_rho - system.coupling.apply_transpose(dxi.reshape(n, 6)))
        rho = (rho.reshape(n, -1) + drho).reshape(n, h, w)
        rho = rho.clamp(config.min_inv_depth, config.max_inv_depth)
    updated = poses.clone()
    if free.numel():
        updated[free] = _orthonormalised(se3_exp(dxi.reshape(n, 6)[free]) @ poses[free])
    return updated, rho


def _orthonormalised(poses: torch.Tensor) -> torch.Tensor:
    """Rotation blocks projected back onto SO(3): thousands of left-multiplied updates
    otherwise accumulate rounding until a pose is no longer rigid."""
    u, _, vh = torch.linalg.svd(poses[:, :3, :3])
    out = poses.clone()
    out[:, :3, :3] = u @ vh
    return out


def _robust_cost(r, weight, rho, depth_prior, delta: float, kernel: str, cutoff: torch.Tensor) -> float:
    """sum of conf * kernel(|r|) (both ~ |r|^2 below the width; constant beyond ``cutoff``,
    (E, 1, 1)) plus the depth prior term."""
    norm = torch.minimum(torch.linalg.norm(r, dim=-1), cutoff[..., 0])
    if kernel == "cauchy":
        rho_r = delta * delta * torch.log1p((norm / delta) ** 2)
    else:
        rho_r = torch.where(norm <= delta, norm * norm, 2 * delta * norm - delta * delta)
    cost = float((weight[..., 0] * rho_r).sum())
    if depth_prior is not None:
        cost += float((depth_prior.weight * (depth_prior.depth - 1.0 / rho) ** 2).sum())
    return cost


@dataclass(frozen=True)
class _Coupling:
    """The pose-depth coupling E, stored per keyframe as its few non-zero columns.

    The inverse depths of keyframe k couple to pose k (through every edge leaving k) and
    to the target pose of each edge leaving k, nothing else. Keyframe k's block of E is
    then ``rows[k]`` (P, 6 S): one 6-column slot for pose k and one per outgoing edge
    (padded with zero slots to the largest out-degree S), and ``pose_of_slot[k]`` names
    the pose of each slot (padding: the dummy pose N). Every product with E is one
    batched matrix product over keyframes and one scatter over slots, with no loop over
    edges or pairs of edges.
    """

    n: int
    rows: torch.Tensor  # (N, P, 6 S)
    pose_of_slot: torch.Tensor  # (N, S) long, N for padding

    @staticmethod
    def build(n, ii, jj, own, other) -> "_Coupling":
        """``own`` (E, P, 6): an edge's rows for its source pose ii; ``other``: for jj."""
        m, p, _ = other.shape
        slot = torch.zeros(m, dtype=torch.long)  # 1 + rank of the edge among ii's edges
        seen: dict[int, int] = {}
        for e, i in enumerate(ii.tolist()):
            seen[i] = seen.get(i, 0) + 1
            slot[e] = seen[i]
        n_slots = 1 + max(seen.values(), default=0)
        blocks = torch.zeros(n, n_slots, p, 6, dtype=other.dtype)
        blocks[:, 0].index_add_(0, ii, own)
        blocks[ii, slot] = other
        pose_of_slot = torch.full((n, n_slots), n, dtype=torch.long)
        pose_of_slot[:, 0] = torch.arange(n)
        pose_of_slot[ii, slot] = jj
        rows = blocks.permute(0, 2, 1, 3).reshape(n, p, 6 * n_slots)
        return _Coupling(n, rows, pose_of_slot)

    def schur(self, C_inv: torch.Tensor) -> torch.Tensor:
        """(N, N, 6, 6) blocks of E C^-1 E^T."""
        n, s = self.n, self.pose_of_slot.shape[1]
        per_kf = torch.bmm((self.rows * C_inv[..., None]).transpose(1, 2), self.rows)  # (N, 6S, 6S)
        per_kf = per_kf.reshape(n, s, 6, s, 6).permute(0, 1, 3, 2, 4)
        out = torch.zeros(n + 1, n + 1, 6, 6, dtype=C_inv.dtype)
        rows = self.pose_of_slot[:, :, None].expand(n, s, s)
        cols = self.pose_of_slot[:, None, :].expand(n, s, s)
        out.index_put_((rows, cols), per_kf, accumulate=True)
        return out[:n, :n]

    def apply(self, x: torch.Tensor) -> torch.Tensor:
        """E @ x for x over inverse depths (N, P) -> (N, 6)."""
        n, s = self.n, self.pose_of_slot.shape[1]
        per_slot = torch.bmm(x[:, None, :], self.rows).reshape(n * s, 6)
        out = torch.zeros(n + 1, 6, dtype=x.dtype).index_add_(0, self.pose_of_slot.reshape(-1), per_slot)
        return out[:n]

    def apply_transpose(self, dxi: torch.Tensor) -> torch.Tensor:
        """E^T @ dxi for pose updates (N, 6) -> (N, P)."""
        padded = torch.cat([dxi, torch.zeros(1, 6, dtype=dxi.dtype)])
        per_kf = padded[self.pose_of_slot].reshape(self.n, -1, 1)  # (N, 6S, 1)
        return torch.bmm(self.rows, per_kf)[..., 0]
