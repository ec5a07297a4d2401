"""kill -9 in the middle of an experiment, then rerun: only unfinished jobs run again."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from romeo_harness.run.store import ResultsStore, read_run
from tests.runner.conftest import scripted

REPO = Path(__file__).resolve().parents[2]


def _finished(store: ResultsStore) -> dict[Path, tuple[int, str]]:
    """Complete records -> (marker mtime, start time written by the run)."""
    return {p: ((p / "run.json").stat().st_mtime_ns, read_run(p).started) for p in store.completed()}


def test_sigkill_then_rerun_recomputes_only_unfinished_jobs(write_experiment, tmp_path: Path) -> None:
    # 6 jobs of ~1 s of "work" each (10 frames x 0.1 s), 2 at a time.
    sequences = tuple(f"s{k}" for k in range(6))
    path = write_experiment([scripted("slow", sleep_s=0.1)], sequences=sequences)
    store = ResultsStore(tmp_path / "store")
    cmd = [sys.executable, "-m", "harness", "run-experiment", str(path), "--jobs", "2", "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while not _finished(store) and time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
    time.sleep(1.0)  # a surviving worker would finish its job within this
    before = _finished(store)
    assert 1 <= len(before) < 6, f"kill came too late or too early: {len(before)} finished"
    assert proc.returncode == -signal.SIGKILL

    rerun = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    after = _finished(store)
    assert len(after) == 6
    for record, stamp in before.items():
        assert after[record] == stamp, f"{record} was recomputed"
    assert f"{len(before)} skipped/ok" in rerun.stdout and f"{6 - len(before)} ran/ok" in rerun.stdout
