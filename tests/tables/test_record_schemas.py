"""Tables from records of an older schema: regenerated, they equal the tables of the same
runs written in the current schema (facts declared, no logs read)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

import romeo_harness.cli
from romeo_harness.methods.base import ORACLE_INPUTS
from romeo_harness.report.tables.records import ORACLE_LABELS, store_attributes, store_oracles
from romeo_harness.run.record import SCHEMA_VERSION, write_record
from romeo_harness.run.store import ResultsStore

REPO = Path(__file__).resolve().parents[2]
SCHEMA1_STORE = REPO / "tests" / "data" / "schema1_store"
GT_NOISE = "(ground truth + noise)"


@pytest.fixture
def schema2_store(tmp_path: Path) -> Path:
    """The schema 1 records, read (migrated) and written again by today's writer: the
    same runs in the current schema, without the logs and diagnostics schema 1 needed."""
    root = tmp_path / "schema2"
    for record in ResultsStore(SCHEMA1_STORE).records():
        assert record.schema_version == 1
        write_record(replace(record, record_dir=root / record.record_dir.relative_to(SCHEMA1_STORE)))
    assert {r.schema_version for r in ResultsStore(root).records()} == {SCHEMA_VERSION}
    assert not list(root.rglob("priors.txt")) and not list(root.rglob("diagnostics.npz"))
    return root


def _table(kind: str, store: Path, out: Path) -> dict[str, str]:
    """The table's CSV and its Markdown above the provenance (which dates each build)."""
    assert romeo_harness.cli.main(["table", kind, "--records", str(store), "--out", str(out),
                                   "--formats", "md,csv"]) == 0
    markdown = (out / f"{kind}.md").read_text().split("\nProvenance:")[0]
    return {"csv": (out / f"{kind}.csv").read_text(),
            "md": markdown.replace(str(store), "<records>")}


@pytest.mark.parametrize("kind", ["vo", "ablation", "efficiency"])
def test_tables_from_schema1_records_equal_those_of_the_same_runs_in_schema2(
        kind: str, schema2_store: Path, tmp_path: Path) -> None:
    old = _table(kind, SCHEMA1_STORE, tmp_path / "from_schema1")
    new = _table(kind, schema2_store, tmp_path / "from_schema2")
    assert old == new
    assert "| constant_velocity |" in new["md"] and "gt_noisy [ORACLE]" in new["md"]


def test_oracle_marks_and_attributes_of_schema1_records(schema2_store: Path) -> None:
    expected = {
        "droid_vo_oracle_flow": f"ORACLE flow {GT_NOISE}",
        "gt_noisy": f"ORACLE poses {GT_NOISE}",
        "romeo_oracle_mvs": f"ORACLE mono prior, mvs prior {GT_NOISE}",
        "romeo_vo": f"ORACLE mono prior {GT_NOISE}",
    }
    assert store_oracles(SCHEMA1_STORE) == store_oracles(schema2_store) == expected
    attributes = store_attributes(schema2_store, expected)
    assert attributes == store_attributes(SCHEMA1_STORE, expected)
    assert attributes["romeo_vo"] == {"mono_depth": "ORACLE", "nat": False, "mvs": True}
    assert attributes["droid_vo_oracle_flow"] == {"mono_depth": None, "nat": False, "mvs": False}


def test_every_oracle_input_has_a_table_label() -> None:
    assert set(ORACLE_LABELS) == set(ORACLE_INPUTS)
