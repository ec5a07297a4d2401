"""Fixtures for dataset tests: real samples (skipped with a reason when absent)."""

from __future__ import annotations

from pathlib import Path

import pytest


def need(path: Path) -> Path:
    """``path`` if the real sample exists, else skip naming it."""
    if not path.exists():
        pytest.skip(f"real sample {path} not found (set HARNESS_REAL_DATA)")
    return path
