"""Fixtures for dataset tests: real samples (skipped with a reason when absent)."""

from __future__ import annotations

from pathlib import Path

import pytest

from romeo_harness.run.config_files import real_data_root


def need(path: Path) -> Path:
    """``path`` if the real sample exists, else skip naming it."""
    if not path.exists():
        pytest.skip(f"real sample {path} not found (set HARNESS_REAL_DATA)")
    return path


@pytest.fixture
def real_sequences() -> Path:
    """Real image sequences with ground truth (KITTI 00, TUM teddy), beside the samples."""
    return need(real_data_root().parent / "real-sequences")
