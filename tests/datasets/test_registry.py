"""Finding a dataset: a YAML's adapter line, a working directory's configs, or an error.

(Installed entry points: tests/datasets/test_seventh_dataset.py.)
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from romeo_harness.core.config import ConfigError
from romeo_harness.core.registry import RegistryError
from romeo_harness.datasets.kitti import KittiOdometry
from romeo_harness.run.dataset_config import load_dataset_config
from romeo_harness.run.plugins import DATASETS
from tests.conftest import REPO
from tests.helpers_sequences import TINY_TUM, TinyTum


def _local_yaml(folder: Path, key: str, text: str) -> Path:
    path = folder / "configs" / "datasets" / f"{key}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_listing_and_lookup_import_no_adapter():
    code = ("import sys; from romeo_harness.run.plugins import DATASETS; DATASETS.names(); "
            "DATASETS.entry('kitti'); DATASETS.config_path('euroc'); "
            "print(sorted(m for m in sys.modules if m.startswith('romeo_harness.datasets')))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=REPO, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"


def test_a_working_directory_yaml_registers_a_dataset(tmp_path, monkeypatch):
    path = _local_yaml(tmp_path, "tiny_tum", f"adapter: {TINY_TUM}\nsequences: [seq0]\n")
    assert "tiny_tum" not in DATASETS.names()
    monkeypatch.chdir(tmp_path)
    assert "tiny_tum" in DATASETS.names() and DATASETS.get("tiny_tum") is TinyTum
    assert DATASETS.entry("tiny_tum").config == path.resolve()
    assert load_dataset_config("tiny_tum").sequences == ("seq0",)


def test_a_yaml_without_adapter_replaces_the_settings_only(tmp_path, monkeypatch):
    path = _local_yaml(tmp_path, "kitti", "stride: 5\nsequences: ['07']\n")
    monkeypatch.chdir(tmp_path)
    assert DATASETS.get("kitti") is KittiOdometry  # still the repository's adapter line
    conf = load_dataset_config("kitti")
    assert conf.source == path.resolve() and conf.options == {"stride": 5}
    assert conf.sequences == ("07",)


@pytest.mark.parametrize("text, message", [
    ("stride: 2\n", r"unknown dataset 'mine'.*mine.yaml names no adapter"),
    ("adapter: 3\n", r"mine.yaml: adapter must be 'module:Class', got 3"),
    ("adapter: romeo_harness.datasets.kitti:KittiOdometry\n",
     r"dataset 'mine' \(.*mine.yaml\): .*KittiOdometry has name 'kitti'; an adapter's name must "
     "be its registry key"),
    ("adapter: romeo_harness.run.config_files:deep_merge\n",
     r"deep_merge is not a DatasetAdapter subclass"),
    ("adapter: no_such_module:Adapter\n", r"dataset 'mine' .*cannot import 'no_such_module'"),
])
def test_bad_registrations_are_clear_errors(tmp_path, monkeypatch, text, message):
    _local_yaml(tmp_path, "mine", text)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(RegistryError, match=message):
        DATASETS.get("mine")


def test_unknown_key_suggests_close_names():
    with pytest.raises(RegistryError, match=r"unknown dataset 'tum_rgb'; did you mean tum_rgbd"):
        DATASETS.get("tum_rgb")


def test_an_override_cannot_change_the_adapter():
    with pytest.raises(ConfigError, match="an override cannot change it"):
        load_dataset_config("kitti", [f"adapter={TINY_TUM}"])
