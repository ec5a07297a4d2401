"""`python -m harness run | run-experiment | ls` as a user calls them."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from romeo_harness.cli import main
from romeo_harness.core.formats import read_tum
from romeo_harness.run.plugins import METHODS
from tests.helpers_sequences import TINY_TUM, write_tum_layout

REPO = Path(__file__).resolve().parents[2]


def test_run_one_job_on_disk(tmp_path: Path, capsys) -> None:
    write_tum_layout(tmp_path / "data", "seq0", n=12)
    out = tmp_path / "out"
    args = ["run", "--method", "gt_noisy", "--dataset", TINY_TUM, "--root", str(tmp_path / "data"),
            "--sequence", "seq0", "--out", str(out), "--set", "scale=0.5"]
    assert main(args) == 0
    assert len(read_tum(out / "trajectory.txt")) == 12
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "ok" and metrics["fps"] > 0
    assert {"ate_rmse_m", "rte_rmse_m", "sim3_scale", "n_matched", "rpe_trans_rmse_m"} <= set(metrics)
    assert metrics["sim3_scale"] > 1.8  # the --set override reached the method (scale 0.5)
    assert "gt_noisy on tiny_tum/seq0 trial 0: ok (ran)" in capsys.readouterr().out
    # Same command again: the finished record is reused, a changed config is refused.
    assert main(args) == 0 and "ok (skipped)" in capsys.readouterr().out
    assert main([*args[:-1], "scale=0.6"]) == 2
    assert "holds results made with config" in capsys.readouterr().err


def test_ls_and_run_experiment_subprocess(write_experiment) -> None:
    ls = subprocess.run([sys.executable, "-m", "harness", "ls", "methods"], cwd=REPO,
                        capture_output=True, text=True, check=True)
    assert ls.stdout.split() == METHODS.names()
    metrics = subprocess.run([sys.executable, "-m", "harness", "ls", "metrics"], cwd=REPO,
                             capture_output=True, text=True, check=True).stdout
    assert "ate_rmse_m\tlower is better" in metrics and "tracking_rate_pct\thigher is better" in metrics
    path = write_experiment(["gt_noisy", "constant_velocity"], sequences=("a", "b"))
    run = subprocess.run([sys.executable, "-m", "harness", "run-experiment", str(path), "--executor",
                          "inline", "--no-progress", "--set", "trials=2"],
                         cwd=REPO, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "exp: 8 jobs (8 ran/ok)" in run.stdout
    assert "gt_noisy           memory   a         ok      2/2" in run.stdout
