"""The stability report (harness/bench/stability.py), on made-up per-sequence tables."""

import numpy as np
import pandas as pd

from romeo_harness.bench.stability import relative_change, render


def _table(rows):
    frame = pd.DataFrame(rows, columns=["method", "dataset", "sequence", "rte_rmse_m", "ate_rmse_m"])
    return frame.set_index(["method", "dataset", "sequence"]).sort_index()


BASE = [("droid_vo", "kitti", "90", 1.0, 50.0), ("droid_vo", "kitti", "91", 2.0, 60.0),
        ("droid_vo", "tum_rgbd", "desk", 0.002, 0.2)]
STORES = {"threads-1": ("outputs/stability/threads-1", "numpy: Haswell"),
          "threads-2": ("outputs/stability/threads-2", "numpy: Haswell")}


def test_a_cell_is_the_mean_of_its_sequences_and_the_goal_is_five_percent():
    # kitti/91 RTE 2.0 -> 2.3: the KITTI cell's mean RTE goes 1.5 -> 1.65, a 10 % change
    other = [BASE[0], ("droid_vo", "kitti", "91", 2.3, 60.0), BASE[2]]
    text = render({"threads-1": _table(BASE), "threads-2": _table(other)}, STORES)
    assert "Largest change of a table cell against threads-1: 10.000 % (threads-2, droid_vo on kitti, RTE); goal NOT met." in text
    assert "| droid_vo | kitti | 1.50000 | 1.65000 | 55.00000 | 55.00000 | 10.000 % |" in text
    small = [BASE[0], ("droid_vo", "kitti", "91", 2.03, 60.0), BASE[2]]
    assert "goal met" in render({"threads-1": _table(BASE), "threads-2": _table(small)}, STORES)


def test_a_run_lost_under_one_setting_only_fails_the_goal():
    other = [BASE[0], ("droid_vo", "kitti", "91", np.nan, np.nan), BASE[2]]
    text = render({"threads-1": _table(BASE), "threads-2": _table(other)}, STORES)
    assert "lost under one setting only" in text and "goal NOT met" in text
    assert "| droid_vo | kitti | 1.50000 | -- |" in text  # the table's rule: lost anywhere, `--`


def test_relative_change_counts_two_losses_as_agreement():
    assert relative_change(np.nan, np.nan) == 0.0
    assert abs(relative_change(2.0, 2.1) - 0.05) < 1e-12
    assert np.isinf(relative_change(1.0, np.nan))
