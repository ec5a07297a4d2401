"""The typed, versioned run record: one writer, one reader, schema 1 migrated on read,
unknown versions refused, and the facts a method declares stored with every run."""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from romeo_harness.methods.base import (
    ORACLE_INPUTS,
    DepthPrior,
    Estimate,
    MethodError,
    MethodFacts,
    RunStatus,
    oracle_facts,
)
from romeo_harness.run.job import single_job
from romeo_harness.run.record import (
    SCHEMA_VERSION,
    RecordVersionError,
    RunKey,
    RunRecord,
    read_record,
    write_record,
)
from romeo_harness.run.record_files import MARKER, StoreError, read_estimate_trajectory
from romeo_harness.run.runner import execute_job, record_crash
from tests.helpers_sequences import job_for, smooth_gt

REPO = Path(__file__).resolve().parents[2]
SCHEMA1_STORE = REPO / "tests" / "data" / "schema1_store"
SEQUENCE = Path("runs") / "euroc" / "V9_01_synth"
# The jobs the schema 1 records were made with (tag -> method, config), and the facts the
# tables of that time derived from them (logs/priors.txt, diagnostics, the method class).
FALLBACK = DepthPrior("dpt_hybrid", oracle=True, fell_back=True)
SCHEMA1_JOBS = {
    "gt_noisy": ("gt_noisy", {}, oracle_facts(gt_poses=True)),
    "constant_velocity": ("constant_velocity", {}, MethodFacts()),
    "droid_vo_oracle_flow": ("droid_vo", {"flow": {"model": "oracle"}}, oracle_facts(gt_flow=True)),
    "romeo_vo": ("romeo_vo", {}, oracle_facts(depth_prior=FALLBACK)),
    "romeo_oracle_mvs": ("romeo_vo", {"mvs": {"model": "oracle"}},
                         oracle_facts(depth_prior=FALLBACK, gt_mvs=True)),
}


def _schema1(tag: str) -> Path:
    return SCHEMA1_STORE / SEQUENCE / tag / "trial_0"


def _record(record_dir: Path, **fields) -> RunRecord:
    return RunRecord(record_dir, RunKey("m", "d", "s", 0), "h1", RunStatus(), **fields)


def test_a_record_reads_back_as_it_was_written(tmp_path: Path) -> None:
    gt = smooth_gt(5)
    facts = oracle_facts(depth_prior=DepthPrior("oracle", oracle=True), gt_mvs=True)
    written = _record(tmp_path / "r", method="romeo_vo", config={"conf": {"mono": {"model": "oracle"}}},
                      n_frames=5, started="t0", finished="t1", worker_pid=7,
                      metrics={"ate_rmse_m": 0.25}, timing={"fps": 3.0},
                      provenance={"git_commit": "abc"}).with_facts(facts)
    write_record(written, Estimate(gt, logs={"priors": "mono_prior: oracle (ORACLE)\n"}))
    back = read_record(tmp_path / "r")
    assert back.files == ("trajectory.txt", "estimate.npz", "logs/priors.txt", "timing.json",
                          "provenance.json", "metrics.json")
    assert replace(back, files=()) == written and back.schema_version == SCHEMA_VERSION == 2
    assert back.facts == facts and back.oracle == ("gt_depth_prior", "gt_mvs")
    marker = json.loads((tmp_path / "r" / MARKER).read_text())
    assert marker["schema_version"] == 2 and marker["depth_prior"] == {
        "name": "oracle", "oracle": True, "fell_back": False}


@pytest.mark.parametrize("tag", sorted(SCHEMA1_JOBS))
def test_schema1_records_load_with_the_facts_the_tables_derived(tag: str) -> None:
    record = read_record(_schema1(tag))
    method, _, facts = SCHEMA1_JOBS[tag]
    marker = json.loads((_schema1(tag) / MARKER).read_text())
    assert "schema_version" not in marker and marker["record_version"] == 1  # today's format
    assert record.schema_version == 1
    assert record.key == RunKey(tag, "euroc", "V9_01_synth", 0)
    assert (record.method, record.config["method"]) == (method, method)
    assert record.config_hash == marker["config_hash"] and record.status == RunStatus()
    metrics = json.loads((_schema1(tag) / "metrics.json").read_text())
    assert record.metrics == metrics and record.metrics["ate_rmse_m"] > 0
    frames = len(read_estimate_trajectory(_schema1(tag)))
    assert record.n_frames == metrics["n_frames"] == frames
    assert (record.started, record.finished) == (marker["started"], marker["finished"])
    assert record.timing["fps"] > 0 and record.provenance["dataset_root"] == "tiny_suite/euroc"
    assert record.facts == facts and record.sensor == "mono"


def test_a_rewritten_schema1_record_is_schema2_with_the_same_fields(tmp_path: Path) -> None:
    old = read_record(_schema1("romeo_vo"))
    write_record(replace(old, record_dir=tmp_path / "r"))
    new = read_record(tmp_path / "r")
    assert new.schema_version == 2 and not (tmp_path / "r" / "logs").exists()
    assert replace(new, record_dir=old.record_dir, files=old.files, schema_version=1) == old


@pytest.mark.parametrize("tag", sorted(SCHEMA1_JOBS))
def test_todays_runs_declare_what_schema1_records_were_found_to_use(tag: str, tiny_suite,
                                                                    tmp_path: Path) -> None:
    """The same jobs run now: the methods' declarations match the migrated facts."""
    method, conf, facts = SCHEMA1_JOBS[tag]
    if method == "romeo_vo":  # no mono weights, so the ORACLE fallback, as when recorded
        conf = {**conf, "mono": {"weights": str(tmp_path / "no_weights")}}
    job = single_job(method, conf, "euroc", tiny_suite["euroc"], "V9_01_synth", tmp_path / tag,
                     tag=tag)
    result = execute_job(job)
    assert result.state == "ok", result.message
    assert read_record(tmp_path / tag).facts == read_record(_schema1(tag)).facts == facts


def test_a_record_written_without_a_run_carries_the_class_declaration(tmp_path: Path) -> None:
    record_crash(job_for(tmp_path / "gt", "gt_noisy"), "worker process died")
    record_crash(job_for(tmp_path / "flow", "droid_vo", {"flow": {"model": "oracle"}}), "died")
    assert read_record(tmp_path / "gt").oracle == ("gt_poses",)
    assert read_record(tmp_path / "flow").oracle == ()  # the ORACLE flow is set by config


def test_a_record_of_an_unknown_version_is_refused(tmp_path: Path) -> None:
    record_dir = tmp_path / "r"
    shutil.copytree(_schema1("gt_noisy"), record_dir)
    marker = json.loads((record_dir / MARKER).read_text())
    (record_dir / MARKER).write_text(json.dumps({**marker, "schema_version": 3}))
    message = rf"{record_dir / MARKER}: record schema version 3; this code reads versions 1, 2"
    with pytest.raises(RecordVersionError, match=message):
        read_record(record_dir)


def test_malformed_records_are_refused_naming_the_file(tmp_path: Path) -> None:
    with pytest.raises(StoreError, match=rf"{tmp_path / 'none' / MARKER}: missing"):
        read_record(tmp_path / "none")
    write_record(_record(tmp_path / "r"))
    marker = json.loads((tmp_path / "r" / MARKER).read_text())
    (tmp_path / "r" / MARKER).write_text(json.dumps({**marker, "oracle": ["gt_imu"]}))
    with pytest.raises(StoreError, match=r"run\.json: unknown ORACLE input\(s\) \['gt_imu'\]"):
        read_record(tmp_path / "r")
    del marker["sensor"]
    (tmp_path / "r" / MARKER).write_text(json.dumps(marker))
    with pytest.raises(StoreError, match=r"run\.json: no 'sensor' in a schema 2 record"):
        read_record(tmp_path / "r")
    (tmp_path / "r" / "metrics.json").unlink()
    (tmp_path / "r" / MARKER).write_text(json.dumps({**marker, "sensor": "mono"}))
    with pytest.raises(StoreError, match=r"metrics\.json: missing"):
        read_record(tmp_path / "r")


def test_declared_facts_must_agree_with_each_other() -> None:
    with pytest.raises(MethodError, match="uses_ground_truth_poses must be True exactly when"):
        MethodFacts(uses_ground_truth_poses=True)
    with pytest.raises(MethodError, match="unknown ORACLE input"):
        MethodFacts(oracle=("gt_depth",))
    ordered = MethodFacts(oracle=tuple(reversed(ORACLE_INPUTS)), uses_ground_truth_poses=True)
    assert ordered.oracle == ORACLE_INPUTS
