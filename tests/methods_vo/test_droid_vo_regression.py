"""CI accuracy gate for DROID-VO (classical flow) on tiny rendered sequences.

Bounds are the RTE measured when the gate was last set, with a 50 % margin, so accuracy
cannot silently drop while small numeric differences between machines pass: 0.0158 m on
TUM, 0.0308 m on ETH3D, 0.0620 m on EuRoC (the two-view start by MAGSAC++, waiting for
parallax; before it 0.0209, 0.0156 and 0.0959 m). The tiny sequences are short (32 frames
at 60x96-class, 0.1-1 m of path): the monocular start never gets its parallax there, so
every frame is tracked against the first keyframe at constant depth, and these bound
regressions of the run path, not accuracy.
Accuracy is gated by tests/methods_vo/test_ladder_rungs.py on larger renders and measured
on the bench suite.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from romeo_harness.run.runner import execute_job
from tests.helpers_sequences import job_for

CASES = [
    ("tum_rgbd", "rgbd_dataset_freiburg1_synth_office", 0.024),
    ("eth3d", "synth_lab", 0.048),
    ("euroc", "V9_01_synth", 0.093),
]


@pytest.mark.parametrize("dataset,sequence,max_rte_m", CASES, ids=[c[0] for c in CASES])
def test_droid_vo_rte_bound(tiny_suite, tmp_path: Path, dataset: str, sequence: str, max_rte_m: float) -> None:
    job = job_for(tmp_path / "rec", "droid_vo", {}, dataset=dataset, root=tiny_suite[dataset], sequence=sequence)
    result = execute_job(job)
    assert result.state == "ok", result.message
    metrics = json.loads((Path(result.record_dir) / "metrics.json").read_text())
    assert metrics["tracking_rate_pct"] == 100.0
    assert metrics["rte_rmse_m"] <= max_rte_m, metrics["rte_rmse_m"]
