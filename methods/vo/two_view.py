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
a start the BA cannot leave (it settled at 0.03 px residual with the direction 113
degrees off, and the run drifted 4.5 % of its path).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class TwoViewConfig:
    min_inliers: int = 30  # fewer inliers: no initialisation yet
    ransac_threshold_px: float = 0.5  # MAGSAC++'s largest noise scale (grid px)
    min_parallax_px: float = 1.0  # median rotation-compensated flow on the grid below this:
    # too little baseline to tell the translation's direction (near-pure rotation)
    remeasure_rounds: int = 2  # the edge measured again from the pose and depths found


@dataclass(frozen=True)
class TwoView:
    cam_j_from_cam_i: np.ndarray  # (4, 4), translation scaled to the initial depths
    inv_depth: np.ndarray  # (h, w) triangulated at that scale; NaN where not triangulated
    inliers: int
    parallax_px: float


def initialise_two_view(uv_i: np.ndarray, uv_j: np.ndarray, weight: np.ndarray,
                        intrinsics: tuple[float, float, float, float], init_inv_depth: np.ndarray,
                        config: TwoViewConfig = TwoViewConfig()) -> TwoView | None:
    """Relative pose i -> j from grid correspondences, or None when degenerate.

    Args:
        uv_i: (P, 2) grid pixels of keyframe i; uv_j: (P, 2) their targets in j.
        weight: (P,) confidences; pixels above 0.5 take part.
        intrinsics: fx, fy, cx, cy of the grid.
        init_inv_depth: (P,) keyframe i's initial inverse depths, which set the scale.
    """
    fx, fy, cx, cy = intrinsics
    use = np.flatnonzero(weight > 0.5)
    if use.size < config.min_inliers:
        return None
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]], dtype=np.float64)
    a, b = uv_i[use].astype(np.float64), uv_j[use].astype(np.float64)
    E, mask = cv2.findEssentialMat(a, b, K, method=cv2.USAC_MAGSAC, prob=0.999,
                                   threshold=config.ransac_threshold_px)
    if E is None or E.shape != (3, 3):
        return None
    # Cheirality over every inlier: recoverPose's default also drops points farther than
    # 50 baselines, most of the scene at a hand-held start.
    n_in, R, t, mask, _ = cv2.recoverPose(E, a, b, K, distanceThresh=1e9, mask=mask)
    inl = mask.ravel() > 0
    if n_in < config.min_inliers:
        return None
    rays_i = np.stack([(a[:, 0] - cx) / fx, (a[:, 1] - cy) / fy, np.ones(len(a))], 1)
    rotated = rays_i @ R.T
    rotated_px = np.stack([fx * rotated[:, 0] / rotated[:, 2] + cx, fy * rotated[:, 1] / rotated[:, 2] + cy], 1)
    parallax = float(np.median(np.linalg.norm(b - rotated_px, axis=1)[inl]))
    if parallax < config.min_parallax_px:
        return None
    rho_unit = _triangulate_inv_depth(rays_i, b, K, R, t.ravel())
    ok = inl & np.isfinite(rho_unit) & (rho_unit > 0) & (init_inv_depth[use] > 0)
    if ok.sum() < config.min_inliers:
        return None
    scale = float(np.median(rho_unit[ok] / init_inv_depth[use][ok]))
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = R, t.ravel() * scale
    inv_depth = np.full(len(uv_i), np.nan)
    inv_depth[use[ok]] = rho_unit[ok] / scale
    return TwoView(pose, inv_depth, int(n_in), parallax)


def _triangulate_inv_depth(rays_i: np.ndarray, uv_j: np.ndarray, K: np.ndarray, R: np.ndarray,
                           t: np.ndarray) -> np.ndarray:
    """Inverse depth along each ray of i (z = 1 normalised) that best explains its
    target in j, in closed form: with X_j = R ray rho^-1 + t, the target's two linear
    equations in (1, rho) are solved by least squares per point. NaN when ill-posed."""
    x = (uv_j[:, 0] - K[0, 2]) / K[0, 0]
    y = (uv_j[:, 1] - K[1, 2]) / K[1, 1]
    q = rays_i @ R.T  # R ray: X_j = q / rho + t  <=>  rho X_j = q + rho t
    # x = (q_x + rho t_x) / (q_z + rho t_z)  ->  rho (t_x - x t_z) = x q_z - q_x
    a1, b1 = t[0] - x * t[2], x * q[:, 2] - q[:, 0]
    a2, b2 = t[1] - y * t[2], y * q[:, 2] - q[:, 1]
    denom = a1 * a1 + a2 * a2
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = (a1 * b1 + a2 * b2) / denom
    rho[denom < 1e-12] = np.nan
    return rho
