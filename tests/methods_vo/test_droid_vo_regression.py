"""CI accuracy gate for DROID-VO (classical flow) on tiny rendered sequences.

Bounds are the RTE measured when the gate was last set, with a 50 % margin, so accuracy
cannot silently drop while small numeric differences between machines pass: 0.0209 m on
TUM, 0.0156 m on ETH3D, 0.0959 m on EuRoC (Cauchy kernel, DIS "medium" read at the grid's
pixels, constant-velocity start; before them 0.0131, 0.0668 and 0.2148 m). The tiny
sequences are short (0.1-1 m of path), so these bound regressions, not accuracy: accuracy
is measured on the bench suite.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from romeo_harness.run.runner import execute_job
from tests.helpers_sequences import job_for

CASES = [
    ("tum_rgbd", "rgbd_dataset_freiburg1_synth_office", 0.031),
    ("eth3d", "synth_lab", 0.023),
    ("euroc", "V9_01_synth", 0.144),
]


@pytest.mark.parametrize("dataset,sequence,max_rte_m", CASES, ids=[c[0] for c in CASES])
def test_droid_vo_rte_bound(tiny_suite, tmp_path: Path, dataset: str, sequence: str, max_rte_m: float) -> None:
    job = job_for(tmp_path / "rec", "droid_vo", {}, dataset=dataset, root=tiny_suite[dataset], sequence=sequence)
    result = execute_job(job)
    assert result.state == "ok", result.message
    metrics = json.loads((Path(result.record_dir) / "metrics.json").read_text())
    assert metrics["tracking_rate_pct"] == 100.0
    assert metrics["rte_rmse_m"] <= max_rte_m, metrics["rte_rmse_m"]
