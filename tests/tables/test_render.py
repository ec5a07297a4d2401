"""Renderers on a constructed table: marks (ties too), `--` and n/a, LaTeX structure,
CSV round trip, provenance in every format."""

from __future__ import annotations

import io
import json
import math

import pandas as pd
import pytest

from romeo_harness.report.tables.layout import TableOptions
from romeo_harness.report.tables.model import Cell, Table, TableColumn, TableRow, rank_rows
from romeo_harness.report.tables.paper_records import paper_records
from romeo_harness.report.tables.render import (
    RenderError,
    csv_columns,
    render_csv,
    render_latex,
    render_markdown,
    render_sidecar,
    tex_escape,
    write_table,
)
from romeo_harness.report.tables.vo_table import build_vo_table
from tests.tables.helpers import check_latex_structure

COLUMNS = (
    TableColumn("kitti", "KITTI Odometry", ("rte", "ate"), {"rte": 2, "ate": 2}, "Outdoor"),
    TableColumn("outdoor", "Avg error", ("rte", "ate"), {"rte": 2, "ate": 2}, "Outdoor",
                ("kitti",)),
    TableColumn("euroc", "EuRoC", ("rte", "ate"), {"rte": 3, "ate": 3}, "Indoor"),
    TableColumn("euroc", "EuRoC", ("fps",), {"fps": 1}, "Indoor"),
)
PROVENANCE = {"git_commit": "0123abc", "configs": {"vo": "configs/experiments/vo.yaml"},
              "alignment": "se3, sim3", "packages": {"numpy": "2.4.6"}, "machine": "x86_64"}


def _v(x: float) -> Cell:
    return Cell(x, "value")


LOST, MISSING = Cell(math.nan, "lost"), Cell()


def _row(method: str, source: str, kitti, outdoor, euroc, fps, attrs=None) -> TableRow:
    cells = {("kitti", "rte"): kitti[0], ("kitti", "ate"): kitti[1],
             ("outdoor", "rte"): outdoor[0], ("outdoor", "ate"): outdoor[1],
             ("euroc", "rte"): euroc[0], ("euroc", "ate"): euroc[1], ("euroc", "fps"): fps}
    return TableRow(method, method.replace("_", " ").title(), source, cells, attrs or {})


@pytest.fixture
def table() -> Table:
    rows = [
        # kitti rte: 1.00 and 1.004 tie as printed (both bold), 2.00 is second.
        _row("a", "records", (_v(1.0), _v(5.0)), (_v(1.0), _v(5.0)), (_v(0.1), _v(0.2)), _v(9.0),
             {"nat": True}),
        _row("b", "records", (_v(1.004), LOST), (LOST, LOST), (_v(0.1004), _v(0.3)), _v(9.04)),
        _row("c", "records", (_v(2.0), _v(4.0)), (_v(2.0), _v(4.0)), (LOST, LOST), _v(3.0)),
        _row("d_x", "paper", (_v(3.0), _v(4.0)), (_v(3.0), _v(4.0)), (MISSING, MISSING), MISSING),
    ]
    return Table("demo", "Demo table", "A constructed table.", COLUMNS,
                 rank_rows(rows, COLUMNS), (("nat", "NAT"),),
                 ("Cells: RTE/ATE (m).",), PROVENANCE)


def test_ranks_with_ties(table) -> None:
    rank = {(r.method, k, m): r.cell(k, m).rank for r in table.rows for k, m in table.cell_keys()}
    assert [rank[(m, "kitti", "rte")] for m in "abc"] + [rank[("d_x", "kitti", "rte")]] == \
        [1, 1, 2, None]
    # ate: 4.0 twice (c, d_x) best, 5.0 second, the lost one unranked.
    assert [rank[(m, "kitti", "ate")] for m in ("a", "b", "c", "d_x")] == [2, None, 1, 1]
    # euroc rte at 3 decimals: 0.100 ties 0.1004; no second value; lost/missing unranked.
    assert [rank[(m, "euroc", "rte")] for m in ("a", "b", "c", "d_x")] == [1, 1, None, None]
    # fps: higher is better, 9.0 ties 9.04 at one decimal.
    assert [rank[(m, "euroc", "fps")] for m in ("a", "b", "c", "d_x")] == [1, 1, 2, None]


def test_markdown(table) -> None:
    text = render_markdown(table)
    lines = text.splitlines()
    assert lines[0] == "# Demo table"
    header = next(line for line in lines if line.startswith("| Method"))
    assert header == ("| Method | NAT | KITTI Odometry | Avg error | EuRoC RTE/ATE | EuRoC FPS |")
    assert ("| A | ✓ | **1.00**/<u>5.00</u> | **1.00**/<u>5.00</u> | **0.100**/**0.200** "
            "| **9.0** |") in lines
    assert "| B |  | **1.00**/-- | -- | **0.100**/<u>0.300</u> | **9.0** |" in lines
    assert "| C |  | <u>2.00</u>/**4.00** | <u>2.00</u>/**4.00** | -- | <u>3.0</u> |" in lines
    assert "| D X |  | 3.00/**4.00** | 3.00/**4.00** | n/a | n/a |" in lines
    assert "- Cells: RTE/ATE (m)." in lines
    assert "- git_commit: 0123abc" in lines and "- configs.vo: configs/experiments/vo.yaml" in lines
    assert "- packages.numpy: 2.4.6" in lines


def test_latex(table) -> None:
    text = render_latex(table)
    assert check_latex_structure(text) == 3 + 4  # group, label, metric headers; four rows
    assert r"\textbf{1.00}/\underline{5.00}" in text
    assert r"\underline{2.00}/\textbf{4.00}" in text
    assert r"B &  & \textbf{1.00}/-- & -- & \textbf{0.100}/\underline{0.300} & \textbf{9.0} \\" \
        in text
    assert r"A & \checkmark{} &" in text
    assert r"& \multicolumn{2}{c}{Outdoor} & \multicolumn{2}{c}{Indoor} \\" in text
    assert r"\cmidrule(lr){3-4} \cmidrule(lr){5-6}" in text
    assert r"\cmidrule(lr){5-6}" in text.splitlines()[text.splitlines().index(
        r"     &  & KITTI Odometry & Avg error & \multicolumn{2}{c}{EuRoC} \\") + 1]
    assert r"& \multicolumn{2}{c}{EuRoC} \\" in text  # the two EuRoC columns share a label
    assert "Method & NAT & RTE/ATE & RTE/ATE & RTE/ATE & FPS" in text
    lines = text.splitlines()
    assert lines.index(r"    \midrule", lines.index(r"    \midrule") + 1) > 0  # paper block
    assert "%   git_commit: 0123abc" in lines and "%   alignment: se3, sim3" in lines
    assert "% note: Cells: RTE/ATE (m)." in lines
    assert r"\label{tab:harness_demo}" in text


def test_tex_escape() -> None:
    assert tex_escape("no NAT & no MVS") == r"no NAT \& no MVS"
    assert tex_escape("DPT → Metric3D") == r"DPT $\rightarrow$ Metric3D"
    assert tex_escape("constant_velocity 100% {x}") == r"constant\_velocity 100\% \{x\}"


def test_csv_round_trip(table) -> None:
    text = render_csv(table)
    frame = pd.read_csv(io.StringIO(text))
    assert list(frame.columns) == csv_columns(table)
    assert list(frame["method"]) == ["a", "b", "c", "d_x"]
    assert list(frame["source"]) == ["records", "records", "records", "paper"]
    assert list(frame["nat"].fillna("")) == [True, "", "", ""]
    for i, row in enumerate(table.rows):
        for key, metric in table.cell_keys():
            cell, value = row.cell(key, metric), frame.loc[i, f"{key}_{metric}"]
            flag = frame.loc[i, f"{key}_{metric}_flag"]
            if cell.has_value:
                assert value == cell.value  # full precision, not the printed rounding
            else:
                assert pd.isna(value) and flag == cell.state
            if cell.rank:
                assert flag == {1: "best", 2: "second"}[cell.rank]
    assert frame.loc[1, "kitti_rte"] == 1.004 and frame.loc[1, "kitti_ate_flag"] == "lost"
    sidecar = json.loads(render_sidecar(table))
    assert sidecar["provenance"] == PROVENANCE
    assert [c["csv"] for c in sidecar["columns"]] == [c for c in csv_columns(table)[4::2]]
    assert sidecar["columns"][-1] == {"csv": "euroc_fps", "column": "EuRoC", "group": "Indoor",
                                      "metric": "fps", "unit": "frames/s", "higher_is_better": True,
                                      "decimals": 1, "mean_of": []}


def test_write_table(tmp_path, table) -> None:
    paths = write_table(table, tmp_path / "out", "demo_table")
    assert [p.name for p in paths] == ["demo_table.md", "demo_table.tex", "demo_table.csv",
                                       "demo_table.provenance.json"]
    assert paths[0].read_text() == render_markdown(table)
    assert write_table(table, tmp_path / "csv", formats=["csv"])[0].name == "demo.csv"
    with pytest.raises(RenderError, match=r"unknown table format 'html'"):
        write_table(table, tmp_path, formats=["html"])


def test_paper_vo_table_renders(tmp_path) -> None:
    table = build_vo_table(paper_records(), TableOptions(
        methods=["orb_slam3_vo", "romeo_vo"], with_paper=True, provenance=PROVENANCE))
    tex = render_latex(table)
    assert check_latex_structure(tex) == 2 + 2 + 9  # headers, ours, all published rows
    assert r"RoMeO-VO (paper) & \textbf{2.71}/\textbf{3.81} &" in tex
    md = render_markdown(table)
    # Best KITTI RTE 2.71 (ours and published), second DROID-Metric3d's 3.95.
    assert "| ORB-SLAM3 (VO) | 29.10/162.56 | -- | -- | -- | 0.488/1.677 | -- | -- | -- |" in md
    assert "| DROID-Metric3d (paper) | <u>3.95</u>/5.57 |" in md
    assert "| RoMeO-VO | **2.71**/<u>3.82</u> |" in md
