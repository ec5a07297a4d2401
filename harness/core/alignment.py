"""Spatial alignment of associated trajectories (Umeyama and friends).

Pure: inputs are never modified, new trajectories are returned.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from romeo_harness.core.errors import AlignmentError
from romeo_harness.core.geometry import Sim3
from romeo_harness.core.trajectory import Trajectory

AlignMode = Literal["se3", "sim3", "scale", "origin", "posyaw", "none"]
ALIGN_MODES: tuple[str, ...] = ("se3", "sim3", "scale", "origin", "posyaw", "none")

# Relative threshold on the singular values of the position cross-covariance below
# which a direction is considered absent (exactly static or collinear input, up to
# float64 rounding). Nearly straight drives such as KITTI 04 stay well above it.
_RANK_RTOL = 1e-10


# --------------------------------------------------------------------------- Umeyama


def _check_spread(points: np.ndarray, which: str) -> None:
    extent = np.ptp(points, axis=0).max()
    if extent <= 1e-12 * max(1.0, np.abs(points).max()):
        raise AlignmentError(f"{which} positions are static (all {points.shape[0]} equal): alignment is undetermined")


def umeyama(src: np.ndarray, dst: np.ndarray, with_scale: bool) -> Sim3:
    """Least-squares ``dst ~ s R src + t`` (Umeyama 1991, eqs. 34-43). src, dst: (N, 3).

    Raises:
        AlignmentError: fewer than 3 points, static or collinear positions.
    """
    n = src.shape[0]
    if src.shape != dst.shape or src.ndim != 2 or src.shape[1] != 3:
        raise AlignmentError(f"need two (N, 3) point sets, got {src.shape} and {dst.shape}")
    if n < 3:
        raise AlignmentError(f"need at least 3 poses to align, got {n}")
    _check_spread(src, "estimate")
    _check_spread(dst, "reference")
    mean_src = src.mean(axis=0)  # eq. 34
    mean_dst = dst.mean(axis=0)  # eq. 35
    src_c = src - mean_src
    dst_c = dst - mean_dst
    var_src = np.einsum("ij,ij->", src_c, src_c) / n  # eq. 36
    cov = dst_c.T @ src_c / n  # eq. 38
    u, d, vt = np.linalg.svd(cov)
    if d[1] <= _RANK_RTOL * d[0]:
        raise AlignmentError(
            f"positions are collinear (covariance singular values {d[0]:.3g}, {d[1]:.3g}, "
            f"{d[2]:.3g}): the rotation about the line is undetermined"
        )
    s = np.ones(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:  # eq. 43: keep a proper rotation
        s[2] = -1.0
    rotation = (u * s) @ vt  # eq. 40
    scale = float((d * s).sum() / var_src) if with_scale else 1.0  # eq. 42
    translation = mean_dst - scale * rotation @ mean_src  # eq. 41
    return Sim3(rotation, translation, scale)


def _posyaw(src: np.ndarray, dst: np.ndarray, up_axis: int) -> Sim3:
    """Translation + rotation about the gravity axis (4-DoF, for VIO and gravity-aware VO)."""
    from scipy.spatial.transform import Rotation  # here, so `evaluate` never imports scipy

    if src.shape[0] < 2:
        raise AlignmentError(f"need at least 2 poses for position+yaw alignment, got {src.shape[0]}")
    a, b = [k for k in range(3) if k != up_axis]
    src_c = src - src.mean(axis=0)
    dst_c = dst - dst.mean(axis=0)
    cross = np.sum(src_c[:, a] * dst_c[:, b] - src_c[:, b] * dst_c[:, a])
    dot = np.sum(src_c[:, a] * dst_c[:, a] + src_c[:, b] * dst_c[:, b])
    if np.hypot(cross, dot) <= 1e-12 * max(1.0, float(np.abs(src_c).max() * np.abs(dst_c).max())):
        raise AlignmentError("positions have no horizontal extent: yaw is undetermined")
    axis = np.zeros(3)
    axis[up_axis] = 1.0
    # Sign: rotating the (a, b) plane by +theta about the up axis for a right-handed triple.
    sign = 1.0 if (b - a) % 3 == 1 else -1.0
    theta = sign * np.arctan2(cross, dot)
    rotation = Rotation.from_rotvec(axis * theta).as_matrix()
    translation = dst.mean(axis=0) - rotation @ src.mean(axis=0)
    return Sim3(rotation, translation, 1.0)


def fit_alignment(
    *,
    ref: Trajectory,
    est: Trajectory,
    mode: AlignMode,
    num_frames: int | None = None,
    up_axis: int = 2,
) -> Sim3:
    """``ref_world_from_est_world`` for matched (equal-length) trajectories.

    Args:
        mode: "se3" rigid Umeyama; "sim3" with scale; "scale" the Sim(3) scale alone
            about the world origin (evo's --correct_scale only); "origin" makes the first
            poses coincide; "posyaw" translation + yaw about ``up_axis``; "none".
        num_frames: fit on the first N matched poses only (applied to all).
    """
    if len(ref) != len(est):
        raise AlignmentError(f"trajectories must be matched first ({len(ref)} vs {len(est)} poses)")
    if num_frames is not None:
        if num_frames < 1:
            raise AlignmentError(f"num_frames must be >= 1, got {num_frames}")
        ref, est = ref.subset(slice(0, num_frames)), est.subset(slice(0, num_frames))
    if mode == "none":
        return Sim3.identity()
    if mode == "origin":
        if len(est) == 0:
            raise AlignmentError("need at least 1 pose for origin alignment")
        ref0 = Sim3.from_se3(ref.world_from_cam[0])
        est0 = Sim3.from_se3(est.world_from_cam[0])
        return ref0.compose(est0.inverse())
    if mode == "posyaw":
        return _posyaw(est.positions_m, ref.positions_m, up_axis)
    if mode in ("se3", "sim3", "scale"):
        fit = umeyama(est.positions_m, ref.positions_m, with_scale=mode != "se3")
        if mode == "scale":
            return Sim3(np.eye(3), np.zeros(3), fit.scale)
        return fit
    raise AlignmentError(f"unknown alignment mode {mode!r}; expected one of {ALIGN_MODES}")


def align(
    *,
    ref: Trajectory,
    est: Trajectory,
    mode: AlignMode,
    num_frames: int | None = None,
    up_axis: int = 2,
) -> tuple[Trajectory, Sim3]:
    """Return a new ``est`` expressed in ref's world frame, and ``ref_world_from_est_world``."""
    transform = fit_alignment(ref=ref, est=est, mode=mode, num_frames=num_frames, up_axis=up_axis)
    return est.transformed(transform), transform
