"""configs/paper: every file loads, the tidy frame and the records, and clear errors."""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from romeo_harness.report.tables.paper_model import PaperTableError, parse_cell
from romeo_harness.report.tables.paper_records import (
    FRAME_COLUMNS,
    RECORD_COLUMNS,
    RECORD_METRIC_COLUMNS,
    paper_records,
    published_frame,
)
from romeo_harness.report.tables.published import (
    DISCREPANCIES_FILE,
    METHODS_FILE,
    PAPER_DIR,
    load_methods,
    load_paper_table,
    load_paper_tables,
)
from romeo_harness.run.dataset_config import load_dataset_config
from romeo_harness.run.plugins import DATASETS
from romeo_harness.run.store import summarize

# The six benchmarks the paper evaluates, in its column order (a fact of the paper that
# these tests check the transcription against; the code reads datasets from the registry).
PAPER_DATASETS = ("kitti", "four_seasons", "cambridge", "euroc", "eth3d", "tum_rgbd")
TABLE_NAMES = {
    "vo_main", "slam_main", "ablation", "efficiency", "depth_compare",
    *(f"per_sequence_{d}.{p}" for d in PAPER_DATASETS for p in ("vo", "slam")),
}


@pytest.fixture(scope="module")
def tables():
    return load_paper_tables()


@pytest.fixture(scope="module")
def frame(tables):
    return published_frame(tables)


def test_every_file_is_read(tables) -> None:
    files = {p.name for p in PAPER_DIR.glob("*.yaml")}
    assert set(tables) == TABLE_NAMES
    assert files == {t.path.name for t in tables.values()} | {METHODS_FILE, DISCREPANCIES_FILE}
    for table in tables.values():
        assert table.rows and table.caption and table.title
        assert all(len(r.cells) == len(table.columns) for r in table.rows)


def test_frame_is_tidy(frame) -> None:
    assert list(frame.columns) == list(FRAME_COLUMNS)
    assert set(frame["level"]) == {"sequence", "dataset", "group"}
    assert set(frame["metric"]) == {"rte", "ate", "fps"}
    assert frame.loc[frame["lost"], "value"].isna().all()
    assert frame.loc[~frame["lost"], "value"].notna().all()
    assert not frame.duplicated(["table", "method", "dataset", "sequence", "metric"]).any()
    assert set(frame.loc[frame["metric"] == "fps", "unit"]) == {"frames/s"}
    assert set(frame.loc[frame["metric"] != "fps", "unit"]) == {"m"}


def _one(frame: pd.DataFrame, **where) -> pd.Series:
    mask = np.ones(len(frame), dtype=bool)
    for key, value in where.items():
        mask &= (frame[key] == value).to_numpy()
    rows = frame[mask]
    assert len(rows) == 1, where
    return rows.iloc[0]


@pytest.mark.parametrize(("where", "value", "decimals"), [
    (dict(table="vo_main", method="romeo_vo", dataset="kitti", metric="rte"), 2.71, 2),
    (dict(table="vo_main", method="tartanvo", dataset="indoor", metric="ate"), 15.70, 2),
    (dict(table="slam_main", method="droid_slam", dataset="eth3d", metric="ate"), 0.011, 3),
    (dict(table="per_sequence_four_seasons.vo", method="deepv2d",
          sequence="business_campus", metric="ate"), 1547.58, 2),
    (dict(table="per_sequence_cambridge.vo", method="romeo_vo", sequence="OldHospital",
          metric="ate"), 8.56, 2),  # printed "1.14//8.56"
    (dict(table="per_sequence_kitti.vo", method="droid_vo", sequence="03", metric="ate"),
     150.5, 1),
    (dict(table="per_sequence_euroc.slam", method="romeo_slam", sequence="V1_01_easy",
          metric="ate"), 0.88, 2),
    (dict(table="per_sequence_tum_rgbd.vo", method="dpvo",
          sequence="rgbd_dataset_freiburg1_360", metric="ate"), 0.174, 3),  # "0.156/ 0.174"
    (dict(table="efficiency", method="romeo_vo_fast", dataset="tum_rgbd", metric="fps"),
     20.57, 2),
    (dict(table="ablation", method="romeo_no_depth_prior", dataset="mean", metric="rte"),
     35.52, 2),
])
def test_published_values(frame, where, value, decimals) -> None:
    row = _one(frame, **where)
    assert row["value"] == value and row["decimals"] == decimals and not row["lost"]


def test_lost_marks(frame, tables) -> None:
    row = _one(frame, table="per_sequence_eth3d.vo", method="orb_slam3_vo", sequence="cables",
               metric="rte")
    assert row["lost"] and math.isnan(row["value"])
    orb = tables["vo_main"].row("orb_slam3_vo")
    assert [c.lost for c in orb.cells] == [False, True, True, True, False, True, True, True]
    main_lost = frame[(frame["table"] == "vo_main") & frame["lost"]]
    assert set(main_lost["method"]) == {"orb_slam3_vo", "dso"}


def test_levels_and_groups(tables, frame) -> None:
    spec = tables["vo_main"]
    assert [(c.key, c.mean_of) for c in spec.columns if c.mean_of] == [
        ("outdoor", ("kitti", "four_seasons", "cambridge")),
        ("indoor", ("euroc", "eth3d", "tum_rgbd"))]
    avg = frame[(frame["table"] == "per_sequence_kitti.vo") & (frame["level"] == "dataset")]
    assert set(avg["dataset"]) == {"kitti"} and avg["sequence"].isna().all()
    assert _one(frame, table="vo_main", method="dpvo", dataset="outdoor",
                metric="rte")["level"] == "group"


def test_the_paper_columns_are_registered_datasets(tables) -> None:
    """The main tables print the six datasets in the paper's order, and each column's label
    and group are the facts its adapter gives the registry (display name, indoor/outdoor)."""
    for name in ("vo_main", "slam_main"):
        columns = [c for c in tables[name].columns if not c.mean_of]
        assert tuple(c.key for c in columns) == PAPER_DATASETS
        for column in columns:
            info = DATASETS.info(column.key)
            assert column.label == info.display_name
            assert column.group.split()[0].lower() == info.environment


def test_sequences_are_the_dataset_configs(tables) -> None:
    assert set(PAPER_DATASETS) <= set(DATASETS.names())
    for key in PAPER_DATASETS:
        expected = list(load_dataset_config(key).sequences)
        for part in ("vo", "slam"):
            table = tables[f"per_sequence_{key}.{part}"]
            assert [c.key for c in table.columns if not c.mean_of] == expected
    euroc = tables["per_sequence_euroc.vo"]
    assert [c.paper for c in euroc.columns[:2]] == ["V101", "V102"]
    assert tables["per_sequence_euroc.slam"].metadata["printed_sequences"][0] == "GreatCourt"


def test_method_keys_are_consistent(tables) -> None:
    methods = load_methods()
    for key in PAPER_DATASETS:
        assert tables[f"per_sequence_{key}.vo"].methods() == tables["vo_main"].methods()
        assert tables[f"per_sequence_{key}.slam"].methods() == tables["slam_main"].methods()
    assert {methods[m].system for m in tables["vo_main"].methods()} == {"vo"}
    assert {methods[m].system for m in tables["slam_main"].methods()} == {"slam"}
    for table in tables.values():
        assert set(table.methods()) <= set(methods)
    assert methods["romeo_vo"].display == "RoMeO-VO"
    assert tables["vo_main"].row("romeo_vo").display == "RoMeO-VO(Ours)"  # as printed
    ablation = tables["ablation"]
    assert ablation.row("romeo_no_mvs").attributes == {"mono_depth": "DPT", "nat": True,
                                                          "mvs": False}
    assert ablation.row("romeo_no_depth_prior").attributes["mono_depth"] is None
    assert methods["romeo_no_depth_prior"].same_as == "droid_vo"


def test_paper_records_have_the_store_shape(tables) -> None:
    records = paper_records()
    trials = pd.DataFrame([{"method": "m", "dataset": "d", "sequence": "s", "trial": 0,
                            "status": "ok", "rte_rmse_m": 1.0, "ate_rmse_m": 2.0}])
    store_shape = summarize(trials, list(RECORD_METRIC_COLUMNS.values()))
    assert list(records.columns) == list(store_shape.columns) == list(RECORD_COLUMNS)
    n_sequences = sum(len(t.columns) - 1 for t in tables.values() if t.per_sequence
                      for _ in t.rows)
    assert len(records) == n_sequences == 528
    lost = records[records["status"] == "lost"]
    assert lost[["rte_rmse_m", "ate_rmse_m"]].isna().all().all() and (lost["n_ok"] == 0).all()
    row = records[(records["method"] == "romeo_vo") & (records["sequence"] == "00")].iloc[0]
    assert (row["dataset"], row["rte_rmse_m"], row["ate_rmse_m"]) == ("kitti", 4.78, 5.88)
    assert records["fps"].isna().all()


def test_parse_cell() -> None:
    cell = parse_cell("0.098/0.205", 2)
    assert cell.values == (0.098, 0.205) and cell.decimals == (3, 3) and not cell.lost
    assert parse_cell("5.33", 1).values == (5.33,)
    for bad in ("2.71/--", "2.71", "2.71//3.81", "1,5/2", "-1.0/2.0", 2.71):
        with pytest.raises(PaperTableError, match="expected"):
            parse_cell(bad, 2)


# --------------------------------------------------------------------------- errors


def _copy_with(tmp_path: Path, name: str, old: str, new: str) -> tuple[Path, int]:
    """configs/paper copied to tmp_path with one edit in ``name``; returns the folder and
    the 1-based line of the edit."""
    folder = tmp_path / "paper"
    shutil.copytree(PAPER_DIR, folder)
    path = folder / name
    text = path.read_text()
    assert text.count(old) == 1, old
    line = text[: text.index(old)].count("\n") + 1
    path.write_text(text.replace(old, new))
    return folder, line


@pytest.mark.parametrize(("name", "old", "new", "message"), [
    ("vo_main.yaml", '"2.71/3.81"', '"2.71-3.81"',
     r"rows\[8\]\.cells\[0\]: column 'KITTI Odometry' \(rte/ate\): expected \"<number>/<number>\""),
    ("vo_main.yaml", '"0.067/0.091", "0.062/0.485"]', '"0.067/0.091"]',
     r"rows\[8\]\.cells: expected a list of 8 cells"),
    ("slam_main.yaml", "method: romeo_slam,", "method: romeo_slamm,",
     r"rows\[2\]\.method: unknown method 'romeo_slamm'"),
    ("ablation.yaml", "attributes: {mono_depth: DPT, nat: true, mvs: false}",
     "attributes: {mono_depth: DPT, nat: true}",
     r"rows\[4\]\.attributes: expected exactly the keys \['mono_depth', 'nat', 'mvs'\]"),
    ("efficiency.yaml", "units: {rte: m, ate: m, fps: frames/s}", "units: {rte: m, ate: m}",
     r"units: no unit for metric 'fps'"),
    ("depth_compare.yaml", "- {key: tum_rgbd, label: TUM-RGBD, metrics: [fps]}",
     "- {key: tum_rgbd, label: TUM-RGBD, metrics: [fps, fps]}",
     r"columns\[3\]\.metrics: metrics repeat"),
    ("vo_main.yaml", "mean_of: [kitti, four_seasons, cambridge]",
     "mean_of: [kitti, four_seasons, euroc]",
     r"columns\[3\]\.mean_of\[2\]: expected a dataset column listed before"),
    ("vo_main.yaml", "{key: eth3d,", "{key: eth3d_slam,",
     r"columns\[5\]\.key: expected a registered dataset key \['cambridge', 'eth3d'"),
    ("per_sequence_kitti.yaml", '{paper: "10", sequence: "10"}', '{paper: "10", sequence: "09"}',
     r"sequences\[8\]\.sequence: sequence '09' appears twice"),
    ("per_sequence_tum_rgbd.yaml", 'average: "0.021/0.071"', 'average: "0.021"',
     r"parts\[1\]\.rows\[2\]\.average: column 'average' \(rte/ate\): expected"),
    ("per_sequence_eth3d.yaml", "- {method: droid_slam,", "- {method: droid_vo,",
     r"parts\[1\]\.rows\[1\]\.method: 'droid_vo' is a vo method in methods.yaml; expected a "
     r"slam method"),
    ("per_sequence_euroc.yaml", "name: per_sequence_euroc", "name: per_sequence_kitti",
     r"name: expected the file's stem 'per_sequence_euroc'"),
    ("methods.yaml", "dso: {display: DSO, system: vo}", "dso: {display: DSO, system: odometry}",
     r"methods\.dso\.system: expected one of \['vo', 'slam'\]"),
])
def test_errors_name_file_line_and_key(tmp_path, name, old, new, message) -> None:
    folder, line = _copy_with(tmp_path, name, old, new)
    with pytest.raises(PaperTableError) as info:
        load_paper_tables(folder)
    text = str(info.value)
    assert re.search(message, text), text
    assert text.startswith(f"{folder / name}:{line}: "), text


def test_duplicate_and_unknown_keys_are_refused(tmp_path) -> None:
    folder, line = _copy_with(tmp_path, "efficiency.yaml", "name: efficiency\n",
                              "name: efficiency\nname: efficiency\n")
    with pytest.raises(PaperTableError, match=rf"efficiency.yaml:{line + 1}: name: duplicate key"):
        load_paper_tables(folder)
    folder2, line2 = _copy_with(tmp_path / "b", "ablation.yaml", "name: ablation\n",
                                "name: ablation\ncolour: red\n")
    with pytest.raises(PaperTableError,
                       match=rf"ablation.yaml:{line2 + 1}: colour: unknown key 'colour'"):
        load_paper_tables(folder2)


def test_unknown_table_name() -> None:
    with pytest.raises(PaperTableError, match=r"no table 'vo'; have \['ablation'"):
        load_paper_table("vo")
