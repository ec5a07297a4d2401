"""kill -9 in the middle of an experiment, then rerun: only unfinished jobs run again."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import pytest

from romeo_harness.run.store import ResultsStore, read_run
from tests.runner.conftest import scripted

REPO = Path(__file__).resolve().parents[2]
# Only turns a run that never gets there into a failure; a healthy run gets there at
# whatever speed the machine runs, since nothing below races a clock.
HANG_LIMIT_S = 300.0
T = TypeVar("T")


def _finished(store: ResultsStore) -> dict[Path, tuple[int, str]]:
    """Complete records -> (marker mtime, start time written by the run)."""
    return {p: ((p / "run.json").stat().st_mtime_ns, read_run(p).started) for p in store.completed()}


def _wait_for(condition: Callable[[], T], what: str) -> T:
    """Poll ``condition`` until it returns something truthy, and return that."""
    give_up = time.monotonic() + HANG_LIMIT_S
    while not (value := condition()):
        assert time.monotonic() < give_up, f"gave up waiting for {what}"
        time.sleep(0.02)
    return value


def _waiting_pids(gates: Path, n: int) -> list[int] | None:
    """Pids of the jobs waiting at a closed gate, once there are ``n`` of them."""
    files = sorted(gates.glob("*.waiting"))
    return [int(f.read_text()) for f in files] if len(files) == n else None


def _alive(pid: int) -> bool:
    """Whether ``pid`` still runs; a zombie (dead, not yet reaped) does not."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"),
                    reason="workers die with their parent only on Linux (PR_SET_PDEATHSIG)")
def test_sigkill_then_rerun_recomputes_only_unfinished_jobs(write_experiment, tmp_path: Path) -> None:
    # 6 jobs, 2 at a time, each held at start until its gate file exists. s0 and s1 may
    # pass; s2 and s3 then wait, so the kill lands mid-experiment at a known point.
    sequences = tuple(f"s{k}" for k in range(6))
    gates = tmp_path / "gates"
    gates.mkdir()
    for name in sequences[:2]:
        (gates / name).touch()
    path = write_experiment([scripted("gated", gate_dir=str(gates))], sequences=sequences)
    store = ResultsStore(tmp_path / "store")
    cmd = [sys.executable, "-m", "harness", "run-experiment", str(path), "--jobs", "2", "--no-progress"]
    with open(tmp_path / "first_run.log", "wb") as log:
        proc = subprocess.Popen(cmd, cwd=REPO, stdout=log, stderr=subprocess.STDOUT)
    try:
        waiting = _wait_for(lambda: _waiting_pids(gates, 2), "two jobs at closed gates")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=HANG_LIMIT_S)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    # A surviving worker would go on to write its record behind the rerun's back.
    _wait_for(lambda: not any(_alive(pid) for pid in waiting), "the workers to die with the run")
    before = _finished(store)
    assert sorted(read_run(p).key.sequence for p in before) == ["s0", "s1"]

    for name in sequences:
        (gates / name).touch()
    rerun = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=HANG_LIMIT_S)
    assert rerun.returncode == 0, rerun.stderr
    after = _finished(store)
    assert len(after) == 6
    for record, stamp in before.items():
        assert after[record] == stamp, f"{record} was recomputed"
    assert "2 skipped/ok" in rerun.stdout and "4 ran/ok" in rerun.stdout
