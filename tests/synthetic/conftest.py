"""The tiny synthetic suite, generated once per test session (a few seconds on 2 cores)."""

from __future__ import annotations

from pathlib import Path

import pytest

from romeo_harness.datasets.synthetic.suite import generate_suite, plan_suite


@pytest.fixture(scope="session")
def tiny_suite(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("synthetic_tiny")
    generate_suite("tiny", out, seed=0)
    return out


@pytest.fixture(scope="session")
def tiny_specs() -> dict:
    return {spec.dataset: spec for spec in plan_suite("tiny", seed=0)}
