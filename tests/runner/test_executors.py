"""Executors: per-job time limits (polite and forced), dead workers, and Ray."""

from __future__ import annotations

import json
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from romeo_harness.run.executors import LocalExecutor, RayExecutor
from romeo_harness.run.frame_loop import JobTimeout, deadline
from romeo_harness.run.store import read_run
from tests.helpers_sequences import job_for
from tests.runner.fault_methods import SCRIPTED, hang

# A limit no healthy run reaches: it only arms the polite handler (a broken handler then
# shows as a killed worker with no frames, not as a hang).
UNREACHED_LIMIT_S = 300.0


@contextmanager
def alarm_blocked_in_new_workers() -> Iterator[None]:
    """Block SIGALRM in this thread while the executor starts its workers.

    Spawned workers inherit the signal mask, so their polite time limit cannot fire
    while a job loads, however slowly a busy machine starts it: only the kill ends a
    job that never unblocks it, and a job that does (``alarm_at_frame``) decides the
    frame at which its limit goes off.
    """
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def test_local_timeouts_and_crashes_become_records(tmp_path: Path) -> None:
    """Each job misbehaves at a chosen frame, not at a wall-clock moment: "soft" meets
    its limit at frame 3 (the handler the limit installs must turn it into a timeout
    record keeping frames 0-2); "hard" hangs with the limit's signal blocked, so only
    the executor's kill, whenever it comes, can end it."""
    jobs = [
        job_for(tmp_path / "ok", SCRIPTED, {}, tag="ok"),
        job_for(tmp_path / "soft", SCRIPTED, {"alarm_at_frame": 3}, tag="soft",
                timeout_s=UNREACHED_LIMIT_S),
        job_for(tmp_path / "hard", SCRIPTED, {"hang_at_frame": 3, "block_alarm": True}, tag="hard",
                timeout_s=1.0),
        job_for(tmp_path / "crash", SCRIPTED, {"exit_at_frame": 1}, tag="crash"),
    ]
    executor = LocalExecutor(jobs=2, progress=False, kill_grace_s=1.0, fresh_process=False)
    with alarm_blocked_in_new_workers():
        results = executor.run(jobs)
    assert [r.state for r in results] == ["ok", "timeout", "timeout", "failed"]
    # The polite limit stops the method inside its worker: frames before it are timed.
    soft = read_run(tmp_path / "soft")
    assert json.loads((tmp_path / "soft" / "timing.json").read_text())["n_frames_timed"] == 3
    assert f"time limit of {UNREACHED_LIMIT_S} s" in soft.status.message
    assert "worker killed" not in soft.status.message
    hard = read_run(tmp_path / "hard")
    assert "job exceeded its time limit of 1.0 s (worker killed)" in hard.status.message
    assert "worker process died" in read_run(tmp_path / "crash").status.message


def test_polite_limit_fires_on_its_own() -> None:
    """The SIGALRM limit really goes off: the wait below ends only through it."""
    assert threading.current_thread() is threading.main_thread()  # else deadline is a no-op
    with pytest.raises(JobTimeout, match=r"time limit of 0\.05 s"):
        with deadline(0.05):
            hang()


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
