"""Trajectory error metrics: ATE, RTE, RPE and the KITTI devkit's t_rel / r_rel.

Every metric is a pure function of one :class:`~romeo_harness.core.association.Association`, so all
numbers in a result come from the same matched poses. Definitions (RoMeO paper, Sec.
Metrics, ORB-SLAM3 convention):

- ATE: RMSE of position errors after a rigid SE(3) Umeyama alignment; measures metric
  scale (a wrong scale shows up as error).
- RTE: RMSE of position errors after a Sim(3) Umeyama alignment; measures shape only.
  Earlier monocular papers call this "ATE".
- RPE: error of relative motions between pose pairs ``delta`` frames or metres apart
  (evo's consecutive-pair convention by default); invariant to any global SE(3).
- KITTI t_rel (%) and r_rel (deg/100 m): the official devkit over 100..800 m segments
  starting every 10 frames, no alignment.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from romeo_harness.core.alignment import fit_alignment
from romeo_harness.core.association import Association
from romeo_harness.core.errors import MetricError
from romeo_harness.core.geometry import Sim3, relative_se3, rotation_angle_rad


@dataclass(frozen=True)
class ErrorStats:
    """Summary statistics of a vector of errors (evo's stats keys)."""

    rmse: float
    mean: float
    median: float
    std: float
    min: float
    max: float
    n: int

    @staticmethod
    def of(errors: np.ndarray) -> "ErrorStats":
        if errors.size == 0:
            raise MetricError("no errors to summarise (empty pair set)")
        return ErrorStats(
            rmse=float(np.sqrt(np.mean(errors**2))),
            mean=float(np.mean(errors)),
            median=float(np.median(errors)),
            std=float(np.std(errors)),
            min=float(np.min(errors)),
            max=float(np.max(errors)),
            n=int(errors.size),
        )

    def as_dict(self) -> dict[str, float | int]:
        return asdict(self)


@dataclass(frozen=True)
class AbsoluteError:
    """Per-pose position errors after one alignment, with the fitted transform."""

    errors_m: np.ndarray  # (M,)
    stats: ErrorStats
    ref_world_from_est_world: Sim3
    mode: str


def absolute_error(
    assoc: Association, mode: str, num_frames: int | None = None, up_axis: int = 2
) -> AbsoluteError:
    """Position errors of ``assoc.est`` after alignment ``mode`` to ``assoc.ref``."""
    transform = fit_alignment(
        ref=assoc.ref, est=assoc.est, mode=mode, num_frames=num_frames, up_axis=up_axis
    )
    aligned = transform.apply_to_points(assoc.est.positions_m)
    errors = np.linalg.norm(aligned - assoc.ref.positions_m, axis=1)
    return AbsoluteError(errors, ErrorStats.of(errors), transform, mode)


def ate(assoc: Association, num_frames: int | None = None) -> AbsoluteError:
    """ATE: SE(3)-aligned position error (metric scale kept)."""
    return absolute_error(assoc, "se3", num_frames)


def rte(assoc: Association, num_frames: int | None = None) -> AbsoluteError:
    """RTE: Sim(3)-aligned position error (scale fitted); the fitted scale is in the transform."""
    return absolute_error(assoc, "sim3", num_frames)


# --------------------------------------------------------------------------- RPE


def accumulated_distances_m(positions_m: np.ndarray) -> np.ndarray:
    """(N,) path length from the first position to each position."""
    steps = np.linalg.norm(np.diff(positions_m, axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def pairs_by_frames(n: int, delta: int, all_pairs: bool = False) -> np.ndarray:
    """(P, 2) index pairs ``delta`` poses apart: consecutive (0-d, d-2d, ...) or all."""
    if delta < 1:
        raise MetricError(f"RPE delta in frames must be >= 1, got {delta}")
    start = np.arange(0, n - delta) if all_pairs else np.arange(0, n, delta)[:-1]
    return np.column_stack([start, start + delta])


def pairs_by_path(positions_m: np.ndarray, delta_m: float, start_at_first_pose: bool = True) -> np.ndarray:
    """Consecutive pairs along the path, each at least ``delta_m`` travelled (evo's rule).

    The path counter restarts at each accepted pose, so segments cover the trajectory
    without overlap. ``start_at_first_pose=False`` starts the first pair at the first pose
    ``delta_m`` along instead, as older evo releases did (their saved results, e.g. for
    KITTI 00, are reproduced with it). A sequential scan: each restart depends on the last.
    """
    if delta_m <= 0:
        raise MetricError(f"RPE delta in metres must be > 0, got {delta_m}")
    steps = np.linalg.norm(np.diff(positions_m, axis=0), axis=1)
    ids = [0] if start_at_first_pose else []
    travelled = 0.0
    for i, step in enumerate(steps.tolist(), start=1):
        travelled += step
        if travelled >= delta_m:
            ids.append(i)
            travelled = 0.0
    ids_arr = np.asarray(ids, dtype=np.int64)
    return np.column_stack([ids_arr[:-1], ids_arr[1:]])


@dataclass(frozen=True)
class RelativeError:
    trans_errors_m: np.ndarray  # (P,)
    rot_errors_deg: np.ndarray  # (P,)
    trans: ErrorStats
    rot: ErrorStats
    pairs: np.ndarray  # (P, 2) indices into the association
    delta: float
    delta_unit: str
    scale: float  # applied to the estimate's translations before comparing


def relative_error(
    assoc: Association,
    delta: float = 1,
    delta_unit: Literal["frames", "m"] = "frames",
    all_pairs: bool = False,
    scale: float = 1.0,
    pairs_from: Literal["ref", "est"] = "ref",
    start_at_first_pose: bool = True,
) -> RelativeError:
    """RPE: error ``E = (ref_i^-1 ref_j)^-1 (est_i^-1 est_j)`` over pose pairs (i, j).

    Args:
        delta: pair distance, in frames of the association or metres of path.
        all_pairs: every start index instead of consecutive, non-overlapping pairs.
        scale: multiply estimate translations first (e.g. the Sim(3) scale for
            monocular methods); 1.0 is the metric RPE.
        pairs_from: whose path measures a delta in metres. "ref" (default) measures the
            ground-truth distance, as the KITTI devkit does, so every method is scored on
            the same pairs; "est" is evo's default and depends on the estimate's scale.
        start_at_first_pose: see :func:`pairs_by_path`.
    """
    n = len(assoc.est)
    if delta_unit == "frames":
        pairs = pairs_by_frames(n, int(delta), all_pairs)
    elif delta_unit == "m":
        if all_pairs:
            raise MetricError("all_pairs is defined for deltas in frames only")
        path_source = assoc.ref if pairs_from == "ref" else assoc.est
        pairs = pairs_by_path(path_source.positions_m, float(delta), start_at_first_pose)
    else:
        raise MetricError(f"delta_unit must be 'frames' or 'm', got {delta_unit!r}")
    if pairs.shape[0] == 0:
        raise MetricError(
            f"no pose pairs {delta} {delta_unit} apart among {n} matched poses"
        )
    ref_rel = relative_se3(assoc.ref.world_from_cam[pairs[:, 0]], assoc.ref.world_from_cam[pairs[:, 1]])
    est_poses = assoc.est.world_from_cam
    if scale != 1.0:
        est_poses = est_poses.copy()
        est_poses[:, :3, 3] *= scale
    est_rel = relative_se3(est_poses[pairs[:, 0]], est_poses[pairs[:, 1]])
    err = relative_se3(ref_rel, est_rel)
    trans = np.linalg.norm(err[:, :3, 3], axis=1)
    rot = np.degrees(rotation_angle_rad(err[:, :3, :3]))
    return RelativeError(
        trans, rot, ErrorStats.of(trans), ErrorStats.of(rot), pairs, float(delta), delta_unit, scale
    )


# --------------------------------------------------------------------------- KITTI devkit

KITTI_SEGMENT_LENGTHS_M = (100, 200, 300, 400, 500, 600, 700, 800)
KITTI_STEP_FRAMES = 10


@dataclass(frozen=True)
class KittiError:
    t_rel_pct: float  # mean translation error over segments, % of segment length
    r_rel_deg_per_100m: float  # mean rotation error, degrees per 100 m
    n_segments: int
    segments: np.ndarray  # (S, 4): first index, length m, t_err (m/m), r_err (rad/m)


def kitti_devkit_error(
    assoc: Association,
    lengths_m: tuple[float, ...] = KITTI_SEGMENT_LENGTHS_M,
    step_frames: int = KITTI_STEP_FRAMES,
) -> KittiError:
    """KITTI odometry devkit errors (evaluate_odometry.cpp), on the matched poses.

    Segments start every ``step_frames`` matched poses; a segment of length L ends at the
    first pose whose reference path distance exceeds the start's by more than L.

    Raises:
        MetricError: the reference path is shorter than the shortest segment.
    """
    dist = accumulated_distances_m(assoc.ref.positions_m)
    starts = np.arange(0, dist.shape[0], step_frames)
    rows = []
    for length in lengths_m:
        # First index with dist > dist[start] + L; equal to len(dist) when none exists.
        ends = np.searchsorted(dist, dist[starts] + length, side="right")
        ok = ends < dist.shape[0]
        first, last = starts[ok], ends[ok]
        if first.size == 0:
            continue
        ref_delta = relative_se3(assoc.ref.world_from_cam[first], assoc.ref.world_from_cam[last])
        est_delta = relative_se3(assoc.est.world_from_cam[first], assoc.est.world_from_cam[last])
        err = relative_se3(est_delta, ref_delta)
        t_err = np.linalg.norm(err[:, :3, 3], axis=1) / length
        r_err = rotation_angle_rad(err[:, :3, :3]) / length
        rows.append(np.column_stack([first, np.full(first.shape, length), t_err, r_err]))
    if not rows:
        raise MetricError(
            f"reference path is {dist[-1]:.1f} m, shorter than the shortest KITTI segment "
            f"({min(lengths_m)} m)"
        )
    seg = np.concatenate(rows)
    seg = seg[np.lexsort((seg[:, 1], seg[:, 0]))]  # devkit order: by start, then length
    return KittiError(
        t_rel_pct=float(seg[:, 2].mean() * 100.0),
        r_rel_deg_per_100m=float(np.degrees(seg[:, 3].mean()) * 100.0),
        n_segments=int(seg.shape[0]),
        segments=seg,
    )
