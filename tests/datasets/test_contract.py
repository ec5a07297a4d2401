"""Every registered adapter: registry entry, facts, config, and the Sequence contract.

The datasets come from the registry (built-in YAMLs and installed entry points). The
layout tests use the tiny layout of tests/datasets/layouts.py where a dataset has one,
and skip, saying so, where it has none (an installed dataset tests its own layout).
"""

from __future__ import annotations

import numpy as np
import pytest

from romeo_harness.core.config import REPO_ROOT
from romeo_harness.core.errors import DatasetNotFound
from romeo_harness.core.sequence import Sequence
from romeo_harness.datasets.base import DatasetAdapter
from romeo_harness.run.config_files import load_yaml
from romeo_harness.run.dataset_config import load_dataset_config
from romeo_harness.run.plugins import DATASETS
from tests.datasets.layouts import LAYOUTS, H, TinyLayout, W

KEYS = DATASETS.names()
BUILT_IN = (REPO_ROOT / "configs" / "datasets").resolve()  # config dirs are resolved


def _layout(key: str) -> TinyLayout:
    if key not in LAYOUTS:
        pytest.skip(f"{key}: no tiny layout in tests/datasets/layouts.py")
    return LAYOUTS[key]


def assert_sequence_contract(seq: Sequence, key: str, name: str, size: tuple[int, int],
                             has_depth: bool) -> None:
    """What every adapter's ``load`` must give: the contract of datasets/README.md."""
    assert seq.dataset == key and seq.name == name and len(seq) >= 3
    assert np.all(np.diff(seq.timestamps_s) > 0)
    assert seq.environment == DATASETS.info(key).environment
    frames = list(seq)
    again = list(seq)  # re-iterable, same content
    for i, (frame, other) in enumerate(zip(frames, again)):
        assert frame.index == i and frame.timestamp_s == seq.timestamps_s[i]
        assert frame.image.shape == (size[1], size[0], 3) and frame.image.dtype == np.uint8
        assert (frame.camera.width, frame.camera.height) == size
        np.testing.assert_array_equal(frame.image, other.image)
    assert seq.gt is not None and seq.gt.world_from_cam.shape[1:] == (4, 4)
    assert seq.has_depth == has_depth


def test_the_six_benchmarks_are_built_in():
    """Each configs/datasets YAML names its adapter, and that YAML is what registers it."""
    paths = sorted(BUILT_IN.glob("*.yaml"))
    assert [p.stem for p in paths] == ["cambridge", "eth3d", "euroc", "four_seasons", "kitti",
                                       "tum_rgbd"]
    for path in paths:
        entry = DATASETS.entry(path.stem)
        assert entry.target == load_yaml(path)["adapter"] and entry.config == path
    assert {p.stem for p in paths} <= set(KEYS)
    assert set(LAYOUTS) <= set(KEYS)


@pytest.mark.parametrize("key", KEYS)
def test_adapter_class_and_facts(key):
    cls = DATASETS.get(key)
    assert issubclass(cls, DatasetAdapter) and cls.name == key
    info = DATASETS.info(key)
    assert info.display_name and info.environment in ("indoor", "outdoor")


@pytest.mark.parametrize("key", KEYS)
def test_config_has_valid_options(key):
    conf = load_dataset_config(key)
    conf.adapter()  # options pass the adapter's own checks
    if conf.source is not None and conf.source.parent == BUILT_IN:
        assert conf.sequences, "a built-in lists the paper's sequences"
        assert str(conf.data_root) == f"data/{key}"


@pytest.mark.parametrize("key", KEYS)
def test_missing_root_is_dataset_not_found(key, tmp_path):
    adapter = DATASETS.get(key)(tmp_path / "absent")
    assert adapter.sequence_names() == []
    with pytest.raises(DatasetNotFound, match="absent"):
        adapter.load("x")


@pytest.mark.parametrize("key", KEYS)
def test_sequence_contract_on_tiny_layout(key, tmp_path):
    layout = _layout(key)
    adapter = DATASETS.get(key)(layout.build(tmp_path))
    assert layout.sequence in adapter.sequence_names()
    assert adapter.check(layout.sequence) == []
    assert_sequence_contract(adapter.load(layout.sequence), key, layout.sequence, (W, H),
                             layout.has_depth)


@pytest.mark.parametrize("key", KEYS)
def test_stride_and_max_frames(key, tmp_path):
    layout = _layout(key)
    root = layout.build(tmp_path)
    full = DATASETS.get(key)(root).load(layout.sequence)
    seq = DATASETS.get(key)(root, stride=2, max_frames=2).load(layout.sequence)
    np.testing.assert_array_equal(seq.timestamps_s, full.timestamps_s[::2][:2])
    assert [f.index for f in seq] == [0, 1]
