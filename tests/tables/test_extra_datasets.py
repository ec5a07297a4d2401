"""A registered dataset the paper does not evaluate: its own column in the VO table,
after the paper's, in no average; the subset tables (ablation, ...) only name it."""

from __future__ import annotations

import pandas as pd
import pytest

from romeo_harness.report.tables.analysis_table import build_ablation_table
from romeo_harness.report.tables.extra_datasets import extra_dataset_columns
from romeo_harness.report.tables.layout import TableOptions, table_columns
from romeo_harness.report.tables.published import load_paper_table
from romeo_harness.report.tables.vo_table import build_vo_table
from tests.helpers_sequences import TINY_TUM


@pytest.fixture
def seventh(tmp_path, monkeypatch) -> str:
    """``tiny_tum`` registered by a working directory's configs/datasets YAML."""
    path = tmp_path / "configs" / "datasets" / "tiny_tum.yaml"
    path.parent.mkdir(parents=True)
    path.write_text(f"adapter: {TINY_TUM}\n")
    monkeypatch.chdir(tmp_path)
    return "tiny_tum"


def _records(rows: list[tuple[str, str, str, float, float]]) -> pd.DataFrame:
    return pd.DataFrame([{"method": m, "dataset": d, "sequence": s, "status": "ok",
                          "rte_rmse_m": rte, "ate_rmse_m": ate, "fps": 10.0}
                         for m, d, s, rte, ate in rows])


def test_vo_table_gets_a_column_in_no_average(seventh):
    records = _records([("mine", "kitti", "00", 2.0, 3.0), ("mine", seventh, "seq0", 0.5, 0.25)])
    table = build_vo_table(records, TableOptions(with_paper=True))
    extra = table.columns[-1]
    assert (extra.key, extra.label, extra.metrics, extra.mean_of) == (
        seventh, seventh, ("rte", "ate"), ())  # TinyTum has no display_name: its key
    assert all(seventh not in c.mean_of for c in table.columns)
    assert [c.key for c in table.columns[:-1]] == [c.key for c in load_paper_table("vo_main").columns]
    assert table.row("mine").cell(seventh, "ate").value == 0.25
    assert table.row("mine").cell("outdoor", "rte").state == "missing"  # 4Seasons etc. absent
    assert table.row("romeo_vo", "paper").cell(seventh, "rte").state == "missing"
    assert any(n.startswith(f"Not evaluated in the paper: {seventh} ({seventh})")
               for n in table.notes)


def test_subset_tables_only_name_it(seventh):
    records = _records([("mine", "kitti", "00", 2.0, 3.0), ("mine", seventh, "seq0", 0.5, 0.25)])
    table = build_ablation_table(records)
    assert seventh not in {c.key for c in table.columns}
    assert table.notes[-1] == f"Not in this layout, so not shown: datasets {seventh}."


def test_one_column_per_metric_group_at_the_layout_decimals(seventh):
    columns = table_columns(load_paper_table("efficiency"))
    extra = extra_dataset_columns(columns, ["kitti", seventh, "not_registered"])
    assert [(c.key, c.metrics) for c in extra] == [(seventh, ("rte", "ate")), (seventh, ("fps",))]
    for column in extra:
        for metric in column.metrics:
            assert column.decimals[metric] == max(c.decimals[metric] for c in columns
                                                  if metric in c.metrics)
