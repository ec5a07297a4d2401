"""The main VO and SLAM tables regenerated from the paper's appendix by the builders, and
every place where the paper's numbers disagree, asserted against
configs/paper/discrepancies.yaml (no silent pass, no silent fail)."""

from __future__ import annotations

import math
import shutil

import pytest

from romeo_harness.report.tables.consistency import (
    CHECKS,
    Discrepancy,
    check_paper,
    compare_with_known,
    half_unit,
    load_known_discrepancies,
    paper_discrepancies,
    regenerate_main_tables,
    within_rounding,
)
from romeo_harness.report.tables.paper_model import PaperTableError
from romeo_harness.report.tables.paper_records import published_frame
from romeo_harness.report.tables.published import DISCREPANCIES_FILE, PAPER_DIR, load_paper_tables


@pytest.fixture(scope="module")
def tables():
    return load_paper_tables()


@pytest.fixture(scope="module")
def found():
    return paper_discrepancies()


@pytest.fixture(scope="module")
def known():
    return load_known_discrepancies()


def test_main_tables_follow_from_the_appendix_except_the_known_cells(tables, known) -> None:
    listed = {d.key()[1:]: d for d in known["main_from_appendix"]}
    checked = 0
    for spec_name, (built, bounds) in regenerate_main_tables(tables).items():
        spec = tables[spec_name]
        for row in spec.rows:
            for column, cell in zip(spec.columns, row.cells):
                for j, metric in enumerate(column.metrics):
                    ours = built.row(row.method).cell(column.key, metric)
                    # The same `--` cells as the paper, dataset cells and averages alike.
                    assert (ours.state == "lost") == cell.lost, (spec_name, row.method, column.key)
                    if cell.lost:
                        continue
                    checked += 1
                    bound = bounds.row(row.method).cell(column.key, metric).value
                    ok = within_rounding(cell.values[j], cell.decimals[j], ours.value, bound)
                    entry = listed.pop((spec_name, row.method, column.key, metric), None)
                    if ok:
                        assert entry is None, f"listed but reproduced: {entry}"
                    else:
                        assert entry is not None, (
                            f"{spec_name} {row.method} {column.key} {metric}: published "
                            f"{cell.values[j]}, regenerated {ours.value:.4f}, not listed in "
                            f"{DISCREPANCIES_FILE}")
                        assert entry.published == cell.values[j]
                        assert entry.regenerated == pytest.approx(ours.value, abs=1e-4)
    assert not listed, f"listed cells not in the main tables: {sorted(listed)}"
    assert checked == 2 * (9 * 8 - 2 * 6) + 2 * (3 * 8 - 6)  # every printed number


def test_found_discrepancies_are_exactly_the_known_list(found, known) -> None:
    assert compare_with_known(found, known) == []
    assert {c: len(v) for c, v in known.items()} == {
        "appendix_average": 7, "main_from_appendix": 11, "group_mean": 4, "cross_table": 0}
    assert check_paper()[1] == []


def test_the_known_list_names_the_cells(known) -> None:
    cells = {(d.table, d.method, d.column, d.metric): (d.published, d.regenerated)
             for d in known["main_from_appendix"]}
    # DeepV2d on EuRoC: the six printed sequences average 0.896, both tables print 1.173.
    assert cells[("vo_main", "deepv2d", "euroc", "rte")] == (1.173, 0.8962)
    assert cells[("vo_main", "deepv2d", "indoor", "rte")] == (0.574, 0.4817)
    # RoMeO-SLAM on Cambridge: sequences average 22.85, both tables print 23.23.
    assert cells[("slam_main", "romeo_slam", "cambridge", "ate")] == (23.23, 22.8517)
    assert cells[("slam_main", "romeo_slam", "outdoor", "ate")] == (23.72, 23.5937)
    assert cells[("vo_main", "orb_slam3_vo", "kitti", "ate")] == (163.25, 162.5633)


def test_every_appendix_average_is_the_main_table_cell(tables) -> None:
    frame = published_frame(tables)
    cells = frame[frame["level"] == "dataset"]
    for main in ("vo_main", "slam_main"):
        ours = cells[cells["table"] == main].set_index(["method", "dataset", "metric"])
        appendix = cells[cells["table"].str.startswith("per_sequence_")
                         & cells["method"].isin(tables[main].methods())]
        assert len(appendix) == len(ours)
        for _, row in appendix.iterrows():
            other = ours.loc[(row["method"], row["dataset"], row["metric"])]
            assert bool(other["lost"]) == bool(row["lost"])
            assert row["lost"] or other["value"] == row["value"]


def test_a_new_discrepancy_is_reported(found, known) -> None:
    extra = Discrepancy("group_mean", "vo_main", "dpvo", "outdoor", "rte", 23.96, 24.5)
    problems = compare_with_known({**found, "group_mean": [*found["group_mean"], extra]}, known)
    assert problems == ["not listed in discrepancies.yaml: group_mean: vo_main dpvo outdoor rte: "
                        "published 23.96, recomputed 24.5"]
    fewer = {**known, "appendix_average": known["appendix_average"][1:]}
    problems = compare_with_known(found, fewer)
    assert len(problems) == 1 and problems[0].startswith("not listed in discrepancies.yaml: "
                                                         "appendix_average: per_sequence_cambridge")


def test_rounding_rule() -> None:
    assert half_unit(2) == 0.005 and half_unit(3) == 0.0005
    # Two-decimal cells: 0.01 in all (DSO KITTI RTE: 47.2389 recomputed, 47.23 printed).
    assert within_rounding(47.23, 2, 47.2389, 0.005)
    assert not within_rounding(47.53, 2, 47.5422, 0.005)  # DROID-VO KITTI RTE
    # Two of DROID-VO's KITTI ATE inputs are printed with one decimal (150.5, 108.5).
    assert within_rounding(137.33, 2, 137.3444, (7 * 0.005 + 2 * 0.05) / 9)
    assert not within_rounding(0.091, 3, 0.0949, 0.0005)


def test_known_list_errors(tmp_path) -> None:
    path = tmp_path / DISCREPANCIES_FILE
    text = (PAPER_DIR / DISCREPANCIES_FILE).read_text()
    path.write_text(text.replace("published: 23.23, regenerated: 22.8517}",
                                 "published: twenty, regenerated: 22.8517}", 1))
    line = text[: text.index("published: 23.23, regenerated: 22.8517}")].count("\n") + 1
    with pytest.raises(PaperTableError,
                       match=rf"{DISCREPANCIES_FILE}:{line}: checks.appendix_average\[0\]"
                       r".published: expected a number or null"):
        load_known_discrepancies(path)
    assert set(load_known_discrepancies()) == set(CHECKS)
    assert all(not math.isnan(d.published) for v in load_known_discrepancies().values() for d in v)


def test_cross_table_check_follows_same_as(tmp_path, tables) -> None:
    frame = published_frame(tables)
    kitti = frame[(frame["level"] == "dataset") & (frame["dataset"] == "kitti")
                  & (frame["metric"] == "rte")
                  & frame["method"].isin(["droid_vo", "romeo_no_depth_prior"])]
    assert sorted(kitti["table"]) == ["ablation", "depth_compare", "efficiency",
                                      "per_sequence_kitti.vo", "vo_main"]
    folder = tmp_path / "paper"
    shutil.copytree(PAPER_DIR, folder)
    path = folder / "efficiency.yaml"
    path.write_text(path.read_text().replace('"47.53/137.33", "5.33"', '"47.54/137.33", "5.33"'))
    found = paper_discrepancies(folder)["cross_table"]
    assert [(d.table, d.method, d.column, d.metric, d.published, d.regenerated) for d in found] == [
        ("ablation | efficiency", "droid_vo", "kitti", "rte", 47.53, 47.54)]
