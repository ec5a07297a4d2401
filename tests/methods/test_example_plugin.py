"""The worked example of README.md ("Add a method plugin"): the documented code is the file we run."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from romeo_harness.cli import main
from tests.helpers_sequences import TINY_TUM, write_tum_layout

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "methods" / "examples" / "static_camera.py"
TARGET = "methods/examples/static_camera.py:StaticCamera"


def test_documented_code_is_the_example_file() -> None:
    doc = (REPO / "README.md").read_text()
    pattern = r"```python\n# methods/examples/static_camera.py[^\n]*\n(.*?)```"
    block = re.search(pattern, doc, re.S).group(1)
    assert block in EXAMPLE.read_text(), "README.md and methods/examples/static_camera.py differ"


def test_example_runs_through_the_cli(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)  # the documented target is relative to the repository root
    write_tum_layout(tmp_path / "data", "seq0", n=10)
    out = tmp_path / "one"
    args = ["run", "--method", TARGET, "--dataset", TINY_TUM, "--root", str(tmp_path / "data"),
            "--sequence", "seq0", "--out", str(out)]
    assert main(args) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "ok" and metrics["n_frames"] == 10 and metrics["fps"] > 0
    # Identity poses do not move, so no alignment exists: a result with a reason, not a crash.
    assert metrics["ate_rmse_m"] is None and "static" in metrics["eval_error"]
    assert len((out / "trajectory.txt").read_text().splitlines()) == 1 + 10  # header + poses
    with np.load(out / "diagnostics.npz") as diag:
        assert diag["contrast"].shape == (10,)
    # An override through --set: every frame is now "lost" (exit status 1, record written).
    assert main([*args, "--out", str(tmp_path / "strict"), "--set", "min_contrast=1000"]) == 1
    run = json.loads((tmp_path / "strict" / "run.json").read_text())
    assert run["status"] == {"state": "lost", "lost_at_frame": 0, "message": "no contrast"}
