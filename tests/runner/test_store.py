"""Results store: atomic records, completeness marker, config refusal, trial medians."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from romeo_harness.methods.base import RunStatus
from romeo_harness.run.record import RunRecord, write_record
from romeo_harness.run.store import (
    MARKER,
    ConfigMismatch,
    ResultsStore,
    RunKey,
    atomic_write_json,
    check_same_config,
    format_summary,
    read_run,
    summarize,
)


def _write(record: Path, chash: str = "h1", state: str = "ok") -> None:
    write_record(RunRecord(record, RunKey("m", "d", "s", 0), chash, RunStatus(state),
                           config={"conf": {"sigma": 1}}, metrics={"ate_rmse_m": 0.5}))


def test_layout_and_marker(tmp_path: Path) -> None:
    store = ResultsStore(tmp_path)
    key = RunKey("gt_noisy", "kitti", "05", 2)
    assert store.record_dir(key) == tmp_path / "runs" / "kitti" / "05" / "gt_noisy" / "trial_2"
    record = store.record_dir(key)
    atomic_write_json(record / "metrics.json", {"x": 1})
    assert read_run(record) is None  # no marker yet: an unfinished record
    _write(record)
    assert read_run(record).config_hash == "h1"
    expected = [MARKER, "metrics.json", "provenance.json", "timing.json"]
    assert sorted(p.name for p in record.iterdir()) == sorted(expected)
    assert list(store.completed()) == [record]


def test_atomic_json_never_writes_nan(tmp_path: Path) -> None:
    atomic_write_json(tmp_path / "m.json", {"a": float("nan"), "b": np.float32(1.5), "c": np.int64(3)})
    assert json.loads((tmp_path / "m.json").read_text()) == {"a": None, "b": 1.5, "c": 3}
    assert [p.name for p in tmp_path.iterdir()] == ["m.json"]  # no temporary left behind


def test_different_config_under_same_key_is_refused(tmp_path: Path) -> None:
    _write(tmp_path)
    check_same_config(tmp_path, "h1", {"conf": {"sigma": 1}})
    with pytest.raises(ConfigMismatch, match=r"conf.sigma: 1 \(stored\) vs 2 \(now\).*own method tag"):
        check_same_config(tmp_path, "h2", {"conf": {"sigma": 2}})


def test_summary_medians_over_ok_trials() -> None:
    table = pd.DataFrame(
        [{"method": "m", "dataset": "d", "sequence": "s", "trial": k, "status": st, "ate_rmse_m": v}
         for k, (st, v) in enumerate([("ok", 1.0), ("ok", 3.0), ("ok", 2.0), ("lost", np.nan)])]
        + [{"method": "f", "dataset": "d", "sequence": "s", "trial": 0, "status": "failed",
            "ate_rmse_m": np.nan}]
    )
    summary = summarize(table, ["ate_rmse_m"]).set_index("method")
    assert summary.loc["m", "ate_rmse_m"] == 2.0 and summary.loc["m", "n_ok"] == 3
    assert summary.loc["m", "status"] == "lost" and np.isnan(summary.loc["f", "ate_rmse_m"])
    text = format_summary(summary.reset_index(), ["ate_rmse_m"])
    assert "f       d        s         failed  0/1  --" in text
