"""Two-view initialisation: the second keyframe's pose from the essential matrix.

Gauss-Newton on poses and inverse depths started from identity motion and constant depth
has wrong minima: on a forward-moving car (KITTI-like, narrow vertical field of view) the
first two-keyframe BA settles with exact correspondences on a sideways translation and
depths 30x too small at 0.5 px residual, and every later window inherits that start. The
five-point essential matrix has no such minimum: it gives the rotation and the
translation direction, and the translation's length is chosen so that the triangulated
inverse depths match the keyframe's initial ones (DROID-VO: the constant 1; RoMeO: its
metric prior), so the depth source keeps deciding the scale.

The essential matrix is chosen by MAGSAC++ (OpenCV's USAC), which scores a model by its
residuals, not by an inlier count at one threshold. At the low parallax of a hand-held
start (about 1 grid pixel) plain RANSAC at 0.5 grid px counted every exact
correspondence as an inlier of a wrong model too and kept the first it drew: on the
synthetic TUM desk, 8 degrees of rotation error and the translation 149 degrees off,
a start the BA cannot leave. MAGSAC++ still has a loose scale there: with one match in
ten at a random pixel it preferred a model 82 degrees off on the synthetic campus (657
"inliers" against the true model's 652), and every later keyframe shrank the scale by
4 % (RTE 23 % of the path). So the essential matrix is also fitted by least median of
squares (LMedS, no threshold, exact on that edge), and the model with the lower median
Sampson error is kept.

Neither estimator's model is the best fit to all the correspondences: each is a minimal
sample's answer (MAGSAC++ locally optimised), and under 1 px of noise at a hand-held
start one draw in several is a model in the wrong valley of the bas-relief ambiguity. On
the synthetic TUM office with 0.5 px noise the third measurement of the start's edge gave
a MAGSAC++ model 2.4 times the others' median Sampson error, 4.3 degrees of rotation and
63 of direction off, and LMedS's better model was dropped by the parallax test, so the
wrong one started the BA, which never left it (RTE 5.3 % of the path). So every
candidate (MAGSAC++'s, LMedS's, and the pose the previous measurement of the edge gave) is
polished by robust least squares on the Sampson distances of all the correspondences
(``refine_kernel_px``, narrowed to the residuals' spread), the one with the lowest median
Sampson distance is kept (zero for an exact model among wrong matches), and only its
own parallax decides whether there is baseline yet: a better model that shows too little
parallax means waiting, never falling back to a worse one. On pure rotation the polished
rotation is the true one and leaves no parallax, whatever the translation.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial.transform import Rotation


@dataclass(frozen=True)
class TwoViewConfig:
    min_inliers: int = 30  # fewer inliers: no initialisation yet
    lmeds_check: bool = True  # also fit by least median of squares: one more candidate
    refine_kernel_px: float = 0.25  # the width of the candidates' polish (grid px Sampson distance) ...
    refine_loss: str = "arctan"  # ... and its kernel (arctan or cauchy) ...
    refine_rounds: int = 3  # ... narrowed this many times to the residuals' robust spread ...
    refine_iterations: int = 30  # ... each round this many Levenberg-Marquardt steps at most
    ransac_threshold_px: float = 0.5  # MAGSAC++'s largest noise scale (grid px)
    min_parallax_px: float = 1.0  # median rotation-compensated flow on the grid below this:
    # too little baseline to tell the translation's direction (near-pure rotation)
    remeasure_rounds: int = 2  # the edge measured again from the pose and depths found
    undecided_direction_deg: float = 20.0  # a candidate this far from the best in direction ...
    undecided_z: float = 3.0  # ... must fit worse by this many standard errors, else wait


@dataclass(frozen=True)
class TwoView:
    cam_j_from_cam_i: np.ndarray  # (4, 4), translation scaled to the initial depths
    inv_depth: np.ndarray  # (h, w) triangulated at that scale; NaN where not triangulated
    inliers: int
    parallax_px: float


def initialise_two_view(uv_i: np.ndarray, uv_j: np.ndarray, weight: np.ndarray,
                        intrinsics: tuple[float, float, float, float], init_inv_depth: np.ndarray,
                        config: TwoViewConfig = TwoViewConfig(),
                        previous: np.ndarray | None = None) -> TwoView | None:
    """Relative pose i -> j from grid correspondences, or None when degenerate.

    Args:
        uv_i: (P, 2) grid pixels of keyframe i; uv_j: (P, 2) their targets in j.
        weight: (P,) confidences; pixels above 0.5 take part.
        intrinsics: fx, fy, cx, cy of the grid.
        init_inv_depth: (P,) keyframe i's initial inverse depths, which set the scale.
        previous: (4, 4) cam_j_from_cam_i found from an earlier measurement of the edge,
            one more candidate (its scale is ignored).
    """
    fx, fy, cx, cy = intrinsics
    use = np.flatnonzero(weight > 0.5)
    if use.size < config.min_inliers:
        return None
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=np.float64)
    a, b = uv_i[use].astype(np.float64), uv_j[use].astype(np.float64)
    # The engine asks on every frame while it waits for baseline: MAGSAC++'s model (the
    # cheaper estimator) decides whether to look further, and no candidate is polished
    # while none shows baseline (the polish moves a model within its valley and would not
    # add any); at worst the start waits a frame longer.
    E, _ = _essential(a, b, K, cv2.USAC_MAGSAC, config.ransac_threshold_px)
    first = None if E is None else _decompose(E, a, b, K, config)
    if first is None or first[3] < config.min_parallax_px:
        return None
    others = []
    if config.lmeds_check:
        others.append(_essential(a, b, K, cv2.LMEDS)[0])
    if previous is not None and np.linalg.norm(previous[:3, 3]) > 1e-12:
        others.append(_skew(previous[:3, 3] / np.linalg.norm(previous[:3, 3])) @ previous[:3, :3])
    starts = [first]
    for other in others:
        start = None if other is None else _decompose(other, a, b, K, config)
        if start is not None:
            starts.append(start)
    polished = [_polish(start, a, b, K, config) for start in starts]
    _, R, t = min(polished, key=lambda candidate: candidate[0])
    if any(_undecided((R, t), other[1:], a, b, K, config) for other in polished):
        return None  # another direction fits as well: the baseline does not decide it yet
    model = _model(R, t, a, b, K, config)
    if model is None or model[3] < config.min_parallax_px or model[4] < config.min_inliers:
        return None  # the best model shows too little baseline (near-pure rotation): wait
    R, t, inl, parallax, n_in, rho_unit = model
    ok = inl & np.isfinite(rho_unit) & (rho_unit > 0) & (init_inv_depth[use] > 0)
    if ok.sum() < config.min_inliers:
        return None
    scale = float(np.median(rho_unit[ok] / init_inv_depth[use][ok]))
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = R, t * scale
    inv_depth = np.full(len(uv_i), np.nan)
    inv_depth[use[ok]] = rho_unit[ok] / scale
    return TwoView(pose, inv_depth, int(n_in), parallax)


def _decompose(E: np.ndarray, a: np.ndarray, b: np.ndarray, K: np.ndarray, config: TwoViewConfig):
    """:func:`_pose_and_parallax` of ``E`` on the matches within the inlier threshold."""
    return _pose_and_parallax(E, (_sampson(E, a, b, K) < config.ransac_threshold_px).astype(np.uint8), a, b, K)


def _undecided(best: tuple[np.ndarray, np.ndarray], other: tuple[np.ndarray, np.ndarray], a: np.ndarray,
               b: np.ndarray, K: np.ndarray, config: TwoViewConfig) -> bool:
    """Whether a polished candidate with a translation direction more than
    ``undecided_direction_deg`` away from the best's fits the matches as well: by a paired
    test on the matches' squared Sampson distances (truncated at three robust standard
    deviations, so wrong matches count as much under either model), not by the medians
    alone, which noise decides at a short baseline. On the Cambridge-like campus with 1 px
    of noise and one match in ten wrong, frame 1's candidates 90 degrees off in direction
    had median distances within 2 % of the right one's, one of them 1.2 % lower: it started
    the BA, and the scale collapsed (22.5 % RTE)."""
    cos = float(np.sum(best[1] * other[1]))
    if cos > np.cos(np.radians(config.undecided_direction_deg)):
        return False
    d_best = _sampson(_essential_of(*best), a, b, K)
    d_other = _sampson(_essential_of(*other), a, b, K)
    cut = (3.0 * 1.4826 * float(np.median(d_best))) ** 2
    gain = np.minimum(d_other ** 2, cut) - np.minimum(d_best ** 2, cut)
    spread = float(np.std(gain))
    if spread == 0.0:
        return False
    return bool(float(np.mean(gain)) * np.sqrt(len(gain)) / spread < config.undecided_z)


def _polish(start, a: np.ndarray, b: np.ndarray, K: np.ndarray,
            config: TwoViewConfig) -> tuple[float, np.ndarray, np.ndarray]:
    """(median Sampson distance, R, unit t) after robust least squares on the Sampson
    distances of every correspondence, over the rotation and translation direction (5
    parameters), started from a model's cheirality-chosen decomposition (:func:`_decompose`).

    The same start gives the same bits on every machine. The cost is nearly flat along the
    bas-relief valley of a short baseline, so where a solver stops along it is decided by
    rounding: scipy's ``least_squares`` (LAPACK on OpenBLAS, whose kernels are chosen by
    CPU or by OPENBLAS_CORETYPE) gave answers 3e-8 apart from one start, and the flow step
    turns 3e-8 into different measurements (DIS's patch search makes discrete choices): on
    the bench suite one sequence's RTE moved 80 % between two kernels. So the polish is
    Levenberg-Marquardt on iteratively reweighted residuals in elementwise arithmetic,
    with its own 5x5 solve, and starts from the candidate rounded to float32, so that
    OpenCV's last digits (its solvers also run on OpenBLAS) do not reach it either."""
    R0, t0 = _rounded(start[0], start[1].ravel())
    tangent = _tangent_basis(t0)  # the translation moves on the unit sphere

    def pose(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(R, unit t) of parameters (5,), or (m, 3, 3) and (m, 3) of a stack (m, 5)."""
        t = t0 + x[..., 3:4] * tangent[0] + x[..., 4:5] * tangent[1]
        return (_matmul3(Rotation.from_rotvec(x[..., :3]).as_matrix(), R0),
                t / np.sqrt(np.sum(t * t, axis=-1, keepdims=True)))

    def residuals(x: np.ndarray) -> np.ndarray:
        return _signed_sampson(_essential_of(*pose(x)), a, b, K)

    # Graduated: the kernel narrows to three robust standard deviations of the residuals,
    # so a few wrong matches that happen to lie near their epipolar lines stop pulling
    # (at a kernel of 0.25 px they bent an exact start 1.3 degrees in direction).
    x, width = np.zeros(5), config.refine_kernel_px
    for _ in range(config.refine_rounds):
        x = _robust_levenberg_marquardt(residuals, x, width, config.refine_loss, config.refine_iterations)
        sigma = 1.4826 * float(np.median(np.abs(residuals(x))))
        width = min(width, max(3.0 * sigma, 1e-9))
    R, t = pose(x)
    return float(np.median(_sampson(_essential_of(R, t), a, b, K))), R, t


_STEPS = np.array([1e-6, 1e-6, 1e-6, 1e-5, 1e-5])  # central differences: radians, unit sphere
_OFFSETS = np.diag(_STEPS)  # row k: parameter k's step


def _robust_levenberg_marquardt(residuals, x: np.ndarray, width: float, loss: str, iterations: int) -> np.ndarray:
    """Minimise sum(rho((r / width)^2)) over ``x`` by Levenberg-Marquardt on iteratively
    reweighted residuals (``loss``: ``arctan`` or ``cauchy``), a fixed number of
    iterations, in elementwise numpy only (:func:`_polish`). ``residuals`` maps parameters
    (5,) to (P,) residuals and a stack (m, 5) to (m, P)."""
    if loss not in ("arctan", "cauchy"):
        raise ValueError(f"two_view.refine_loss: expected 'arctan' or 'cauchy', got {loss!r}")

    def cost(r: np.ndarray) -> float:
        z = (r / width) ** 2
        return float(np.sum(np.arctan(z) if loss == "arctan" else np.log1p(z)))

    r = residuals(x)
    current, damping = cost(r), 1e-3
    for _ in range(iterations):
        z = (r / width) ** 2
        w = 1.0 / (1.0 + z * z) if loss == "arctan" else 1.0 / (1.0 + z)
        # All ten differences in one stacked evaluation: the same elementwise arithmetic
        # per row as ten single ones (the same bits), without ten passes of Python.
        plus_minus = residuals(np.concatenate([x + _OFFSETS, x - _OFFSETS]))
        J = np.stack([(plus_minus[k] - plus_minus[5 + k]) / (2.0 * _STEPS[k]) for k in range(5)], axis=1)
        H = np.sum((w[:, None, None] * J[:, :, None]) * J[:, None, :], axis=0)
        g = np.sum((w * r)[:, None] * J, axis=0)
        while damping < 1e12:
            step = _solve_spd(H + damping * np.diag(np.diag(H)), -g)
            trial = residuals(x + step)
            trial_cost = cost(trial)
            if trial_cost < current:
                x, r, current, damping = x + step, trial, trial_cost, max(damping / 10.0, 1e-9)
                break
            damping *= 10.0
        else:
            return x  # no step lowers the cost: a minimum to the last digits
    return x


def _solve_spd(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A^-1 b`` for a small symmetric positive definite ``A`` by Cholesky, in plain
    arithmetic: LAPACK's answer would depend on the BLAS kernel (:func:`_polish`)."""
    n = len(b)
    L = np.zeros_like(A)
    for i in range(n):
        for j in range(i + 1):
            s = A[i, j] - sum(L[i, k] * L[j, k] for k in range(j))
            L[i, j] = np.sqrt(max(s, 1e-300)) if i == j else s / L[j, j]
    y = np.zeros(n)
    for i in range(n):
        y[i] = (b[i] - sum(L[i, k] * y[k] for k in range(i))) / L[i, i]
    x = np.zeros(n)
    for i in reversed(range(n)):
        x[i] = (y[i] - sum(L[k, i] * x[k] for k in range(i + 1, n))) / L[i, i]
    return x


def _rounded(R: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A pose with its rotation vector and unit translation rounded to float32."""
    rotvec = Rotation.from_matrix(R).as_rotvec().astype(np.float32).astype(np.float64)
    t = t.astype(np.float32).astype(np.float64)
    return Rotation.from_rotvec(rotvec).as_matrix(), t / np.sqrt(np.sum(t * t))


def _tangent_basis(t: np.ndarray) -> np.ndarray:
    """(2, 3) orthonormal directions perpendicular to the unit vector ``t``."""
    helper = np.eye(3)[int(np.argmin(np.abs(t)))]
    u = np.cross(t, helper)
    u = u / np.sqrt(np.sum(u * u))
    return np.stack([u, np.cross(t, u)])


def _model(R: np.ndarray, t: np.ndarray, a: np.ndarray, b: np.ndarray, K: np.ndarray, config: TwoViewConfig):
    """(R, t, inlier mask, median rotation-compensated flow of the inliers, inlier count,
    inverse depths at unit baseline) of a polished pose: inliers within the Sampson
    threshold and in front of both cameras. Elementwise arithmetic only (no BLAS), so the
    answer does not depend on the machine's kernels (:func:`_polish`)."""
    rays = _rays(a, K)
    rho = _triangulate_inv_depth(rays, b, K, R, t)
    with np.errstate(invalid="ignore"):
        in_front = (rho > 0) & (_apply(R, rays)[:, 2] + rho * t[2] > 0)
    inl = in_front & (_sampson(_essential_of(R, t), a, b, K) < config.ransac_threshold_px)
    if not inl.any():
        return None
    return R, t, inl, _parallax(R, a, b, K, inl), int(inl.sum()), rho


def _skew(t: np.ndarray) -> np.ndarray:
    """The cross-product matrix of a (3,) vector, or (m, 3, 3) of a stack (m, 3)."""
    x, y, z = t[..., 0], t[..., 1], t[..., 2]
    zero = np.zeros_like(x)
    return np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2)


def _essential(a: np.ndarray, b: np.ndarray, K: np.ndarray, method: int, threshold: float = 1.0):
    """(E, inlier mask) by OpenCV, or (None, None) where it finds no single model or its
    solver fails (LMedS's polynomial solver raises on some degenerate samples)."""
    try:
        E, mask = cv2.findEssentialMat(a, b, K, method=method, prob=0.999, threshold=threshold)
    except cv2.error:
        return None, None
    if E is None or E.shape != (3, 3):
        return None, None
    return E, mask


def _rays(uv: np.ndarray, K: np.ndarray) -> np.ndarray:
    """(P, 3) z = 1 rays of grid pixels."""
    return np.stack([(uv[:, 0] - K[0, 2]) / K[0, 0], (uv[:, 1] - K[1, 2]) / K[1, 1], np.ones(len(uv))], 1)


def _apply(M: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``x @ M.T`` for (P, 3) rows and a 3x3 ``M`` in elementwise arithmetic: numpy's ``@``
    calls BLAS, whose kernels round differently on different CPUs (:func:`_polish`)."""
    return x[:, :1] * M[:, 0] + x[:, 1:2] * M[:, 1] + x[:, 2:3] * M[:, 2]


def _matmul3(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` for 3x3 matrices (or stacks of them) without BLAS (:func:`_apply`)."""
    return (A[..., :, :, None] * B[..., None, :, :]).sum(axis=-2)


def _essential_of(R: np.ndarray, t: np.ndarray) -> np.ndarray:
    return _matmul3(_skew(t), R)


def _parallax(R: np.ndarray, a: np.ndarray, b: np.ndarray, K: np.ndarray, inl: np.ndarray) -> float:
    """Median distance of the inliers' targets from where the rotation alone takes them."""
    rotated = _apply(R, _rays(a, K))
    rotated_px = np.stack([K[0, 0] * rotated[:, 0] / rotated[:, 2] + K[0, 2],
                           K[1, 1] * rotated[:, 1] / rotated[:, 2] + K[1, 2]], 1)
    return float(np.median(np.sqrt(np.sum((b - rotated_px) ** 2, axis=1))[inl]))


def _pose_and_parallax(E, mask, a, b, K):
    """(R, t, inlier mask, median rotation-compensated flow of the inliers, inlier count)
    of an essential matrix, or None."""
    # Cheirality over every inlier: recoverPose's default also drops points farther than
    # 50 baselines, most of the scene at a hand-held start.
    n_in, R, t, mask, _ = cv2.recoverPose(E, a, b, K, distanceThresh=1e9, mask=mask)
    inl = mask.ravel() > 0
    if not inl.any():
        return None
    return R, t, inl, _parallax(R, a, b, K, inl), int(n_in)


def _signed_sampson(E: np.ndarray, a: np.ndarray, b: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Signed Sampson distance (grid px, the first-order distance to the epipolar
    constraint) of each correspondence a -> b under E: (P,), or (m, P) for a stack of m."""
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    K_inv = np.array([[1.0 / fx, 0.0, -cx / fx], [0.0, 1.0 / fy, -cy / fy], [0.0, 0.0, 1.0]])
    F = _matmul3(_matmul3(K_inv.T, E), K_inv)[..., None]  # each entry broadcast over the points
    u, v, p, q = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    # The epipolar lines F x1 and F^T x2 of the homogeneous (u, v, 1) and (p, q, 1), one
    # coordinate at a time, and the algebraic error x2 . F x1 summed in that order.
    line_j = [u * F[..., k, 0, :] + v * F[..., k, 1, :] + F[..., k, 2, :] for k in range(3)]
    line_i = [p * F[..., 0, k, :] + q * F[..., 1, k, :] + F[..., 2, k, :] for k in range(2)]
    algebraic = p * line_j[0] + q * line_j[1] + line_j[2]
    denom = line_j[0] ** 2 + line_j[1] ** 2 + line_i[0] ** 2 + line_i[1] ** 2
    return algebraic / np.sqrt(np.maximum(denom, 1e-300))


def _sampson(E: np.ndarray, a: np.ndarray, b: np.ndarray, K: np.ndarray) -> np.ndarray:
    return np.abs(_signed_sampson(E, a, b, K))


def _triangulate_inv_depth(rays_i: np.ndarray, uv_j: np.ndarray, K: np.ndarray, R: np.ndarray,
                           t: np.ndarray) -> np.ndarray:
    """Inverse depth along each ray of i (z = 1 normalised) that best explains its
    target in j, in closed form: with X_j = R ray rho^-1 + t, the target's two linear
    equations in (1, rho) are solved by least squares per point. NaN when ill-posed."""
    x, y, _ = _rays(uv_j, K).T
    q = _apply(R, rays_i)  # R ray: X_j = q / rho + t  <=>  rho X_j = q + rho t
    # x = (q_x + rho t_x) / (q_z + rho t_z)  ->  rho (t_x - x t_z) = x q_z - q_x
    a1, b1 = t[0] - x * t[2], x * q[:, 2] - q[:, 0]
    a2, b2 = t[1] - y * t[2], y * q[:, 2] - q[:, 1]
    denom = a1 * a1 + a2 * a2
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = (a1 * b1 + a2 * b2) / denom
    rho[denom < 1e-12] = np.nan
    return rho
