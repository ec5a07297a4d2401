"""The real-sequence table (`python -m harness table real`): rows, `--`, goals, files.

The store is made by running constant_velocity (and a method that fails) through the
runner on a generated TUM-layout sequence; the goals are checked on made-up rows.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

import romeo_harness.cli
from romeo_harness.report.tables.real_table import RealRow, evaluate_goals
from romeo_harness.run.job import single_job
from romeo_harness.run.runner import execute_job
from romeo_harness.run.store import RunKey
from tests.helpers_sequences import write_tum_layout
from tests.runner.fault_methods import SCRIPTED
from tests.tables.helpers import check_latex_structure

TEDDY = "rgbd_dataset_freiburg3_teddy"


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """constant_velocity ok on two generated sequences, a scripted method failed on one."""
    base = tmp_path_factory.mktemp("real_table")
    data, store = base / "tum", base / "store"
    runs = [("constant_velocity", "constant_velocity", {}, TEDDY),
            ("constant_velocity", "constant_velocity", {}, "rgbd_dataset_freiburg1_rpy"),
            ("raises", SCRIPTED, {"raise_at_frame": 2}, TEDDY)]
    for tag, method, conf, sequence in runs:
        if not (data / sequence).is_dir():
            write_tum_layout(data, sequence, n=20)
        record = store / RunKey(tag, "tum_rgbd", sequence, 0).relpath()
        execute_job(single_job(method, conf, "tum_rgbd", data, sequence, record, tag=tag,
                               options={"stride": 1}))
    return store


def test_the_table_has_one_row_per_sequence_and_method_and_dashes_a_failed_run(store, tmp_path):
    out = tmp_path / "out"
    assert romeo_harness.cli.main(["table", "real", "--records", str(store), "--out", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["real.csv", "real.md", "real.provenance.json", "real.tex"]
    rows = list(csv.DictReader((out / "real.csv").open()))
    assert [(r["sequence"], r["method"], r["status"]) for r in rows] == [
        ("rgbd_dataset_freiburg1_rpy", "constant_velocity", "ok"),
        (TEDDY, "constant_velocity", "ok"), (TEDDY, "raises", "failed")]
    ok, failed = rows[1], rows[2]
    assert float(ok["rte_pct"]) == pytest.approx(100 * float(ok["rte_m"]) / float(ok["path_m"]))
    assert float(ok["ate_over_rte"]) == pytest.approx(float(ok["ate_m"]) / float(ok["rte_m"]))
    assert float(ok["rpe_trans_m"]) > 0 and float(ok["fps"]) > 0 and ok["frames"] == "20"
    assert failed["rte_m"] == failed["fps"] == "" and failed["path_m"] == ok["path_m"]
    md = (out / "real.md").read_text()
    failed_line = next(line for line in md.splitlines() if "| raises |" in line)
    assert failed_line.strip("| ").split(" | ")[5:] == ["--"] * 8
    assert "## Goals" in md and "\nProtocol:\n" in md and "\nProvenance:\n" in md
    assert "**not evaluated** (no DROID-VO record on kitti/00)" in md
    assert "failures: a row whose run lost track, failed or timed out is `--`" in md
    assert check_latex_structure((out / "real.tex").read_text()) == 1 + len(rows)
    sidecar = json.loads((out / "real.provenance.json").read_text())
    assert sidecar["provenance"]["command"].startswith("python -m harness table real")
    assert [g["verdict"] for g in sidecar["goals"]] == ["not evaluated", "not evaluated"]


def _row(method: str, sequence: tuple[str, str], rte_m: float, path_m: float = 100.0,
         ate_m: float | None = None, status: str = "ok", plugin: str = "droid_vo",
         sensor: bool = False, oracle: bool = False) -> RealRow:
    ate = ate_m if ate_m is not None else 2 * rte_m
    values = {"path_m": path_m, "rte_m": rte_m, "rte_pct": 100 * rte_m / path_m, "ate_m": ate,
              "ate_over_rte": ate / rte_m}
    if status != "ok":
        values = {"path_m": path_m, **{k: math.nan for k in ("rte_m", "rte_pct", "ate_m", "ate_over_rte")}}
    return RealRow(*sequence, method, method, plugin, status, 150, values, oracle=oracle,
                   sensor_depth=sensor)


KITTI, TEDDY_KEY = ("kitti", "00"), ("tum_rgbd", TEDDY)


def test_the_kitti_goal_takes_the_best_non_oracle_droid_vo_configuration():
    rows = [_row("droid_vo", KITTI, 3.0), _row("droid_vo_xfeat", KITTI, 1.5),
            _row("droid_vo_oracle_flow", KITTI, 0.1, oracle=True),
            _row("constant_velocity", KITTI, 0.5, plugin="constant_velocity")]
    kitti = evaluate_goals(rows)[0]
    assert kitti.verdict == "met"
    assert kitti.figures.startswith("best droid_vo_xfeat 1.50 %; droid_vo: RTE 3.0000 m = 3.00 %")
    rows[1] = _row("droid_vo_xfeat", KITTI, 1.5, status="lost")
    kitti = evaluate_goals(rows)[0]
    assert kitti.verdict == "not met" and "droid_vo_xfeat: lost" in kitti.figures
    assert kitti.line().startswith("KITTI 00: RTE at most 2 % of the path for the best "
                                   "non-oracle DROID-VO configuration: **not met** (best droid_vo 3.00 %")


def test_the_teddy_goal_needs_metric_scale_and_a_lower_rte_than_droid_vo():
    droid = [_row("droid_vo", TEDDY_KEY, 0.010, 1.78), _row("droid_vo_xfeat", TEDDY_KEY, 0.050, 1.78)]
    good = _row("romeo_vo_sensor", TEDDY_KEY, 0.008, 1.78, ate_m=0.0096, plugin="romeo_vo", sensor=True)
    teddy = evaluate_goals([*droid, good])[1]
    assert teddy.verdict == "met"
    assert teddy.figures == ("romeo_vo_sensor: ATE/RTE 1.200 (goal <= 1.3), RTE 0.0080 m vs "
                             "droid_vo 0.0100 m")
    off_scale = _row("romeo_vo_sensor", TEDDY_KEY, 0.008, 1.78, ate_m=0.012, plugin="romeo_vo", sensor=True)
    assert evaluate_goals([*droid, off_scale])[1].verdict == "not met"
    worse = _row("romeo_vo_sensor", TEDDY_KEY, 0.011, 1.78, ate_m=0.012, plugin="romeo_vo", sensor=True)
    assert evaluate_goals([*droid, worse])[1].verdict == "not met"
    failed = _row("romeo_vo_sensor", TEDDY_KEY, 0.008, 1.78, status="failed", plugin="romeo_vo", sensor=True)
    assert evaluate_goals([*droid, failed])[1].figures == "romeo_vo_sensor: failed"
    assert evaluate_goals(droid)[1].verdict == "not evaluated"


def test_a_published_rgbd_trajectory_is_marked_and_shows_no_fps(tmp_path):
    """A precomputed record declaring RGB-D input: its row says [RGB-D] and has no FPS (the
    number would be the file's reading); its accuracy is scored like any other row's."""
    data, store, sequence = tmp_path / "tum", tmp_path / "store", "rgbd_dataset_freiburg1_rpy"
    write_tum_layout(data, sequence, n=20)
    conf = {"root": str(data), "path": "{sequence}/groundtruth.txt", "sensor": "rgbd"}
    record = store / RunKey("dvo_rgbd_published", "tum_rgbd", sequence, 0).relpath()
    execute_job(single_job("precomputed", conf, "tum_rgbd", data, sequence, record,
                           tag="dvo_rgbd_published", options={"stride": 1}))
    out = tmp_path / "out"
    assert romeo_harness.cli.main(["table", "real", "--records", str(store), "--out", str(out)]) == 0
    [row] = list(csv.DictReader((out / "real.csv").open()))
    assert row["status"] == "ok" and float(row["rte_m"]) < 1e-6 and row["fps"] == ""
    md = (out / "real.md").read_text()
    assert "| DVO (published estimate) [RGB-D] | ok |" in md
    assert "- DVO (published estimate) [RGB-D]: an RGB-D method (colour and depth images in)" in md
