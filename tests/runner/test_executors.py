"""Executors: per-job time limits (polite and forced), dead workers, and Ray."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from romeo_harness.run.executors import LocalExecutor, RayExecutor
from romeo_harness.run.store import read_run
from tests.helpers_sequences import job_for
from tests.runner.fault_methods import SCRIPTED


def test_local_timeouts_and_crashes_become_records(tmp_path: Path) -> None:
    jobs = [
        job_for(tmp_path / "ok", SCRIPTED, {}, tag="ok"),
        job_for(tmp_path / "soft", SCRIPTED, {"hang_at_frame": 3}, tag="soft", timeout_s=1.0),
        job_for(tmp_path / "hard", SCRIPTED, {"hang_at_frame": 3, "block_alarm": True}, tag="hard",
                timeout_s=1.0),
        job_for(tmp_path / "crash", SCRIPTED, {"exit_at_frame": 1}, tag="crash"),
    ]
    start = time.monotonic()
    results = LocalExecutor(jobs=2, progress=False, kill_grace_s=4.0, fresh_process=False).run(jobs)
    assert time.monotonic() - start < 40
    assert [r.state for r in results] == ["ok", "timeout", "timeout", "failed"]
    # The polite limit stops the method inside its worker: frames before the hang are timed.
    soft_timing = json.loads((tmp_path / "soft" / "timing.json").read_text())
    assert soft_timing["n_frames_timed"] == 3
    assert "worker killed" in read_run(tmp_path / "hard").status.message
    assert "worker process died" in read_run(tmp_path / "crash").status.message


def test_ray_executor_runs_a_small_job_set(tmp_path: Path) -> None:
    """Starts a private local Ray instance (num_cpus=2, no dashboard): ~10 s here."""
    pytest.importorskip("ray")
    jobs = [job_for(tmp_path / f"r{k}", "gt_noisy", trial=k) for k in range(2)]
    jobs.append(job_for(tmp_path / "failing", SCRIPTED, {"raise_at_frame": 1}, tag="failing"))
    results = RayExecutor(num_cpus=2, progress=False).run(jobs)
    assert [r.state for r in results] == ["ok", "ok", "failed"]
    assert results[0].metrics["ate_rmse_m"] != results[1].metrics["ate_rmse_m"]  # trial seeds differ
    assert read_run(tmp_path / "r1").key.trial == 1
    # The same jobs on the local process pool give identical metrics (timings aside).
    local_jobs = [job_for(tmp_path / f"local{k}", "gt_noisy", trial=k) for k in range(2)]
    local = LocalExecutor(jobs=2, progress=False).run(local_jobs)
    timing_keys = {"fps", "mean_frame_s", "median_frame_s", "peak_rss_mb", "rss_growth_mb"}
    for ray_result, local_result in zip(results[:2], local):
        ray_metrics = {k: v for k, v in ray_result.metrics.items() if k not in timing_keys}
        local_metrics = {k: v for k, v in local_result.metrics.items() if k not in timing_keys}
        assert ray_metrics == local_metrics
