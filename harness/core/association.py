"""Time association of two trajectories: mutual nearest stamps, or interpolation.

Pure: inputs are never modified, new trajectories are returned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romeo_harness.core.errors import AssociationError
from romeo_harness.core.geometry import se3_from_rt
from romeo_harness.core.trajectory import Trajectory

# Default association window. TUM ground truth is ~100 Hz and EuRoC's 200 Hz, so a
# nearest sample is always within 5 ms when the reference covers the estimate; 10 ms is
# also evo's default, the tool behind the published numbers of DROID-SLAM, DPVO and
# RoMeO, so results stay comparable to theirs.
DEFAULT_MAX_DT_S = 0.01


@dataclass(frozen=True)
class Association:
    """Matched pairs of reference and estimate poses, in matching order.

    ``ref`` and ``est`` have equal length; ``ref`` keeps the reference clock and ``est``
    its own. With interpolation, ``ref`` holds the reference interpolated at the
    (offset-corrected) estimate stamps and ``ref_index`` is the nearest reference pose.
    """

    ref: Trajectory
    est: Trajectory
    ref_index: np.ndarray  # (M,) int, into the original reference
    est_index: np.ndarray  # (M,) int, into the original estimate
    n_ref: int
    n_est: int
    max_dt_s: float
    offset_s: float
    interpolated: bool

    @property
    def n_matched(self) -> int:
        return int(self.est_index.shape[0])


def _nearest_index(sorted_stamps: np.ndarray, query: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each query, the index of the nearest sorted stamp and |dt| (ties: earlier)."""
    right = np.searchsorted(sorted_stamps, query, side="right")
    right = np.clip(right, 0, sorted_stamps.shape[0] - 1)
    left = np.clip(right - 1, 0, None)
    dt_right = np.abs(sorted_stamps[right] - query)
    dt_left = np.abs(query - sorted_stamps[left])
    use_right = dt_right < dt_left
    index = np.where(use_right, right, left)
    return index, np.where(use_right, dt_right, dt_left)


def associate(
    *,
    ref: Trajectory,
    est: Trajectory,
    max_dt_s: float = DEFAULT_MAX_DT_S,
    offset_s: float = 0.0,
    interpolate: bool = False,
    valid_only: bool = True,
) -> Association:
    """Match each estimate pose to the nearest reference pose in time, one to one.

    A pair is kept when ``|t_ref - (t_est + offset_s)| <= max_dt_s`` and the two poses are
    each other's nearest candidate (mutual nearest neighbours), so no reference pose is
    used twice. With ``interpolate``, the matched estimate poses are paired with the
    reference interpolated at their stamps (linear position, SLERP rotation) instead.

    Args:
        ref, est: trajectories; ``est.valid == False`` poses are dropped when
            ``valid_only`` (lost tracking is scored by the tracking rate, not the ATE).
        max_dt_s: largest allowed time difference in seconds.
        offset_s: added to the estimate's stamps before matching.

    Raises:
        AssociationError: nothing matched (the message gives both time ranges).
    """
    if max_dt_s < 0:
        raise AssociationError(f"max_dt_s must be >= 0, got {max_dt_s}")
    est_ids = np.flatnonzero(est.valid) if valid_only else np.arange(len(est))
    if len(ref) == 0 or est_ids.size == 0:
        raise AssociationError("cannot associate an empty trajectory")
    query = est.timestamps_s[est_ids] + offset_s
    ref_stamps = ref.timestamps_s
    nearest, dt = _nearest_index(ref_stamps, query)
    ok = dt <= max_dt_s
    est_ids, nearest, dt = est_ids[ok], nearest[ok], dt[ok]
    if not interpolate and est_ids.size:
        # One to one: for each reference pose keep the closest estimate (ties: earliest).
        order = np.lexsort((est_ids, dt, nearest))
        first = np.ones(order.shape[0], bool)
        first[1:] = nearest[order][1:] != nearest[order][:-1]
        keep = np.sort(order[first])
        est_ids, nearest = est_ids[keep], nearest[keep]
    if est_ids.size == 0:
        raise AssociationError(
            f"no estimate pose within {max_dt_s} s of a reference pose "
            f"(reference {ref_stamps[0]:.6f}..{ref_stamps[-1]:.6f} s, estimate "
            f"{est.timestamps_s[0] + offset_s:.6f}..{est.timestamps_s[-1] + offset_s:.6f} s "
            f"after offset {offset_s} s)"
        )
    est_matched = est.subset(est_ids)
    if interpolate:
        ref_matched = interpolate_poses(ref, est_matched.timestamps_s + offset_s)
    else:
        ref_matched = ref.subset(nearest)
    return Association(
        ref=ref_matched,
        est=est_matched,
        ref_index=nearest,
        est_index=est_ids,
        n_ref=len(ref),
        n_est=len(est),
        max_dt_s=max_dt_s,
        offset_s=offset_s,
        interpolated=interpolate,
    )


def interpolate_poses(traj: Trajectory, stamps_s: np.ndarray) -> Trajectory:
    """Poses of ``traj`` at ``stamps_s``: linear in position, SLERP in rotation.

    Stamps outside the trajectory's range take the end pose (callers only ask within
    their association window of it).
    """
    from scipy.spatial.transform import Rotation, Slerp  # only --interpolate pays the import

    stamps_s = np.asarray(stamps_s, np.float64)
    t = np.clip(stamps_s, traj.timestamps_s[0], traj.timestamps_s[-1])
    if len(traj) == 1:
        poses = np.repeat(traj.world_from_cam, t.shape[0], axis=0)
        return Trajectory(stamps_s, poses)
    positions = np.column_stack(
        [np.interp(t, traj.timestamps_s, traj.positions_m[:, k]) for k in range(3)]
    )
    slerp = Slerp(traj.timestamps_s, Rotation.from_matrix(traj.rotations))
    return Trajectory(stamps_s, se3_from_rt(slerp(t).as_matrix(), positions))
