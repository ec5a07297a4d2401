"""Fixtures for the report tests: real results records on the tiny synthetic suite.

``tiny_store`` runs DROID-VO and two fast baselines through the runner (the real record
files, keyframe depths and residual-flow diagnostics); ``gt_depth_record`` writes a record
with the store's own writer whose poses and keyframe depths are the ground truth, so
every exported number has an exact expected value.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from romeo_harness.core.association import interpolate_poses
from romeo_harness.core.sequence import Sequence
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import Estimate, RunStatus
from romeo_harness.run.job import single_job
from romeo_harness.run.plugins import DATASETS
from romeo_harness.run.record import RunKey, RunRecord, write_record
from romeo_harness.run.runner import execute_job

DATASET = "tum_rgbd"
SEQUENCE = "rgbd_dataset_freiburg1_synth_office"
KEYFRAMES = (0, 12, 24)


@pytest.fixture(scope="session")
def tum_root(tiny_suite: dict[str, Path]) -> Path:
    return Path(tiny_suite[DATASET])


@pytest.fixture(scope="session")
def tum_sequence(tum_root: Path) -> Sequence:
    return DATASETS.get(DATASET)(tum_root).load(SEQUENCE)


def run_into_store(store: Path, method: str, root: Path, conf: dict | None = None) -> Path:
    """Run one method on the tiny TUM sequence into ``store``; returns the record folder."""
    record = store / RunKey(method, DATASET, SEQUENCE, 0).relpath()
    job = single_job(method, conf or {}, DATASET, root, SEQUENCE, record, tag=method)
    result = execute_job(job)
    assert result.state == "ok", result.message
    return record


@pytest.fixture(scope="session")
def tiny_store(tmp_path_factory: pytest.TempPathFactory, tum_root: Path) -> Path:
    """A store with droid_vo, gt_noisy and constant_velocity on the tiny TUM sequence."""
    store = tmp_path_factory.mktemp("store")
    # The tiny sequence (60x80) moves 0.1 m: too little parallax for DROID-VO's two-view
    # start, which waits for it, and less flow than the motion filter's 19.2 px (a third
    # of the image): one keyframe, nothing to export. These tests are about the files, so
    # it starts from constant depth, as RoMeO-VO does, and keyframes every 8 px of flow.
    confs = {"droid_vo": {"engine": {"two_view_init": False, "keyframe_min_flow_px": 8.0}}}
    for method in ("droid_vo", "gt_noisy", "constant_velocity"):
        run_into_store(store, method, tum_root, confs.get(method))
    return store


def gt_poses(seq: Sequence) -> Trajectory:
    """Ground truth at the frame stamps (the TUM adapter keeps GT at its own 100 Hz)."""
    return interpolate_poses(seq.gt, seq.timestamps_s)


@pytest.fixture
def gt_depth_record(tmp_path: Path, tum_root: Path, tum_sequence: Sequence) -> Path:
    """A record whose poses are the ground truth and whose keyframe depths are the
    dataset's depth maps at image resolution, with a residual_flow_px diagnostic."""
    seq = tum_sequence
    depths = {i: seq.load_frame(i).depth_m for i in KEYFRAMES}
    residual = np.array([[1.5, 0.8, 0.5, 0.4], [1.2, 0.6, 0.45, np.nan]])
    estimate = Estimate(gt_poses(seq), RunStatus(), keyframe_depths=depths,
                        diagnostics={"residual_flow_px": residual})
    key = RunKey("gt_depth", DATASET, SEQUENCE, 0)
    config = {"method": "gt_depth", "conf": {"engine": {"grid_factor": 1, "ba_iterations": 2}},
              "dataset": DATASET, "dataset_options": {}, "device": "cpu"}
    record = RunRecord(tmp_path / "store" / key.relpath(), key, "0" * 16, RunStatus(),
                       method="gt_depth", config=config, n_frames=len(seq),
                       provenance={"dataset_root": str(tum_root)})
    return write_record(record, estimate)
