"""Table builders on constructed records: the paper's averaging and `--` rules."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from romeo_harness.report.tables.analysis_table import (
    build_ablation_table,
    build_depth_table,
    build_efficiency_table,
)
from romeo_harness.report.tables.layout import (
    PAPER_SUFFIX,
    TableOptions,
    mean_cell,
    published_cells,
)
from romeo_harness.report.tables.model import Cell
from romeo_harness.report.tables.published import load_paper_table
from romeo_harness.report.tables.records import RecordsError, dataset_cells
from romeo_harness.report.tables.vo_table import build_slam_table, build_vo_table


def _records(rows: list[tuple]) -> pd.DataFrame:
    """(method, dataset, sequence, status, rte, ate[, fps]) tuples -> records."""
    out = []
    for row in rows:
        method, dataset, sequence, status, rte, ate, *fps = row
        out.append({"method": method, "dataset": dataset, "sequence": sequence, "status": status,
                    "rte_rmse_m": rte, "ate_rmse_m": ate, "fps": fps[0] if fps else np.nan})
    return pd.DataFrame(out)


# Outdoor: kitti has 3 sequences, four_seasons 1, cambridge 2, so a mean over datasets
# differs from a mean over sequences.
FULL = [
    ("m", "kitti", "00", "ok", 1.0, 10.0), ("m", "kitti", "03", "ok", 2.0, 20.0),
    ("m", "kitti", "04", "ok", 3.0, 30.0),
    ("m", "four_seasons", "old_town", "ok", 10.0, 100.0),
    ("m", "cambridge", "Street", "ok", 4.0, 8.0), ("m", "cambridge", "ShopFacade", "ok", 6.0, 12.0),
    ("m", "euroc", "V1_01_easy", "ok", 0.1, 1.0),
    ("m", "eth3d", "cables", "ok", 0.2, 2.0), ("m", "eth3d", "planar", "ok", 0.4, 4.0),
    ("m", "tum_rgbd", "rgbd_dataset_freiburg1_xyz", "ok", 0.3, 3.0),
]


def test_dataset_cells_are_means_and_averages_are_over_datasets() -> None:
    table = build_vo_table(_records(FULL))
    row = table.row("m")
    assert row.cell("kitti", "rte").value == pytest.approx(2.0)
    assert row.cell("cambridge", "ate").value == pytest.approx(10.0)
    assert row.cell("outdoor", "rte").value == pytest.approx((2.0 + 10.0 + 5.0) / 3)
    assert row.cell("outdoor", "rte").value != pytest.approx(np.mean([1, 2, 3, 10, 4, 6]))
    assert row.cell("indoor", "ate").value == pytest.approx((1.0 + 3.0 + 3.0) / 3)
    assert [c.key for c in table.columns] == ["kitti", "four_seasons", "cambridge", "outdoor",
                                              "euroc", "eth3d", "tum_rgbd", "indoor"]
    assert table.columns[0].decimals == {"rte": 2, "ate": 2}
    assert table.columns[4].decimals == {"rte": 3, "ate": 3}


@pytest.mark.parametrize("bad", [("lost", 1.0, 9.0), ("failed", np.nan, np.nan),
                                 ("timeout", np.nan, np.nan), ("ok", np.nan, np.nan)])
def test_one_bad_sequence_makes_the_dataset_and_its_average_lost(bad) -> None:
    rows = [r for r in FULL if r[2] != "03"] + [("m", "kitti", "03", *bad)]
    row = build_vo_table(_records(rows)).row("m")
    for key in ("kitti", "outdoor"):
        assert row.cell(key, "rte").state == "lost" and math.isnan(row.cell(key, "rte").value)
    assert row.cell("four_seasons", "rte").state == "value"
    assert row.cell("indoor", "rte").value == pytest.approx((0.1 + 0.3 + 0.3) / 3)


def test_missing_dataset_is_na_and_lost_wins_over_missing() -> None:
    rows = [r for r in FULL if r[1] != "cambridge"]
    row = build_vo_table(_records(rows)).row("m")
    assert row.cell("cambridge", "rte").state == "missing"
    assert row.cell("outdoor", "rte").state == "missing"
    rows_lost = [r for r in rows if r[2] != "00"] + [("m", "kitti", "00", "lost", 1.0, 1.0)]
    assert build_vo_table(_records(rows_lost)).row("m").cell("outdoor", "ate").state == "lost"
    assert mean_cell([Cell(1.0, "value"), Cell(), Cell(math.nan, "lost")]).state == "lost"
    assert mean_cell([]).state == "missing"


def test_expected_sequences_make_incomplete_datasets_na() -> None:
    sequences = {"kitti": ["00", "03", "04", "05"], "eth3d": ["cables"]}
    row = build_vo_table(_records(FULL), sequences=sequences).row("m")
    assert row.cell("kitti", "rte").state == "missing"  # 05 has no record
    assert row.cell("eth3d", "rte").value == pytest.approx(0.2)  # planar is not counted
    assert row.cell("euroc", "rte").value == pytest.approx(0.1)  # no list: as recorded


def test_datasets_outside_the_layout_are_named() -> None:
    table = build_vo_table(_records([*FULL, ("m", "memory", "a", "ok", 1.0, 1.0)]))
    assert table.notes[-1] == "Not in this layout, so not shown: datasets memory."
    assert not any("Not in this layout" in n for n in build_vo_table(_records(FULL)).notes)


def test_duplicate_records_are_refused() -> None:
    with pytest.raises(RecordsError, match=r"m on kitti/00 has 2 rows; expected one record"):
        dataset_cells(_records([FULL[0], FULL[0]]))
    with pytest.raises(RecordsError, match=r"missing column\(s\) \['status'\]"):
        dataset_cells(_records(FULL).drop(columns="status"))
    bad = _records(FULL).astype({"rte_rmse_m": object})
    bad.loc[0, "rte_rmse_m"] = "fast"
    with pytest.raises(RecordsError, match=r"column 'rte_rmse_m' holds a non-number"):
        dataset_cells(bad)


def test_paper_rows_beside_ours() -> None:
    records = _records([(r[0].replace("m", "romeo_vo"), *r[1:]) for r in FULL]
                       + [("zz_mine", *r[1:]) for r in FULL])
    table = build_vo_table(records, TableOptions(with_paper=True))
    ours = [r for r in table.rows if r.source == "records"]
    paper = [r for r in table.rows if r.source == "paper"]
    assert [r.method for r in ours] == ["romeo_vo", "zz_mine"]  # the paper's order, then others
    assert [r.display for r in ours] == ["RoMeO-VO", "zz_mine"]
    assert paper[-1].display == "RoMeO-VO" + PAPER_SUFFIX
    assert [r.method for r in paper] == load_paper_table("vo_main").methods()
    # Published averages are the printed ones, not recomputed.
    assert table.row("romeo_vo", "paper").cell("outdoor", "rte").value == 10.75
    assert table.row("orb_slam3_vo", "paper").cell("outdoor", "rte").state == "lost"
    assert any("(paper): the numbers published in the paper, tab:result_VO_main" in n
               for n in table.notes)
    slam = build_slam_table(records, TableOptions(methods=["zz_mine"], with_paper=True))
    assert [r.method for r in slam.rows] == ["zz_mine", "orb_slam3", "droid_slam", "romeo_slam"]


def test_ranks_over_ours_and_paper() -> None:
    records = _records([("a", *r[1:]) for r in FULL])
    table = build_vo_table(records, TableOptions(with_paper=True))
    assert table.row("a").cell("kitti", "rte").rank == 1  # 2.00 beats RoMeO-VO's 2.71
    assert table.row("romeo_vo", "paper").cell("kitti", "rte").rank == 2
    only_paper = build_vo_table(records, TableOptions(with_paper=True, rank_sources=["paper"]))
    assert only_paper.row("a").cell("kitti", "rte").rank is None
    assert only_paper.row("romeo_vo", "paper").cell("kitti", "rte").rank == 1
    assert only_paper.row("droid_metric3d", "paper").cell("kitti", "rte").rank == 2


def test_ablation_efficiency_depth_layouts() -> None:
    rows = [("romeo_no_mvs", "kitti", "00", "ok", 3.0, 5.0, 4.0),
            ("romeo_no_mvs", "four_seasons", "old_town", "ok", 20.0, 50.0, 8.0),
            ("romeo_no_mvs", "tum_rgbd", "rgbd_dataset_freiburg1_xyz", "ok", 0.1, 0.2, 10.0),
            ("romeo_no_mvs", "tum_rgbd", "rgbd_dataset_freiburg1_desk", "ok", 0.3, 0.4, 20.0)]
    ablation = build_ablation_table(_records(rows))
    row = ablation.row("romeo_no_mvs")
    assert row.attributes == {"mono_depth": "DPT", "nat": True, "mvs": False}
    assert row.cell("mean", "rte").value == pytest.approx((3.0 + 20.0 + 0.2) / 3)
    assert [k for k, _ in ablation.attribute_columns] == ["mono_depth", "nat", "mvs"]
    efficiency = build_efficiency_table(_records(rows))
    cell = efficiency.row("romeo_no_mvs").cell("tum_rgbd", "fps")
    assert cell.value == pytest.approx(15.0) and cell.rank == 1  # higher is better
    assert [(c.key, c.metrics) for c in efficiency.columns] == [
        ("kitti", ("rte", "ate")), ("kitti", ("fps",)), ("tum_rgbd", ("rte", "ate")),
        ("tum_rgbd", ("fps",))]
    depth = build_depth_table(cells=published_cells(load_paper_table("depth_compare")),
                              options=TableOptions(with_paper=True))
    assert depth.row("romeo_no_nat_no_mvs").display == "DPT-Hybrid"
    assert depth.row("romeo_no_depth_prior").cell("kitti", "fps").rank == 1
    assert depth.row("romeo_no_nat_no_mvs").cell("tum_rgbd", "fps").rank == 2
    assert build_ablation_table(cells=published_cells(load_paper_table("ablation"))).row(
        "romeo_no_depth_prior").display == "no depth prior"
    with pytest.raises(RecordsError, match="exactly one of them"):
        build_ablation_table()


def test_published_cells_rebuild_the_means() -> None:
    spec = load_paper_table("ablation")
    table = build_ablation_table(cells=published_cells(spec))
    mean = table.row("romeo_vo").cell("mean", "rte").value
    assert mean == pytest.approx((2.71 + 19.59 + 0.067) / 3)
    assert table.row("romeo_vo").cell("kitti", "ate").value == 3.81
