"""Fixtures the engine's math tests share."""

from __future__ import annotations

import pytest
import torch


@pytest.fixture
def float64_by_default():
    """Run a test in float64 (the BA's tolerances are float64 ones); the previous default
    is restored afterwards so other modules (float32 networks) are unaffected by order."""
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    yield
    torch.set_default_dtype(previous)
