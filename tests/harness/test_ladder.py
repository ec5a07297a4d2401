"""The correctness ladder's scoring and table (harness/bench/ladder.py), on made-up scores."""

import numpy as np

from romeo_harness.bench.ladder import Score, render, scale_drift


def test_scale_drift_is_the_ratio_of_the_thirds_scales():
    t = np.linspace(0, 1, 90)
    ref = np.stack([10 * t, np.sin(3 * t), np.cos(2 * t)], -1)
    est = ref.copy()
    assert scale_drift(ref, est) < 1e-9
    est[60:] = ref[60] + 0.5 * (ref[60:] - ref[60])  # the last third at half the scale
    assert abs(scale_drift(ref, est) - 1.0) < 1e-6  # s_last / s_first = 2: |2 - 1| = 1


def _score(sequence, rte_pct, drift_pct=0.0, status="ok"):
    return Score("kitti", sequence, status, None, 100.0, rte_pct, rte_pct, drift_pct, 1.0)


def test_render_counts_goals_and_names_the_worst_sequence():
    rows = [("oracle-exact", _score("90", 0.05)), ("oracle-exact", _score("91", 0.5)),
            ("dis", _score("90", 0.8)), ("dis", _score("91", 3.0)),
            ("constant_velocity", _score("90", 2.0)), ("constant_velocity", _score("91", 2.5))]
    table = render(rows, jobs=2)
    exact = next(line for line in table.splitlines() if line.startswith("| oracle-exact |"))
    assert "| 1 of 2 | kitti/91 (ok) | 0.500 |" in exact
    dis = next(line for line in table.splitlines() if line.startswith("| dis |"))
    assert "| 1 of 2 | kitti/91 (ok) | 3.000 |" in dis  # 91 loses to constant_velocity
    assert "2 sequence(s) at a time" in table


def test_the_blind_baseline_runs_with_the_projects_per_dataset_config():
    """The ladder's constant_velocity is the one the VO tables run: a car on KITTI."""
    from romeo_harness.bench.ladder import RUNGS, rung_conf

    method, conf, _, _ = RUNGS["constant_velocity"]
    assert rung_conf(method, conf, "kitti", {})["speed_mps"] == 10.0
    assert rung_conf(method, conf, "tum_rgbd", {})["speed_mps"] == 1.0
    droid = rung_conf("droid_vo", {"flow": {"model": "dis"}}, "kitti", {"engine": {"window": 8}})
    assert droid == {"flow": {"model": "dis"}, "engine": {"window": 8}}
