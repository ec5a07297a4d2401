"""The provenance's dirty flag: source edits count, regenerated reports do not."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from romeo_harness.run import provenance


def _git(root: Path, *args: str) -> None:
    subprocess.run(["git", "-C", str(root), *args], check=True, capture_output=True)


@pytest.fixture()
def checkout(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    (tmp_path / "methods").mkdir()
    (tmp_path / "reports" / "tables").mkdir(parents=True)
    (tmp_path / "methods" / "engine.py").write_text("STEP = 1\n")
    (tmp_path / "reports" / "tables" / "vo.md").write_text("| a |\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "start")
    monkeypatch.setattr(provenance, "checkout_root", lambda: tmp_path)
    return tmp_path


def test_a_regenerated_report_leaves_the_checkout_clean(checkout: Path) -> None:
    assert provenance.collect_provenance()["git_dirty"] is False
    (checkout / "reports" / "tables" / "vo.md").write_text("| b |\n")
    assert provenance.collect_provenance()["git_dirty"] is False


def test_an_edited_source_file_makes_it_dirty(checkout: Path) -> None:
    (checkout / "reports" / "tables" / "vo.md").write_text("| b |\n")
    (checkout / "methods" / "engine.py").write_text("STEP = 2\n")
    assert provenance.collect_provenance()["git_dirty"] is True
