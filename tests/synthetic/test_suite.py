"""The suite is deterministic by seed, resumable, validated, and reachable from the CLI."""

from __future__ import annotations

import copy
import dataclasses
import filecmp
from pathlib import Path

import pytest

from romeo_harness.cli import main
from romeo_harness.datasets.synthetic.suite import (
    MARKER,
    SuiteError,
    generate_suite,
    generate_unit,
    is_complete,
    load_config,
    plan_suite,
    unit_dir,
)


def _files(root: Path) -> list[str]:
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())


def test_same_seed_gives_byte_identical_files(tiny_suite, tmp_path):
    roots = generate_suite("tiny", tmp_path, seed=0, workers=2)
    assert sorted(roots) == ["cambridge", "eth3d", "euroc", "four_seasons", "kitti", "tum_rgbd"]
    assert roots["kitti"] == tmp_path / "kitti"
    names = _files(tiny_suite)
    assert names == _files(tmp_path) and len(names) > 250
    _, mismatch, errors = filecmp.cmpfiles(tiny_suite, tmp_path, names, shallow=False)
    assert mismatch == [] and errors == []


def test_another_seed_gives_another_sequence(tiny_suite, tmp_path):
    spec = next(s for s in plan_suite("tiny", seed=1) if s.dataset == "tum_rgbd")
    generate_unit(spec, tmp_path)
    ours = tmp_path / "tum_rgbd" / "rgbd_dataset_freiburg1_synth_office" / "groundtruth.txt"
    reference = tiny_suite / "tum_rgbd" / "rgbd_dataset_freiburg1_synth_office" / "groundtruth.txt"
    assert ours.read_text() != reference.read_text()


def test_interrupted_unit_is_redone_and_complete_ones_skipped(tiny_suite, tmp_path):
    specs = {s.dataset: s for s in plan_suite("tiny", seed=0)
             if s.dataset in ("cambridge", "eth3d")}
    for spec in specs.values():
        assert generate_unit(spec, tmp_path)
    eth3d = unit_dir(specs["eth3d"], tmp_path)
    (eth3d / MARKER).unlink()  # as if killed before the marker: half-written
    (eth3d / "groundtruth.txt").unlink()
    assert not is_complete(specs["eth3d"], tmp_path)
    assert not generate_unit(specs["cambridge"], tmp_path)
    assert generate_unit(specs["eth3d"], tmp_path)
    reference = tiny_suite / "eth3d" / "synth_lab"
    assert filecmp.cmp(eth3d / "groundtruth.txt", reference / "groundtruth.txt", shallow=False)


def test_changed_spec_invalidates_the_marker(tmp_path):
    spec = next(s for s in plan_suite("tiny", seed=0) if s.dataset == "cambridge")
    generate_unit(spec, tmp_path)
    longer = dataclasses.replace(spec, frames=spec.frames + 2)
    assert is_complete(spec, tmp_path) and not is_complete(longer, tmp_path)


def test_unknown_config_keys_are_errors():
    config = load_config()
    bad = copy.deepcopy(config)
    bad["datasets"]["kitti"]["motion"]["speeed"] = 3
    with pytest.raises(SuiteError, match="speeed"):
        plan_suite("tiny", config=bad)
    bad = copy.deepcopy(config)
    bad["variants"]["tiny"]["kitti"]["sequences"] = ["00"]
    with pytest.raises(SuiteError, match="00"):
        plan_suite("tiny", config=bad)
    with pytest.raises(SuiteError, match="huge"):
        plan_suite("huge", config=config)


def test_cli_synth_skips_a_complete_suite(tiny_suite, capsys):
    assert main(["synth", "--variant", "tiny", "--out", str(tiny_suite)]) == 0
    out = capsys.readouterr().out
    assert "0 written, 6 already complete" in out and f"kitti: {tiny_suite / 'kitti'}" in out
