"""4Seasons: real calibration, GNSS poses and Transformations; the GT comes out in metres."""

from __future__ import annotations

import numpy as np
import pytest

from romeo_harness.core.errors import DatasetError
from romeo_harness.core.geometry import matrix_from_quat_xyzw
from romeo_harness.datasets.four_seasons import FourSeasons, enu_from_slam, read_transformations
from tests.datasets.conftest import need
from tests.datasets.layouts import make_four_seasons, write_png

RECORDING = "recording_2020-10-07_14-47-51"


@pytest.fixture
def recording(real_data, tmp_path):
    """The real recording's text files plus generated images for its first 5 frames."""
    src = need(real_data / "fourseasons" / RECORDING)
    (tmp_path / "calibration").symlink_to(need(real_data / "fourseasons" / "calibration"))
    seq = tmp_path / RECORDING
    seq.mkdir()
    for name in ("GNSSPoses.txt", "Transformations.txt", "times.txt"):
        (seq / name).symlink_to(src / name)
    first_ns = [line.split()[0] for line in (src / "times.txt").read_text().splitlines()[:5]]
    for ns in first_ns:
        write_png(seq / "undistorted_images" / "cam0" / f"{ns}.png", 800, 400, channels=1)
    return tmp_path, src


def raw_gnss(src):
    table = np.loadtxt(src / "GNSSPoses.txt", delimiter=",", comments="#")
    return table[:, 0] * 1e-9, table[:, 1:4], table[:, 4:8], table[:, 8]


def test_calibration_and_frames(recording):
    root, _ = recording
    seq = FourSeasons(root, max_frames=5).load(RECORDING)
    assert len(seq) == 5 and seq.environment == "outdoor"
    assert (seq.camera.width, seq.camera.height) == (800, 400)
    np.testing.assert_allclose(seq.camera.K[[0, 1, 0, 1], [0, 1, 2, 2]],
                               [501.4757919305817, 501.4757919305817, 421.7953735163109, 167.65799492501083])
    assert seq.load_frame(0).image.shape == (400, 800, 3)
    assert seq.timestamps_s[1] == pytest.approx(1602074877.390449152, abs=1e-6)


def test_gt_is_metric_car_motion(recording):
    """The converted keyframe poses move like a car in a town, in metres and ENU axes.

    The scale is exactly the GNSS scale (0.962356 here); speeds are those of urban
    driving; in ENU the camera's y axis points down and the track is flat (a 2 km loop
    with 3 m height change), which the raw SLAM-world poses are not (23 m).
    """
    root, src = recording
    gt = FourSeasons(root, max_frames=5).load(RECORDING).gt
    stamps_s, raw_pos, raw_quat, scale = raw_gnss(src)
    assert len(gt) == len(stamps_s) == 2874 and np.all(scale == 0.962356)
    steps_m = np.linalg.norm(np.diff(gt.positions_m, axis=0), axis=1)
    raw_steps = np.linalg.norm(np.diff(raw_pos, axis=0), axis=1)
    np.testing.assert_allclose(steps_m, 0.962356 * raw_steps, rtol=1e-9, atol=1e-9)
    speed_mps = steps_m / np.diff(gt.timestamps_s)
    assert 4.0 < np.median(speed_mps) < 15.0  # 14-54 km/h
    assert speed_mps.max() < 25.0  # < 90 km/h
    assert 1500 < gt.path_length_m() < 3000
    extent = np.ptp(gt.positions_m, axis=0)
    assert extent[2] < 0.01 * extent[:2].max() < 0.01 * 1000
    assert np.ptp(raw_pos[:, 2]) > 0.03 * np.ptp(raw_pos[:, :2], axis=0).max()
    down = gt.rotations[:, :, 1]  # camera y axis in ENU
    assert np.median(down[:, 2]) < -0.99
    # R_enu = R_enu_from_w R_S_AS R_slam (libartipy; scale leaves rotations alone)
    sim = enu_from_slam(read_transformations(src / "Transformations.txt"), 0.962356)
    np.testing.assert_allclose(gt.rotations, sim.rotation @ matrix_from_quat_xyzw(raw_quat), atol=1e-12)


def test_conversion_order_follows_libartipy(tmp_path):
    """p_enu = enu_from_w (s (S_from_AS p)): rotate, scale, then leave the world frame."""
    transforms = {
        "transform_S_AS": [1.0, 0.0, 0.0, 0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)],  # yaw 90
        "transform_w_gpsw": [0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 1.0],  # w_from_gpsw: gpsw origin 5 m up
    }
    sim = enu_from_slam(transforms, 2.0)
    np.testing.assert_allclose(sim.apply_to_points(np.array([[1.0, 0.0, 0.0]])), [[2.0, 2.0, -5.0]],
                               atol=1e-12)


def test_unconfigured_scene_alias_is_explained(tmp_path):
    make_four_seasons(tmp_path)
    with pytest.raises(DatasetError, match="recordings.office_loop=recording_"):
        FourSeasons(tmp_path, recordings={"office_loop": None}).load("office_loop")
    seq = FourSeasons(tmp_path, recordings={"office_loop": "recording_2020-01-01_00-00-00"}).load("office_loop")
    np.testing.assert_allclose(seq.gt.positions_m[:, 0], [0.0, 2.0, 4.0])  # 0.5 m * i * scale 2
