"""Metrics: hand-computed cases, invariances, identity, KITTI devkit segments."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.association import associate
from romeo_harness.core.errors import MetricError
from romeo_harness.core.evaluate import EvalSettings, evaluate
from romeo_harness.core.geometry import Sim3, se3_from_rt
from romeo_harness.core.metrics import (
    ErrorStats,
    absolute_error,
    kitti_devkit_error,
    pairs_by_frames,
    pairs_by_path,
    relative_error,
)
from romeo_harness.core.trajectory import Trajectory
from tests.conftest import random_sim3, random_trajectory


def _assoc(ref, est):
    return associate(ref=ref, est=est)


def test_ate_rmse_hand_computed_without_alignment():
    t = np.arange(3.0)
    ref = Trajectory.from_positions(t, [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    est = Trajectory.from_positions(t, [[0, 0, 0], [4, 0, 0], [6, 0, 0]])  # off by 0, 3, 4 m
    result = absolute_error(_assoc(ref, est), "none")
    assert result.stats.rmse == pytest.approx(np.sqrt((0 + 9 + 16) / 3))
    assert result.stats.max == 4.0 and result.stats.median == 3.0


def test_error_stats_match_numpy():
    errors = np.array([1.0, 2.0, 4.0, 8.0])
    stats = ErrorStats.of(errors)
    assert stats.rmse == pytest.approx(np.sqrt(np.mean(errors**2)))
    assert (stats.mean, stats.median, stats.min, stats.max, stats.n) == (3.75, 3.0, 1.0, 8.0, 4)


def test_identity_gives_zero_everywhere(rng):
    ref = random_trajectory(rng, n=400, dt_s=1.0)
    record = evaluate(ref=ref, est=ref)
    for key in ("ate_rmse_m", "rte_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg"):
        assert record[key] == pytest.approx(0.0, abs=1e-9), key
    assert record["sim3_scale"] == pytest.approx(1.0, rel=1e-12)
    assert record["n_matched"] == 400


def test_invariances(rng):
    ref = random_trajectory(rng, n=300)
    noisy = Trajectory(
        ref.timestamps_s,
        se3_from_rt(
            (Rotation.from_matrix(ref.rotations) * Rotation.from_rotvec(rng.normal(size=(300, 3)) * 0.01)).as_matrix(),
            ref.positions_m + rng.normal(size=(300, 3)) * 0.05,
        ),
    )
    base = evaluate(ref=ref, est=noisy)
    rigid = evaluate(ref=ref, est=noisy.transformed(random_sim3(rng, 1.0)))
    scaled = evaluate(ref=ref, est=noisy.transformed(random_sim3(rng, 3.7)))
    # ATE and RPE do not change under a global SE(3) of the estimate ...
    for key in ("ate_rmse_m", "rte_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg"):
        assert rigid[key] == pytest.approx(base[key], rel=1e-9), key
    # ... RTE and rotation RPE not even under a Sim(3); the fitted scale absorbs it.
    assert scaled["rte_rmse_m"] == pytest.approx(base["rte_rmse_m"], rel=1e-9)
    assert scaled["rpe_rot_rmse_deg"] == pytest.approx(base["rpe_rot_rmse_deg"], rel=1e-9)
    assert scaled["sim3_scale"] == pytest.approx(base["sim3_scale"] / 3.7, rel=1e-9)
    # ... while the metric ATE sees the wrong scale.
    assert scaled["ate_rmse_m"] > 5 * base["ate_rmse_m"]


def test_rte_of_scaled_copy_is_zero_and_ate_is_not(rng):
    ref = random_trajectory(rng)
    est = ref.transformed(Sim3(np.eye(3), np.zeros(3), 0.5))
    record = evaluate(ref=ref, est=est)
    assert record["rte_rmse_m"] == pytest.approx(0.0, abs=1e-9)
    assert record["sim3_scale"] == pytest.approx(2.0)
    assert record["ate_rmse_m"] > 0.1


def test_rpe_hand_computed_constant_drift():
    # Reference moves 1 m per frame along x; the estimate 1.1 m: every pair is off by 0.1 m.
    t = np.arange(20.0)
    ref = Trajectory.from_positions(t, np.outer(t, [1.0, 0, 0]))
    est = Trajectory.from_positions(t, np.outer(t, [1.1, 0, 0]))
    rpe = relative_error(_assoc(ref, est), delta=1)
    np.testing.assert_allclose(rpe.trans_errors_m, 0.1, atol=1e-12)
    np.testing.assert_allclose(rpe.rot_errors_deg, 0.0, atol=1e-12)
    rpe5 = relative_error(_assoc(ref, est), delta=5)
    np.testing.assert_allclose(rpe5.trans_errors_m, 0.5, atol=1e-12)
    np.testing.assert_array_equal(rpe5.pairs, [[0, 5], [5, 10], [10, 15]])
    rpe_m = relative_error(_assoc(ref, est), delta=3.0, delta_unit="m")
    np.testing.assert_array_equal(rpe_m.pairs[:2], [[0, 3], [3, 6]])
    # The same pairs measured on the estimate's (longer) path start earlier.
    rpe_est = relative_error(_assoc(ref, est), delta=3.0, delta_unit="m", pairs_from="est")
    np.testing.assert_array_equal(rpe_est.pairs[:2], [[0, 3], [3, 6]])


def test_pair_selection():
    np.testing.assert_array_equal(pairs_by_frames(7, 3), [[0, 3], [3, 6]])
    np.testing.assert_array_equal(pairs_by_frames(5, 2, all_pairs=True), [[0, 2], [1, 3], [2, 4]])
    pos = np.outer(np.arange(10.0), [1.0, 0, 0])
    np.testing.assert_array_equal(pairs_by_path(pos, 4.0), [[0, 4], [4, 8]])
    np.testing.assert_array_equal(pairs_by_path(pos, 4.0, start_at_first_pose=False), [[4, 8]])
    with pytest.raises(MetricError):
        pairs_by_frames(5, 0)


def test_rpe_rotation_error_hand_computed():
    t = np.arange(10.0)
    ref = Trajectory.from_positions(t, np.column_stack([t, np.sin(t), np.cos(t)]))
    rot = Rotation.from_euler("z", np.arange(10)[:, None] * 2.0, degrees=True).as_matrix()  # 2 deg/frame drift
    est = Trajectory(t, se3_from_rt(rot, ref.positions_m))
    rpe = relative_error(_assoc(ref, est), delta=1)
    np.testing.assert_allclose(rpe.rot_errors_deg, 2.0, atol=1e-9)


def _straight_drive(n=300, step_m=1.0):
    t = np.arange(float(n))
    return Trajectory.from_positions(t, np.column_stack([0 * t, 0 * t, step_m * t]))


def test_kitti_devkit_hand_computed():
    ref = _straight_drive()
    # Estimate 2% too long: each segment is off by 2% of the L + 1 m it spans (the devkit
    # ends a segment at the first frame beyond L, and divides by the nominal L).
    est = Trajectory.from_positions(ref.timestamps_s, ref.positions_m * 1.02)
    k = kitti_devkit_error(_assoc(ref, est))
    lengths = k.segments[:, 1]
    assert k.t_rel_pct == pytest.approx(np.mean(2.0 * (lengths + 1) / lengths), rel=1e-9)
    assert k.r_rel_deg_per_100m == pytest.approx(0.0, abs=1e-9)
    # Segment ends: first frame whose distance exceeds L, so a 100 m segment spans 101 frames.
    assert k.segments[0, 0] == 0 and k.segments[0, 1] == 100
    assert k.n_segments == sum(1 for s in range(0, 300, 10) for L in (100, 200) if s + L + 1 < 300)


def _devkit_loop(gt, est):
    """A literal port of evaluate_odometry.cpp's calcSequenceErrors, for comparison."""
    dist = [0.0]
    for i in range(1, len(gt)):
        dist.append(dist[-1] + np.linalg.norm(gt[i][:3, 3] - gt[i - 1][:3, 3]))
    t_errs, r_errs = [], []
    for first in range(0, len(gt), 10):
        for length in (100, 200, 300, 400, 500, 600, 700, 800):
            last = next((i for i in range(first, len(dist)) if dist[i] > dist[first] + length), -1)
            if last == -1:
                continue
            delta_gt = np.linalg.inv(gt[first]) @ gt[last]
            delta_est = np.linalg.inv(est[first]) @ est[last]
            err = np.linalg.inv(delta_est) @ delta_gt
            d = 0.5 * (err[0, 0] + err[1, 1] + err[2, 2] - 1.0)
            r_errs.append(np.arccos(max(min(d, 1.0), -1.0)) / length)
            t_errs.append(np.linalg.norm(err[:3, 3]) / length)
    return np.mean(t_errs) * 100, np.degrees(np.mean(r_errs)) * 100, len(t_errs)


def test_kitti_devkit_matches_literal_port(rng):
    n = 1200
    steps = np.column_stack([0.05 * rng.normal(size=n), 0.01 * rng.normal(size=n), np.full(n, 1.0)])
    yaw = np.cumsum(rng.normal(size=n) * 0.01)
    rot = Rotation.from_euler("y", yaw[:, None]).as_matrix()
    pos = np.cumsum(np.einsum("nij,nj->ni", rot, steps), axis=0)
    ref = Trajectory(np.arange(float(n)), se3_from_rt(rot, pos))
    noise = Rotation.from_rotvec(np.cumsum(rng.normal(size=(n, 3)) * 1e-3, axis=0)).as_matrix()
    est = Trajectory(ref.timestamps_s, se3_from_rt(rot @ noise, pos * 1.01 + rng.normal(size=(n, 3)) * 0.1))
    k = kitti_devkit_error(_assoc(ref, est))
    t_rel, r_rel, count = _devkit_loop(ref.world_from_cam, est.world_from_cam)
    assert k.n_segments == count
    assert k.t_rel_pct == pytest.approx(t_rel, rel=1e-9)
    assert k.r_rel_deg_per_100m == pytest.approx(r_rel, rel=1e-6)


def test_kitti_devkit_rotation_rate():
    ref = _straight_drive()
    yaw = Rotation.from_euler("y", np.arange(300)[:, None] * 0.01, degrees=True).as_matrix()  # 0.01 deg per m
    est = Trajectory(ref.timestamps_s, se3_from_rt(yaw, ref.positions_m))
    k = kitti_devkit_error(_assoc(ref, est))
    # The devkit divides the angle by the nominal length L while the segment spans L+1 m.
    lengths = k.segments[:, 1]
    expected = np.mean(0.01 * (lengths + 1) / lengths) * 100
    assert k.r_rel_deg_per_100m == pytest.approx(expected, rel=1e-6)


def test_kitti_devkit_short_path_raises_and_evaluate_reports_none(rng):
    ref = random_trajectory(rng, n=50)  # a few metres
    with pytest.raises(MetricError, match="shorter than the shortest KITTI segment"):
        kitti_devkit_error(_assoc(ref, ref))
    assert evaluate(ref=ref, est=ref)["kitti_t_rel_pct"] is None


def test_evaluate_settings_are_recorded(rng):
    ref = random_trajectory(rng)
    record = evaluate(ref=ref, est=ref, settings=EvalSettings(max_dt_s=0.02, rpe_delta=2))
    assert record["settings"]["max_dt_s"] == 0.02
    assert record["rpe_n_pairs"] == len(pairs_by_frames(len(ref), 2))
