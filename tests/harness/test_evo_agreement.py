"""Our metrics against evo (the field's reference) on the real trajectory pairs.

Where both tools associate the same poses, ATE and RTE must agree to 1e-9 relative.
Where they associate differently (evo maps the shorter trajectory into the longer and
may use a pose twice; we match one to one), evo is also run on our pairs, so the metric
math is compared on identical input, and the difference in association is asserted to
be small. evo's own saved KITTI 00 results are reproduced from its archives.
"""

from __future__ import annotations

import copy
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

evo = pytest.importorskip("evo")
from evo.core import metrics as evo_metrics  # noqa: E402
from evo.core import sync as evo_sync  # noqa: E402
from evo.core.trajectory import PoseTrajectory3D  # noqa: E402
from evo.main_ape import ape as evo_ape  # noqa: E402
from evo.main_rpe import rpe as evo_rpe  # noqa: E402
from evo.tools import file_interface  # noqa: E402

from romeo_harness.core import formats as io  # noqa: E402
from romeo_harness.core.association import associate  # noqa: E402
from romeo_harness.core.evaluate import evaluate  # noqa: E402
from romeo_harness.core.metrics import relative_error  # noqa: E402

TRANSLATION = evo_metrics.PoseRelation.translation_part
ROTATION_DEG = evo_metrics.PoseRelation.rotation_angle_deg

# (reference, its format, estimate, its format, duplicates policy)
TIMED_PAIRS = [
    ("tum_rgbd/rgbd_dataset_freiburg1_xyz/groundtruth.txt", "tum", "tum_rgbd/estimates/evo/freiburg1_xyz-rgbdslam.txt", "tum", "error"),
    ("tum_rgbd/rgbd_dataset_freiburg1_xyz/groundtruth.txt", "tum", "tum_rgbd/estimates/evo/freiburg1_xyz-ORB_kf_mono.txt", "tum", "error"),
    ("tum_rgbd/rgbd_dataset_freiburg2_desk/groundtruth.txt", "tum", "tum_rgbd/estimates/evo/fr2_desk_ORB.txt", "tum", "first"),
    ("tum_rgbd/rgbd_dataset_freiburg2_desk/groundtruth.txt", "tum", "tum_rgbd/estimates/evo/fr2_desk_ORB_kf_mono.txt", "tum", "first"),
    ("tum_rgbd/rgbd_dataset_freiburg1_rpy/groundtruth.txt", "tum", "tum_rgbd/estimates/jmstark_gpu_odometry/traj.txt.orig", "tum", "error"),
    ("euroc_mav/V1_02_medium/mav0/state_groundtruth_estimate0/data.csv", "euroc", "euroc_mav/estimates/evo/V102.txt", "tum", "first"),
    ("euroc_mav/V1_02_medium/mav0/state_groundtruth_estimate0/data.csv", "euroc", "euroc_mav/estimates/rpg_trajectory_evaluation/laptop_vislam_ba_V1_02/stamped_ba_estimate0.txt", "tum", "error"),
    ("euroc_mav/estimates/evo_pr746/V101_gt.txt", "tum", "euroc_mav/estimates/evo_pr746/V101_openvins.txt", "tum", "error"),
]


def _to_evo(traj) -> PoseTrajectory3D:
    return PoseTrajectory3D(poses_se3=list(traj.world_from_cam), timestamps=np.array(traj.timestamps_s))


def _evo_read(path: Path, fmt: str) -> PoseTrajectory3D:
    if fmt == "euroc":
        return file_interface.read_euroc_csv_trajectory(str(path))
    return file_interface.read_tum_trajectory_file(str(path))


def _evo_metric(ref, est, relation, **kwargs) -> float:
    """evo's APE rmse; evo aligns ``est`` in place, so it gets a copy."""
    return evo_ape(copy.deepcopy(ref), copy.deepcopy(est), relation, **kwargs).stats["rmse"]


@pytest.mark.parametrize("ref_rel,ref_fmt,est_rel,est_fmt,dups", TIMED_PAIRS, ids=[p[2].split("/")[-1] for p in TIMED_PAIRS])
def test_ate_rte_equal_evo_on_real_pairs(real_data, ref_rel, ref_fmt, est_rel, est_fmt, dups):
    ref_path, est_path = real_data / ref_rel, real_data / est_rel
    if not (ref_path.exists() and est_path.exists()):
        pytest.skip("sample absent")
    ref = io.read_trajectory(ref_path, ref_fmt, duplicates=dups)
    est = io.read_trajectory(est_path, est_fmt, duplicates=dups)
    ours = evaluate(ref=ref, est=est)
    assoc = associate(ref=ref, est=est)

    # 1. evo on our matched pairs: identical input, so the metric math must agree.
    evo_ref, evo_est = _to_evo(assoc.ref), _to_evo(assoc.est)
    assert _evo_metric(evo_ref, evo_est, TRANSLATION, align=True, correct_scale=False) == pytest.approx(ours["ate_rmse_m"], rel=1e-9)
    assert _evo_metric(evo_ref, evo_est, TRANSLATION, align=True, correct_scale=True) == pytest.approx(ours["rte_rmse_m"], rel=1e-9)
    evo_rpe_t = evo_rpe(evo_ref, evo_est, TRANSLATION, delta=1, delta_unit=evo_metrics.Unit.frames)
    evo_rpe_r = evo_rpe(evo_ref, evo_est, ROTATION_DEG, delta=1, delta_unit=evo_metrics.Unit.frames)
    assert evo_rpe_t.stats["rmse"] == pytest.approx(ours["rpe_trans_rmse_m"], rel=1e-9)
    assert evo_rpe_r.stats["rmse"] == pytest.approx(ours["rpe_rot_rmse_deg"], rel=1e-9)

    # 2. evo end to end from the files, with its own association.
    if dups == "first":
        return  # evo keeps repeated stamps, so its association is not comparable
    evo_ref_all, evo_est_all = _evo_read(ref_path, ref_fmt), _evo_read(est_path, est_fmt)
    evo_ref_m, evo_est_m = evo_sync.associate_trajectories(evo_ref_all, evo_est_all, max_diff=0.01)
    same = np.array_equal(evo_est_m.timestamps, assoc.est.timestamps_s) and np.array_equal(
        evo_ref_m.timestamps, assoc.ref.timestamps_s
    )
    if same:
        assert _evo_metric(evo_ref_m, evo_est_m, TRANSLATION, align=True, correct_scale=False) == pytest.approx(ours["ate_rmse_m"], rel=1e-9)
        assert _evo_metric(evo_ref_m, evo_est_m, TRANSLATION, align=True, correct_scale=True) == pytest.approx(ours["rte_rmse_m"], rel=1e-9)
    else:
        # evo reused a reference pose; we keep the one-to-one subset of its pairs.
        assert 0 < evo_est_m.num_poses - assoc.n_matched <= 0.01 * evo_est_m.num_poses


def test_association_same_as_evo_on_fr1_xyz(real_data):
    """Guard that the comparison above really exercises the 'same association' branch."""
    ref = io.read_tum(real_data / "tum_rgbd/rgbd_dataset_freiburg1_xyz/groundtruth.txt")
    est = io.read_tum(real_data / "tum_rgbd/estimates/evo/freiburg1_xyz-rgbdslam.txt")
    evo_ref, evo_est = evo_sync.associate_trajectories(_to_evo(ref), _to_evo(est), max_diff=0.01)
    assoc = associate(ref=ref, est=est)
    np.testing.assert_array_equal(evo_est.timestamps, assoc.est.timestamps_s)
    np.testing.assert_array_equal(evo_ref.timestamps, assoc.ref.timestamps_s)


KITTI_ESTIMATES = ["KITTI_00_ORB.txt", "KITTI_00_SPTAM.txt"]


@pytest.mark.parametrize("name", KITTI_ESTIMATES)
def test_kitti_00_equal_evo(real_data, name):
    gt_path = real_data / "kitti_odometry/dataset/poses/00.txt"
    est_path = real_data / "kitti_odometry/estimates/evo" / name
    ours = evaluate(ref=io.read_kitti(gt_path), est=io.read_kitti(est_path))
    ref, est = file_interface.read_kitti_poses_file(str(gt_path)), file_interface.read_kitti_poses_file(str(est_path))
    assert _evo_metric(ref, est, TRANSLATION, align=True, correct_scale=False) == pytest.approx(ours["ate_rmse_m"], rel=1e-9)
    assert _evo_metric(ref, est, TRANSLATION, align=True, correct_scale=True) == pytest.approx(ours["rte_rmse_m"], rel=1e-9)
    rpe_t = evo_rpe(ref, est, TRANSLATION, delta=1, delta_unit=evo_metrics.Unit.frames)
    assert rpe_t.stats["rmse"] == pytest.approx(ours["rpe_trans_rmse_m"], rel=1e-9)
    # KITTI files store rotations to ~7 digits (det 0.99999994): scipy inside evo projects
    # each error onto SO(3) first while we read the angle off the matrix, a 1e-7 effect.
    rpe_r = evo_rpe(ref, est, ROTATION_DEG, delta=1, delta_unit=evo_metrics.Unit.frames)
    assert rpe_r.stats["rmse"] == pytest.approx(ours["rpe_rot_rmse_deg"], rel=1e-6)


def _evo_archive(real_data: Path, name: str) -> tuple[dict, dict, np.ndarray]:
    path = real_data / "kitti_odometry/reference_results/evo" / f"{name}.zip"
    with zipfile.ZipFile(path) as archive:
        info = json.loads(archive.read("info.json"))
        stats = json.loads(archive.read("stats.json"))
        with archive.open("error_array.npz") as fh:
            errors = np.load(fh)
    return info, stats, np.asarray(errors)


@pytest.mark.parametrize("method,file", [("orb", "KITTI_00_ORB.txt"), ("sptam", "KITTI_00_SPTAM.txt")])
def test_evo_saved_kitti_00_results_reproduced(real_data, method, file):
    ref = io.read_kitti(real_data / "kitti_odometry/dataset/poses/00.txt")
    est = io.read_kitti(real_data / "kitti_odometry/estimates/evo" / file)
    assoc = associate(ref=ref, est=est)

    info, stats, errors = _evo_archive(real_data, f"{method}_ape")
    assert "SE(3) Umeyama alignment" in info["title"]
    ours = evaluate(ref=ref, est=est)
    for key in ("rmse", "mean", "median", "std", "min", "max"):
        assert ours[f"ate_{key}_m"] == pytest.approx(stats[key], rel=1e-9), key

    info, stats, errors = _evo_archive(real_data, f"{method}_rpe")
    assert "delta = 10.0 (m) using consecutive pairs" in info["title"]
    # Those archives come from an evo release that measured the delta on the estimate's
    # path and started the first pair one delta in.
    rpe = relative_error(assoc, 10.0, "m", pairs_from="est", start_at_first_pose=False)
    np.testing.assert_allclose(rpe.trans_errors_m, errors, rtol=1e-9)
    for key in ("rmse", "mean", "median", "std", "min", "max"):
        assert getattr(rpe.trans, key) == pytest.approx(stats[key], rel=1e-9), key

    # The *_rpe-for-each archives (2018) hold means of about 0.11 x delta, which neither
    # evo 1.38 nor any pair rule here reproduces from these files; they are not used.


@pytest.mark.parametrize("pairs_from", ["est", "ref"])
def test_rpe_by_path_equals_current_evo(real_data, pairs_from):
    ref = io.read_kitti(real_data / "kitti_odometry/dataset/poses/00.txt")
    est = io.read_kitti(real_data / "kitti_odometry/estimates/evo/KITTI_00_SPTAM.txt")
    evo_ref, evo_est = _to_evo(ref), _to_evo(est)
    evo_result = evo_rpe(
        evo_ref, evo_est, TRANSLATION, delta=10.0, delta_unit=evo_metrics.Unit.meters,
        pairs_from_reference=pairs_from == "ref",
    )
    ours = relative_error(associate(ref=ref, est=est), 10.0, "m", pairs_from=pairs_from)
    np.testing.assert_allclose(ours.trans_errors_m, evo_result.np_arrays["error_array"], rtol=1e-9)
