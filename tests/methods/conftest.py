"""Fixtures for method tests: the tiny in-memory sequence."""

from __future__ import annotations

import pytest

from romeo_harness.core.sequence import Sequence
from tests.helpers_sequences import make_sequence


@pytest.fixture
def tiny_sequence() -> Sequence:
    """20 random-texture 48x64 frames at 10 Hz with a smooth known GT."""
    return make_sequence(20)
