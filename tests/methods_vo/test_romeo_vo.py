"""RoMeO-VO end to end on tiny rendered sequences: metric scale without alignment, the
priors named in the record, every variant config valid, and clear failures."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from romeo_harness.run.experiment import method_entry
from romeo_harness.run.job import resolve_method_conf
from romeo_harness.run.runner import execute_job
from tests.helpers_sequences import job_for

REPO = Path(__file__).resolve().parents[2]
METHOD_CONFIGS = sorted((REPO / "configs" / "methods").glob("*.yaml"))


@pytest.mark.parametrize("path", METHOD_CONFIGS, ids=[p.stem for p in METHOD_CONFIGS])
def test_every_method_config_resolves(path: Path) -> None:
    entry = method_entry(str(path), [path.parent])
    resolved = resolve_method_conf(entry.method, entry.conf)
    assert isinstance(resolved, dict)


def _run(tmp_path, tiny_suite, method: str, conf: dict | None = None, dataset="euroc",
         sequence="V9_01_synth"):
    """EuRoC's tiny sequence: 1 m of path (the others move 0.1-0.3 m, too little parallax
    for any scale to be observable)."""
    job = job_for(tmp_path / method, method, conf or {}, dataset=dataset,
                  root=tiny_suite[dataset], sequence=sequence)
    result = execute_job(job)
    return result, Path(result.record_dir)


def test_romeo_vo_recovers_metric_scale_and_names_its_prior(tiny_suite, tmp_path: Path) -> None:
    result, record = _run(tmp_path, tiny_suite, "romeo_vo")
    assert result.state == "ok", result.message
    metrics = json.loads((record / "metrics.json").read_text())
    # Metric: the Sim(3) fit needs little scale correction (measured 0.875; DROID-VO: 4.17),
    # so ATE (no scale) stays close to RTE (measured 0.095 / 0.085 m).
    assert 0.75 < metrics["sim3_scale"] < 1.33, metrics["sim3_scale"]
    assert metrics["ate_rmse_m"] <= 1.3 * metrics["rte_rmse_m"]
    priors = (record / "logs" / "priors.txt").read_text()
    assert "ORACLE" in priors and "mono_prior" in priors and "plane_sweep" in priors
    diagnostics = np.load(record / "diagnostics.npz")
    assert diagnostics["guidance_frames"].size == diagnostics["residual_flow_px"].shape[0]


def test_romeo_without_weights_or_fallback_fails_with_a_clear_message(tiny_suite, tmp_path: Path) -> None:
    result, _ = _run(tmp_path, tiny_suite, "romeo_vo", {"oracle_fallback": False,
                                                        "mono": {"weights": str(tmp_path / "nowhere")}})
    assert result.state == "failed"
    assert "weights" in result.message and "nowhere" in result.message


def test_romeo_slam_runs_a_global_ba_over_all_keyframes(tiny_suite, tmp_path: Path) -> None:
    # 32 frames of 0.27 m give two keyframes at the default motion filter; half of it
    # gives the global BA a graph to optimise (the test is about its mechanics).
    result, record = _run(tmp_path, tiny_suite, "romeo_vo",
                          {"global_ba": {"enabled": True},
                           "engine": {"keyframe_min_parallax_px": 4.0, "keyframe_min_flow_px": 9.6}},
                          dataset="eth3d", sequence="synth_lab")
    assert result.state == "ok", result.message
    diagnostics = np.load(record / "diagnostics.npz")
    assert diagnostics["global_ba_keyframes"][0] >= 3
    assert diagnostics["global_ba_temporal_edges"][0] > 0
    keyframes = np.load(record / "keyframes.npz")
    assert len(keyframes.files) >= diagnostics["global_ba_keyframes"][0]  # archived depths kept


def test_romeo_vo_fast_runs_at_the_reduced_resolution(tiny_suite, tmp_path: Path) -> None:
    full, full_record = _run(tmp_path / "full", tiny_suite, "romeo_vo", {"guidance": {"use_mvs": False}})
    fast, fast_record = _run(tmp_path / "fast", tiny_suite, "romeo_vo",
                             {"guidance": {"use_mvs": False}, "resize": 0.8})
    assert full.state == fast.state == "ok", (full.message, fast.message)
    grid = next(iter(np.load(full_record / "keyframes.npz").values())).shape
    grid_fast = next(iter(np.load(fast_record / "keyframes.npz").values())).shape
    # The tiny EuRoC frames are 64x100: 0.8x gives 51x80, cropped to 48x80 -> a 6x10 grid.
    assert grid == (8, 12) and grid_fast == (6, 10)
