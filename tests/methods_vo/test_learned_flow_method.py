"""DROID-VO with the learned flow: random weights say so in the record; missing weights
are refused with a message saying where to put them."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from romeo_harness.run.runner import execute_job
from tests.helpers_sequences import job_for


def _run(tmp_path: Path, tiny_suite, weights):
    conf = {"flow": {"model": "learned", "learned": {"weights": weights}}}
    job = job_for(tmp_path / "rec", "droid_vo", conf, dataset="tum_rgbd", root=tiny_suite["tum_rgbd"],
                  sequence="rgbd_dataset_freiburg1_synth_office", options={"max_frames": 12})
    result = execute_job(job)
    return result, Path(result.record_dir)


def test_random_weights_are_labelled_not_droid(tiny_suite, tmp_path: Path) -> None:
    result, record = _run(tmp_path, tiny_suite, None)
    assert result.state in ("ok", "lost"), result.message
    assert "NOT DROID's" in (record / "logs" / "learned_flow.txt").read_text()
    assert np.load(record / "diagnostics.npz")["learned_flow_trained"][0] == 0


def test_missing_weights_are_refused_with_where_to_put_them(tiny_suite, tmp_path: Path) -> None:
    result, _ = _run(tmp_path, tiny_suite, str(tmp_path / "weights" / "droid.pth"))
    assert result.state == "failed"
    assert "droid.pth" in result.message
