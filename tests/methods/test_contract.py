"""One contract test for every registered method, run through the runner (lm-eval BaseTasks).

Every method runs on the same tiny rendered synthetic sequence (the TUM-layout one of the
tiny suite), read through the real TUM adapter, so a VO method sees geometry it can track.

Methods that need something this machine lacks raise MethodUnavailable when built and
are skipped with its message. `precomputed` gets a generated folder and `external` a
tiny Python program shipped beside this test.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from romeo_harness.core.formats import read_tum, write_tum
from romeo_harness.methods.base import MethodUnavailable
from romeo_harness.run.plugins import DATASETS, METHODS, method_class
from romeo_harness.run.runner import execute_job
from romeo_harness.run.store import read_estimate_trajectory
from tests.helpers_sequences import job_for

DATASET = "tum_rgbd"
SEQUENCE = "rgbd_dataset_freiburg1_synth_office"

EXTERNAL_VO = Path(__file__).with_name("tiny_external_vo.py")


def _precomputed(tmp_path: Path, seq) -> dict:
    write_tum(tmp_path / "pre" / DATASET / seq.name / "trajectory.txt", seq.gt)
    return {"root": str(tmp_path / "pre")}


def _external(tmp_path: Path, seq) -> dict:
    return {"command": f"{{python}} {EXTERNAL_VO} {{frames_list}} {{calib}} {{out}}"}


# What a method needs to run here; every other method must run with its defaults.
SETUP: dict[str, Callable[[Path, object], dict]] = {"precomputed": _precomputed, "external": _external}


@pytest.mark.parametrize("name", METHODS.names())
def test_method_contract(name: str, tmp_path: Path, tiny_suite: dict[str, Path]) -> None:
    root = tiny_suite[DATASET]
    seq = DATASETS.get(DATASET)(root).load(SEQUENCE)
    conf = SETUP.get(name, lambda *_: {})(tmp_path, seq)
    try:
        job = job_for(tmp_path / "record", name, conf, dataset=DATASET, root=root, sequence=SEQUENCE)
        result = execute_job(job)
    except MethodUnavailable as exc:
        pytest.skip(f"{name}: {exc}")
    assert result.state == "ok", result.message
    traj = read_estimate_trajectory(result.record_dir)
    assert traj.world_from_cam.shape == (len(seq), 4, 4)
    assert np.all(np.diff(traj.timestamps_s) > 0)
    np.testing.assert_allclose(traj.timestamps_s, seq.timestamps_s, atol=1e-9)
    record = Path(result.record_dir)
    assert len(read_tum(record / "trajectory.txt")) == int(traj.valid.sum())
    metrics = json.loads((record / "metrics.json").read_text())
    timing = json.loads((record / "timing.json").read_text())
    assert metrics["status"] == "ok" and metrics["n_frames"] == len(seq)
    assert metrics["fps"] > 0 and len(timing["per_frame_s"]) == len(seq)


@pytest.mark.parametrize("name", METHODS.names())
def test_method_declares_typed_config(name: str) -> None:
    cls = method_class(name)
    assert dataclasses.is_dataclass(cls.Config) and cls.Config.__dataclass_params__.frozen
    assert cls.__doc__, f"{name} needs a docstring saying what it is"
    if cls.uses_ground_truth:
        assert "ORACLE" in cls.__doc__, f"{name} reads ground truth: say ORACLE in its docstring"
