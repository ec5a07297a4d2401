"""TUM RGB-D on the real fr1/rpy sample (30 of 723 images present) and generated folders."""

from __future__ import annotations

import logging

import cv2
import numpy as np
import pytest

from romeo_harness.core.errors import DatasetError
from romeo_harness.core.formats import read_tum
from romeo_harness.datasets.tum_rgbd import TUM_CAMERAS, TumRgbd
from romeo_harness.run.dataset_config import load_dataset_config
from tests.datasets.conftest import need
from tests.datasets.layouts import make_tum_like

FR1_K = np.array([[517.3, 0, 318.6], [0, 516.5, 255.3], [0, 0, 1]])
FR1_DIST = np.array(TUM_CAMERAS["fr1"][1])


@pytest.fixture
def tum_root(real_data):
    return need(real_data / "tum_rgbd" / "rgbd_dataset_freiburg1_rpy").parent


def listed(path, column=1):
    return [line.split()[column] for line in path.read_text().splitlines() if not line.startswith("#")]


def test_fr1_rpy_first_30_frames_are_undistorted_with_fr1_intrinsics(tum_root):
    seq = TumRgbd(tum_root, max_frames=30).load("rgbd_dataset_freiburg1_rpy")
    assert len(seq) == 30 and seq.environment == "indoor" and seq.has_depth
    np.testing.assert_array_equal(seq.camera.K, FR1_K)
    assert seq.camera.dist is None  # undistorted: the method gets a pinhole camera
    frame = seq.load_frame(0)
    raw_bgr = cv2.imread(str(seq.frame_paths[0]))
    expected = cv2.undistort(raw_bgr, FR1_K, FR1_DIST)[:, :, ::-1]  # BGR -> RGB
    assert np.abs(frame.image.astype(int) - expected).mean() < 1.0  # remap applied, RGB order
    assert np.abs(frame.image.astype(int) - raw_bgr[:, :, ::-1]).mean() > 3.0
    assert frame.depth_m.dtype == np.float32 and frame.depth_m.shape == (480, 640)
    raw_depth_m = cv2.imread(str(tum_root / "rgbd_dataset_freiburg1_rpy" / listed(
        tum_root / "rgbd_dataset_freiburg1_rpy" / "depth.txt")[0]), cv2.IMREAD_UNCHANGED) / 5000.0
    assert set(np.unique(frame.depth_m)) <= set(np.unique(raw_depth_m.astype(np.float32)))
    assert 0.3 < np.median(frame.depth_m[frame.depth_m > 0]) < 5.0  # metres, indoor
    gt = read_tum(tum_root / "rgbd_dataset_freiburg1_rpy" / "groundtruth.txt")
    np.testing.assert_array_equal(seq.gt.world_from_cam, gt.world_from_cam)


def test_fr1_rpy_droid_preprocessing_from_config(tum_root):
    options = load_dataset_config("tum_rgbd", ["max_frames=3"]).options
    seq = TumRgbd(tum_root, **options).load("fr1/rpy")  # short name works too
    frame = next(iter(seq))
    assert frame.image.shape == (240, 320, 3) and (seq.camera.width, seq.camera.height) == (320, 240)
    assert len(seq) == 3 and seq.timestamps_s[1] == pytest.approx(float(listed(
        tum_root / "rgbd_dataset_freiburg1_rpy" / "rgb.txt", 0)[2]))  # stride 2
    sx, sy = 352 / 640, 256 / 480
    np.testing.assert_allclose(
        seq.camera.K,
        [[517.3 * sx, 0, (318.6 + 0.5) * sx - 0.5 - 16], [0, 516.5 * sy, (255.3 + 0.5) * sy - 0.5 - 8],
         [0, 0, 1]],
    )


def test_fr1_rpy_missing_images_are_an_error_naming_the_first(tum_root):
    folder = tum_root / "rgbd_dataset_freiburg1_rpy"
    first_missing = listed(folder / "rgb.txt")[30]
    with pytest.raises(DatasetError, match="rgb.txt lists 723 frames but 693 images are missing") as exc:
        TumRgbd(tum_root).load("rgbd_dataset_freiburg1_rpy")
    assert f"(first: {first_missing})" in str(exc.value)


def test_fr1_rpy_skip_warns_with_the_count(tum_root, caplog):
    with caplog.at_level(logging.WARNING):
        seq = TumRgbd(tum_root, missing_images="skip").load("rgbd_dataset_freiburg1_rpy")
    assert len(seq) == 30
    assert "693 images are missing" in caplog.text


def test_fr2_intrinsics_and_repeated_gt_stamp(real_data, tmp_path):
    """fr2 intrinsics from the folder name; TUM's own fr2/desk GT repeats a stamp."""
    gt = need(real_data / "tum_rgbd" / "rgbd_dataset_freiburg2_desk" / "groundtruth.txt")
    make_tum_like(tmp_path, "rgbd_dataset_freiburg2_desk", n=3, calibration=None)
    (tmp_path / "rgbd_dataset_freiburg2_desk" / "groundtruth.txt").unlink()
    (tmp_path / "rgbd_dataset_freiburg2_desk" / "groundtruth.txt").symlink_to(gt)
    seq = TumRgbd(tmp_path, undistort=False).load("fr2/desk")
    np.testing.assert_array_equal(seq.camera.K[[0, 1, 0, 1], [0, 1, 2, 2]], [520.9, 521.0, 325.1, 249.7])
    np.testing.assert_array_equal(seq.camera.dist, TUM_CAMERAS["fr2"][1])  # undistort=false keeps it
    assert len(seq.gt) == len(read_tum(gt, duplicates="first"))
    with pytest.raises(DatasetError, match="groundtruth.txt"):
        TumRgbd(tmp_path, gt_duplicates="error").load("fr2/desk")


def test_unknown_camera_needs_intrinsics(tmp_path):
    make_tum_like(tmp_path, "my_recording", calibration=None)
    with pytest.raises(DatasetError, match="set camera=fr1"):
        TumRgbd(tmp_path).load("my_recording")
    seq = TumRgbd(tmp_path, intrinsics=[20, 21, 15, 11]).load("my_recording")
    assert (seq.camera.fx, seq.camera.fy) == (20, 21)
    assert TumRgbd(tmp_path, camera="fr3").load("my_recording").camera.fx == 535.4


def test_depth_association_tolerance(tmp_path):
    make_tum_like(tmp_path, "rgbd_dataset_freiburg3_x")
    assert TumRgbd(tmp_path).load("rgbd_dataset_freiburg3_x").load_frame(0).depth_m is not None
    seq = TumRgbd(tmp_path, depth_max_dt_s=0.001).load("rgbd_dataset_freiburg3_x")
    assert seq.load_frame(0).depth_m is None and not seq.has_depth
    frame = TumRgbd(tmp_path).load("rgbd_dataset_freiburg3_x").load_frame(1)
    np.testing.assert_allclose(frame.depth_m, 5100 / 5000)  # uint16 / 5000 = metres
