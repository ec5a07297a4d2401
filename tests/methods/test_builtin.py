"""The built-in methods' own behaviour, each on the tiny sequence through the runner."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from romeo_harness.core.config import ConfigError
from romeo_harness.core.evaluate import evaluate
from romeo_harness.core.formats import write_kitti, write_tum
from romeo_harness.methods.base import MethodError, SequenceInfo, poses_at_frames
from romeo_harness.methods.constant_velocity import ConstantVelocity
from romeo_harness.methods.external import format_command
from romeo_harness.run.frame_loop import FrameTimer, run_method
from romeo_harness.run.job import build_method
from romeo_harness.run.runner import execute_job
from romeo_harness.run.store import read_estimate_trajectory
from tests.helpers_sequences import TINY_TUM, MemoryDataset, job_for, write_tum_layout

EXTERNAL_VO = Path(__file__).with_name("tiny_external_vo.py")


def _run(method: str, conf: dict, seq, trial: int = 0, gt: bool = True):
    m = build_method(method, conf)
    info = SequenceInfo(seq.dataset, seq.name, len(seq), trial=trial, gt=seq.gt if gt else None)
    return run_method(m, seq, info, FrameTimer())


# --------------------------------------------------------------------------- gt_noisy


def test_gt_noisy_without_noise_is_gt(tiny_sequence) -> None:
    zero = {"drift_sigma_m": 0.0, "drift_sigma_deg": 0.0, "pose_sigma_m": 0.0, "pose_sigma_deg": 0.0}
    est = _run("gt_noisy", zero, tiny_sequence)
    gt = tiny_sequence.gt.world_from_cam
    np.testing.assert_allclose(est.trajectory.world_from_cam, gt, atol=1e-9)


def test_gt_noisy_scale_shows_in_ate_not_rte(tiny_sequence) -> None:
    conf = {"drift_sigma_m": 0.0, "drift_sigma_deg": 0.0, "pose_sigma_m": 0.0, "pose_sigma_deg": 0.0,
            "scale": 0.8}
    record = evaluate(ref=tiny_sequence.gt, est=_run("gt_noisy", conf, tiny_sequence).trajectory)
    assert record["sim3_scale"] == pytest.approx(1.25, rel=1e-9)
    assert record["rte_rmse_m"] < 1e-9 < record["ate_rmse_m"]


def test_gt_noisy_is_seeded_by_seed_and_trial(tiny_sequence) -> None:
    a = _run("gt_noisy", {}, tiny_sequence).trajectory.world_from_cam
    b = _run("gt_noisy", {}, tiny_sequence).trajectory.world_from_cam
    c = _run("gt_noisy", {}, tiny_sequence, trial=1).trajectory.world_from_cam
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_gt_noisy_error_follows_sigma(tiny_sequence) -> None:
    def ate(sigma_m: float) -> float:
        est = _run("gt_noisy", {"pose_sigma_m": sigma_m}, tiny_sequence).trajectory
        return evaluate(ref=tiny_sequence.gt, est=est)["ate_rmse_m"]

    assert ate(0.001) < ate(0.05)


def test_oracle_needs_gt_and_others_never_get_it(tmp_path: Path) -> None:
    est = _run("gt_noisy", {}, MemoryDataset("x").load("tiny"), gt=False)
    assert est.status.state == "failed" and "ground truth" in est.status.message
    result = execute_job(job_for(tmp_path / "r", "tests.methods.test_builtin:GtSpy"))
    assert result.state == "ok" and GtSpy.seen_gt == [False]


class GtSpy(ConstantVelocity):
    """Records whether the runner handed it ground truth (it must not: not an oracle)."""

    seen_gt: list[bool] = []

    def start(self, camera, info) -> None:
        GtSpy.seen_gt.append(info.gt is not None)
        super().start(camera, info)


# --------------------------------------------------------------------------- constant_velocity


def test_constant_velocity_moves_at_its_speed(tiny_sequence) -> None:
    conf = {"speed_mps": 2.0, "yaw_rate_deg_s": 10.0}
    traj = _run("constant_velocity", conf, tiny_sequence).trajectory
    steps = np.linalg.norm(np.diff(traj.positions_m, axis=0), axis=1)
    np.testing.assert_allclose(steps, 2.0 * 0.1, rtol=1e-9)
    yaw = np.degrees(np.arctan2(traj.rotations[-1, 0, 2], traj.rotations[-1, 2, 2]))
    assert yaw == pytest.approx(10.0 * 0.1 * (len(traj) - 1), rel=1e-9)  # first frame: t = 0


def test_unknown_config_key_is_an_error() -> None:
    message = r"unknown key\(s\) 'sped_mps' \(did you mean 'speed_mps'\?\)"
    with pytest.raises(ConfigError, match=message):
        build_method("constant_velocity", {"sped_mps": 1.0})


# --------------------------------------------------------------------------- precomputed


def _precomputed(tmp_path: Path, seq, traj=None, status=None, fmt="tum") -> dict:
    folder = tmp_path / "pre" / "memory" / seq.name
    folder.mkdir(parents=True, exist_ok=True)
    write = write_kitti if fmt == "kitti" else write_tum
    write(folder / "trajectory.txt", traj if traj is not None else seq.gt)
    if status is not None:
        (folder / "status.json").write_text(json.dumps(status))
    return {"root": str(tmp_path / "pre"), "format": fmt}


def test_precomputed_missing_file_fails_naming_the_path(tmp_path: Path, tiny_sequence) -> None:
    est = _run("precomputed", {"root": str(tmp_path)}, tiny_sequence)
    assert est.status.state == "failed"
    assert str(tmp_path / "memory" / "tiny" / "trajectory.txt") in est.status.message


def test_precomputed_reads_tum_and_kitti(tmp_path: Path, tiny_sequence) -> None:
    for fmt in ("tum", "kitti"):
        est = _run("precomputed", _precomputed(tmp_path / fmt, tiny_sequence, fmt=fmt), tiny_sequence)
        assert est.status.state == "ok"
        gt = tiny_sequence.gt.world_from_cam
        np.testing.assert_allclose(est.trajectory.world_from_cam, gt, atol=1e-6)


def test_precomputed_short_file_is_lost_and_status_json_wins(tmp_path: Path, tiny_sequence) -> None:
    conf = _precomputed(tmp_path, tiny_sequence, traj=tiny_sequence.gt.subset(slice(0, 12)))
    est = _run("precomputed", conf, tiny_sequence)
    assert (est.status.state, est.status.lost_at_frame) == ("lost", 12)
    assert est.trajectory.valid.sum() == 12 and len(est.trajectory) == len(tiny_sequence)
    _precomputed(tmp_path, tiny_sequence, status={"status": "failed", "message": "diverged"})
    est = _run("precomputed", conf, tiny_sequence)
    assert (est.status.state, est.status.message) == ("failed", "diverged")


def test_precomputed_root_reads_the_environment_and_declares_its_sensor(
        tmp_path: Path, tiny_sequence, monkeypatch: pytest.MonkeyPatch) -> None:
    conf = {**_precomputed(tmp_path, tiny_sequence), "sensor": "rgbd"}
    conf["root"] = "${ESTIMATES_ROOT}/pre"
    monkeypatch.delenv("ESTIMATES_ROOT", raising=False)
    est = _run("precomputed", conf, tiny_sequence)
    assert est.status.state == "failed" and "${ESTIMATES_ROOT}/pre" in est.status.message
    assert "not set" in est.status.message
    monkeypatch.setenv("ESTIMATES_ROOT", str(tmp_path))
    method = build_method("precomputed", conf)
    est = run_method(method, tiny_sequence, SequenceInfo(tiny_sequence.dataset, tiny_sequence.name,
                                                         len(tiny_sequence)), FrameTimer())
    assert est.status.state == "ok"
    assert method.declared_facts().sensor == "rgbd" and method.declared_facts().oracle == ()
    with pytest.raises(ConfigError, match="sensor"):
        build_method("precomputed", {**conf, "sensor": "lidar"})


def test_poses_at_frames_marks_unmatched_frames_invalid(tiny_sequence) -> None:
    gt = tiny_sequence.gt
    every_other = gt.subset(np.arange(0, len(gt), 2))
    traj = poses_at_frames(every_other, gt.timestamps_s, max_dt_s=0.01)
    np.testing.assert_array_equal(traj.valid, np.arange(len(gt)) % 2 == 0)
    np.testing.assert_array_equal(traj.world_from_cam[1], gt.world_from_cam[0])  # held


# --------------------------------------------------------------------------- external


def _external(*extra: str, **conf) -> dict:
    cmd = f"{{python}} {EXTERNAL_VO} {{frames_list}} {{calib}} {{out}} {' '.join(extra)}"
    return {"command": cmd, **conf}


def test_external_runs_the_command_and_reads_its_output(tiny_sequence) -> None:
    est = _run("external", _external(), tiny_sequence)
    assert est.status.state == "ok", est.status.message
    assert est.trajectory.valid.all() and "wrote 20 poses" in est.logs["external_stdout"]


def test_external_nonzero_exit_fails_with_stderr_tail(tiny_sequence) -> None:
    est = _run("external", _external("--fail"), tiny_sequence)
    assert est.status.state == "failed"
    assert "exited with status 3" in est.status.message and "simulated crash" in est.status.message


def test_external_timeout_fails(tiny_sequence) -> None:
    est = _run("external", _external("--sleep", "5", timeout_s=0.5), tiny_sequence)
    assert est.status.state == "failed" and "timed out after 0.5 s" in est.status.message


def test_external_partial_output_is_lost(tiny_sequence) -> None:
    est = _run("external", _external("--half"), tiny_sequence)
    assert (est.status.state, est.status.lost_at_frame) == ("lost", 10)


def test_external_missing_output_and_bad_placeholder(tiny_sequence) -> None:
    est = _run("external", {"command": f"{sys.executable} -c pass"}, tiny_sequence)
    assert est.status.state == "failed" and "wrote no trajectory" in est.status.message
    with pytest.raises(MethodError, match=r"unknown placeholder \{frame_dir\}"):
        format_command("vo --in {frame_dir}", {"frames_dir": "x"})


def test_external_links_source_images_on_disk(tmp_path: Path) -> None:
    write_tum_layout(tmp_path / "data", "seq0", n=8)
    conf = _external(images="link")
    result = execute_job(job_for(tmp_path / "r", "external", conf, dataset=TINY_TUM,
                                 root=tmp_path / "data", sequence="seq0"))
    assert result.state == "ok", result.message
    assert len(read_estimate_trajectory(result.record_dir)) == 8
