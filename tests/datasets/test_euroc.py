"""EuRoC: camera-frame GT (T_BS applied) on the real V1_01 sample, native GT of V1_02."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from romeo_harness.core.errors import DatasetError
from romeo_harness.core.formats import read_euroc, read_tum, write_euroc
from romeo_harness.datasets.euroc import EurocMav
from tests.datasets.conftest import need
from tests.datasets.layouts import write_png


def real_body_from_cam(sensor_yaml) -> np.ndarray:
    text = "\n".join(line for line in sensor_yaml.read_text().splitlines() if not line.startswith("%"))
    return np.array(yaml.safe_load(text)["T_BS"]["data"], dtype=float).reshape(4, 4)


@pytest.fixture
def v101(real_data, tmp_path):
    """V1_01_easy with a native state_groundtruth data.csv written from evo's V101_gt.txt.

    The sample lacks the native GT file; V101_gt.txt is the same GT (body frame) at camera
    times in TUM format, so the adapter is exercised on the native layout it expects.
    """
    src = need(real_data / "euroc_mav" / "V1_01_easy" / "mav0")
    gt_tum = need(real_data / "euroc_mav" / "estimates" / "evo_pr746" / "V101_gt.txt")
    cam = tmp_path / "V1_01_easy" / "mav0" / "cam0"
    cam.mkdir(parents=True)
    for name in ("data", "data.csv", "sensor.yaml"):
        (cam / name).symlink_to(src / "cam0" / name)
    write_euroc(tmp_path / "V1_01_easy" / "mav0" / "state_groundtruth_estimate0" / "data.csv",
                read_tum(gt_tum))
    return tmp_path, read_tum(gt_tum), real_body_from_cam(src / "cam0" / "sensor.yaml")


def test_v101_gt_is_the_camera_not_the_body(v101):
    root, body_gt, body_from_cam = v101
    seq = EurocMav(root, max_frames=50).load("V101")
    assert len(seq) == 50 and seq.environment == "indoor"
    assert seq.timestamps_s[0] == pytest.approx(1403715273.262142976, abs=1e-6)  # ns -> s once
    gt = seq.gt
    np.testing.assert_allclose(gt.timestamps_s, body_gt.timestamps_s, atol=1e-9)
    lever_m = np.linalg.norm(body_from_cam[:3, 3])
    assert lever_m == pytest.approx(0.069, abs=0.001)
    offsets = np.linalg.norm(gt.positions_m - body_gt.positions_m, axis=1)
    np.testing.assert_allclose(offsets, lever_m, atol=1e-6)  # the lever arm, every pose
    np.testing.assert_allclose(gt.rotations, body_gt.rotations @ body_from_cam[:3, :3], atol=1e-6)
    np.testing.assert_allclose(
        gt.positions_m, body_gt.positions_m + body_gt.rotations @ body_from_cam[:3, 3], atol=1e-6)


def test_v101_frames_are_undistorted_grey_as_rgb(v101):
    root, _, _ = v101
    seq = EurocMav(root, max_frames=2).load("V1_01_easy")
    frame = seq.load_frame(1)
    assert frame.image.shape == (480, 752, 3)
    assert np.array_equal(frame.image[..., 0], frame.image[..., 2])  # grey replicated
    np.testing.assert_array_equal(seq.camera.K, [[458.654, 0, 367.215], [0, 457.296, 248.375], [0, 0, 1]])
    assert seq.camera.dist is None


def test_v101_sample_reports_its_missing_images(v101):
    root, _, _ = v101
    with pytest.raises(DatasetError, match=r"data.csv lists 95 frames but 45 images are missing "
                                           r"\(first: mav0/cam0/data/1403715275762142976.png\)"):
        EurocMav(root).load("V1_01_easy")


def test_v102_native_ground_truth_reads(real_data, tmp_path):
    """The complete native 17-column GT of V1_02, under V1_01's (shared) cam0 calibration."""
    gt_csv = need(real_data / "euroc_mav" / "V1_02_medium" / "mav0" / "state_groundtruth_estimate0"
                  / "data.csv")
    sensor = need(real_data / "euroc_mav" / "V1_01_easy" / "mav0" / "cam0" / "sensor.yaml")
    seq_dir = tmp_path / "V1_02_medium" / "mav0"
    (seq_dir / "state_groundtruth_estimate0").mkdir(parents=True)
    (seq_dir / "state_groundtruth_estimate0" / "data.csv").symlink_to(gt_csv)
    (seq_dir / "cam0").mkdir()
    (seq_dir / "cam0" / "sensor.yaml").symlink_to(sensor)
    body = read_euroc(gt_csv)
    stamps_ns = np.round(body.timestamps_s[:3] * 1e9).astype(np.int64)
    (seq_dir / "cam0" / "data.csv").write_text(
        "#timestamp [ns],filename\n" + "".join(f"{n},{n}.png\n" for n in stamps_ns))
    for n in stamps_ns:
        write_png(seq_dir / "cam0" / "data" / f"{n}.png", 752, 480, channels=1)
    seq = EurocMav(tmp_path).load("V102")
    n_rows = sum(1 for line in gt_csv.read_text().splitlines() if line and not line.startswith("#"))
    assert len(seq.gt) == n_rows > 10_000
    assert np.median(np.diff(seq.gt.timestamps_s)) == pytest.approx(0.005, abs=1e-4)  # 200 Hz
    body_from_cam = real_body_from_cam(sensor)
    np.testing.assert_allclose(seq.gt.world_from_cam, body.world_from_cam @ body_from_cam, atol=1e-12)
