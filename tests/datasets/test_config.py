"""configs/datasets/<key>.yaml + dotlist overrides -> checked adapter options."""

from __future__ import annotations

from pathlib import Path

import pytest

from romeo_harness.core.config import ConfigError
from romeo_harness.core.registry import RegistryError
from romeo_harness.datasets.kitti import KittiOdometry
from romeo_harness.run.dataset_config import load_dataset_config


def test_dotlist_overrides_are_yaml_values():
    conf = load_dataset_config("kitti", ["stride=3", "resize=[512,320]", "data_root=/data/k",
                                         "sequences=[00, '05']", "max_frames=null"])
    assert conf.options["stride"] == 3 and conf.options["resize"] == [512, 320]
    assert conf.data_root == Path("/data/k") and conf.sequences == ("0", "05")
    assert isinstance(conf.adapter(), KittiOdometry) and conf.adapter().conf.resize == (512, 320)


def test_mapping_overrides_and_nested_keys():
    conf = load_dataset_config("four_seasons", ["recordings.office_loop=recording_2020-03-24_17-36-22"])
    assert conf.options["recordings"]["office_loop"] == "recording_2020-03-24_17-36-22"
    assert conf.options["recordings"]["old_town"] is None  # the rest of the YAML mapping stays
    # mappings merge key by key: the YAML's other crop sides stay
    assert load_dataset_config("tum_rgbd", {"crop": {"left": 2}}).options["crop"] == [2, 8, 16, 8]


@pytest.mark.parametrize("override, message", [
    ("strid=3", "unknown key.*'strid' \\(did you mean 'stride'\\?\\)"),
    ("stride=three", "stride: expected an integer"),
    ("stride=0", "stride must be >= 1"),
    ("resize=[512]", "resize must be \\[W, H\\]"),
    ("missing_images=ignore", "'ignore' is not one of 'error', 'skip'"),
    ("crop={lft: 3}", "crop keys are left/top/right/bottom"),
    ("stride", "must look like key=value"),
])
def test_bad_overrides_are_errors(override, message):
    with pytest.raises(ConfigError, match=message):
        load_dataset_config("kitti", [override])


def test_unknown_dataset():
    with pytest.raises(RegistryError, match="did you mean kitti"):
        load_dataset_config("kiti")


def test_adapter_rejects_unknown_options(tmp_path):
    with pytest.raises(ConfigError, match="unknown key"):
        KittiOdometry(tmp_path, strides=2)
