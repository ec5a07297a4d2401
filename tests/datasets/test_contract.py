"""Every registered adapter: registry, config, and the Sequence contract on a tiny layout."""

from __future__ import annotations

import numpy as np
import pytest

from romeo_harness.core.errors import DatasetNotFound
from romeo_harness.datasets.base import NativeLayoutAdapter
from romeo_harness.run.dataset_config import load_dataset_config
from romeo_harness.run.plugins import DATASETS
from tests.datasets.layouts import BUILDERS, H, W

KEYS = ["kitti", "four_seasons", "cambridge", "euroc", "eth3d", "tum_rgbd"]


def test_registry_lists_the_six_benchmarks():
    assert set(KEYS) <= set(DATASETS.names())
    for key in KEYS:
        cls = DATASETS.get(key)
        assert cls.name == key and issubclass(cls, NativeLayoutAdapter)


@pytest.mark.parametrize("key", KEYS)
def test_config_has_paper_sequences_and_valid_options(key):
    conf = load_dataset_config(key)
    assert conf.sequences, "paper sequence list"
    assert str(conf.data_root) == f"data/{key}"
    conf.adapter()  # options pass the adapter's own checks


@pytest.mark.parametrize("key", KEYS)
def test_missing_root_is_dataset_not_found(key, tmp_path):
    adapter = DATASETS.get(key)(tmp_path / "absent")
    assert adapter.sequence_names() == []
    with pytest.raises(DatasetNotFound, match="absent"):
        adapter.load("x")


@pytest.mark.parametrize("key", KEYS)
def test_sequence_contract_on_tiny_layout(key, tmp_path):
    build, name = BUILDERS[key]
    root = build(tmp_path)
    adapter = DATASETS.get(key)(root)
    assert name in adapter.sequence_names()
    assert adapter.check(name) == []
    seq = adapter.load(name)
    assert seq.dataset == key and seq.name == name and len(seq) >= 3
    assert np.all(np.diff(seq.timestamps_s) > 0)
    assert seq.environment == ("indoor" if key in ("euroc", "eth3d", "tum_rgbd") else "outdoor")
    frames = list(seq)
    again = list(seq)  # re-iterable, same content
    for i, (frame, other) in enumerate(zip(frames, again)):
        assert frame.index == i and frame.timestamp_s == seq.timestamps_s[i]
        assert frame.image.shape == (H, W, 3) and frame.image.dtype == np.uint8
        assert (frame.camera.width, frame.camera.height) == (W, H)
        np.testing.assert_array_equal(frame.image, other.image)
    assert seq.gt is not None and seq.gt.world_from_cam.shape[1:] == (4, 4)
    assert seq.has_depth == (key in ("eth3d", "tum_rgbd"))


@pytest.mark.parametrize("key", KEYS)
def test_stride_and_max_frames(key, tmp_path):
    build, name = BUILDERS[key]
    root = build(tmp_path)
    full = DATASETS.get(key)(root).load(name)
    seq = DATASETS.get(key)(root, stride=2, max_frames=2).load(name)
    np.testing.assert_array_equal(seq.timestamps_s, full.timestamps_s[::2][:2])
    assert [f.index for f in seq] == [0, 1]
