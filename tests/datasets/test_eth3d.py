"""ETH3D SLAM: the real calibration.txt layout (no trailing newline) in a generated sequence."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from romeo_harness.core.errors import DatasetError, DatasetNotFound
from romeo_harness.datasets.eth3d import Eth3dSlam
from romeo_harness.run.dataset_config import load_dataset_config
from tests.datasets.conftest import need
from tests.datasets.layouts import make_tum_like, write_png


@pytest.fixture
def cables(real_data, tmp_path):
    calib = need(real_data / "eth3d_slam" / "calibration_third_party" / "droid_slam_calib_eth.txt")
    assert not calib.read_bytes().endswith(b"\n")
    make_tum_like(tmp_path, "cables_1", n=4, gt_from=2, calibration=calib.read_text())
    for image in (tmp_path / "cables_1" / "rgb").iterdir():
        write_png(image, 739, 458)
    for depth in (tmp_path / "cables_1" / "depth").iterdir():
        cv2.imwrite(str(depth), np.full((458, 739), 12_345, np.uint16))
    return tmp_path


def test_calibration_depth_and_partial_gt(cables):
    seq = Eth3dSlam(cables).load("cables")  # scene name -> the one cables_* folder
    np.testing.assert_allclose(seq.camera.K[[0, 1, 0, 1], [0, 1, 2, 2]],
                               [726.21081542969, 726.21081542969, 359.2048034668, 202.47247314453])
    assert seq.camera.dist is None and seq.environment == "indoor"
    frame = seq.load_frame(0)
    assert frame.image.shape == (458, 739, 3)
    np.testing.assert_allclose(frame.depth_m, 12_345 / 5000)
    assert len(seq) == 4 and len(seq.gt) == 2  # GT covers the last two frames only
    assert seq.gt.timestamps_s[0] == pytest.approx(seq.timestamps_s[2])


def test_droid_resolution_from_config(cables):
    options = load_dataset_config("eth3d").options
    seq = Eth3dSlam(cables, **options).load("cables_1")
    frame = seq.load_frame(0)
    assert frame.image.shape == (344, 560, 3) and frame.depth_m.shape == (344, 560)
    assert seq.camera.fx == pytest.approx(726.21081542969 * 563 / 739)


def test_ambiguous_scene_needs_a_recording(cables):
    make_tum_like(cables, "cables_2")
    with pytest.raises(DatasetError, match="recordings.cables=<folder>"):
        Eth3dSlam(cables, recordings={"cables": None}).load("cables")
    with pytest.raises(DatasetNotFound, match="ambiguous"):
        Eth3dSlam(cables).load("cables")
    assert Eth3dSlam(cables, recordings={"cables": "cables_2"}).load("cables").camera.fx == 20.0
