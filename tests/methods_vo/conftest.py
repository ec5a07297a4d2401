"""Fixtures the engine's tests share."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch


@pytest.fixture(scope="session")
def ladder_suite(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[str, Path, str]]:
    """The suite's `ladder` variant (configs/synthetic/suite.yaml), generated once per
    session: "dataset/sequence" -> (dataset key, root, sequence)."""
    from romeo_harness.bench.ladder import bench_sequences
    from romeo_harness.datasets.synthetic.suite import generate_suite

    root = tmp_path_factory.mktemp("ladder_suite")
    generate_suite("ladder", root, seed=0, workers=2)
    return {f"{d}/{s}": (d, r, s) for d, r, s in bench_sequences(root)}


@pytest.fixture
def float64_by_default():
    """Run a test in float64 (the BA's tolerances are float64 ones); the previous default
    is restored afterwards so other modules (float32 networks) are unaffected by order."""
    previous = torch.get_default_dtype()
    torch.set_default_dtype(torch.float64)
    yield
    torch.set_default_dtype(previous)
