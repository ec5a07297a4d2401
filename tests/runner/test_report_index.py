"""The report index links every generated file; experiment roots expand ${VARS}."""

from __future__ import annotations

from pathlib import Path

import pytest

from romeo_harness.core.config import ConfigError
from romeo_harness.report.index import write_index
from romeo_harness.run.experiment import _expand_root


def test_index_links_tables_and_figures_by_folder(tmp_path: Path) -> None:
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "vo.md").write_text("# Visual Odometry Evaluation\n\n| a |\n")
    (tmp_path / "tables" / "vo.csv").write_text("a\n1\n")
    (tmp_path / "vo" / "figures").mkdir(parents=True)
    (tmp_path / "vo" / "figures" / "fig.png").write_bytes(b"\x89PNG")
    (tmp_path / "notes.txt").write_text("not a report file")
    index = write_index(tmp_path).read_text()
    assert "- [Visual Odometry Evaluation](tables/vo.md) (report)" in index
    assert "- [vo.csv](tables/vo.csv) (table)" in index
    assert "- [fig.png](vo/figures/fig.png) (figure)" in index
    assert "notes.txt" not in index and "README.md" not in index.split("## ", 1)[1]


def test_dataset_roots_expand_environment_variables(monkeypatch) -> None:
    monkeypatch.setenv("DATA_ROOT", "/data/downloads")
    assert _expand_root(Path("${DATA_ROOT}/kitti")) == Path("/data/downloads/kitti")
    monkeypatch.delenv("DATA_ROOT")
    with pytest.raises(ConfigError, match="DATA_ROOT"):
        _expand_root(Path("${DATA_ROOT}/kitti"))
