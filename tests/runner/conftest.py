"""Fixtures for runner tests: experiment files over the tiny in-memory dataset."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
import yaml

from tests.helpers_sequences import MEMORY
from tests.runner.fault_methods import SCRIPTED


@pytest.fixture
def write_experiment(tmp_path: Path) -> Callable[..., Path]:
    """Write an experiment YAML over MemoryDataset sequences; returns its path."""

    def write(methods: list, sequences: tuple[str, ...] = ("a",), name: str = "exp", **extra) -> Path:
        data = {
            "name": name,
            "out": str(tmp_path / "store"),
            "methods": methods,
            "datasets": [{"name": MEMORY, "root": str(tmp_path), "sequences": list(sequences),
                          "options": {"n_frames": 10}}],
            **extra,
        }
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(data))
        return path

    return write


def scripted(tag: str, **conf) -> dict:
    """An inline method entry for the scripted fault method."""
    return {"tag": tag, "method": SCRIPTED, "conf": conf}
