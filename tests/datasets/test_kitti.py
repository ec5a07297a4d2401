"""KITTI 00: real poses and times.txt, generated calib.txt and images (absent in the sample)."""

from __future__ import annotations

import numpy as np
import pytest

from romeo_harness.core.errors import DatasetError
from romeo_harness.core.formats import read_kitti, read_kitti_times
from romeo_harness.datasets.kitti import KittiOdometry, read_calib
from tests.datasets.conftest import need
from tests.datasets.layouts import kitti_calib_text, make_kitti, write_png

# ORB-SLAM2's KITTI00-02.yaml intrinsics and the standard 00-02 P2 4th column.
FX, CX, CY = 718.856, 607.1928, 185.2157
P2_T = (4.538225e01, -1.130160e-01, 3.779761e-03)


@pytest.fixture
def kitti00(real_data, tmp_path):
    poses = need(real_data / "kitti_odometry" / "dataset" / "poses" / "00.txt")
    times = need(real_data / "kitti_odometry" / "dataset" / "sequences" / "00" / "times.txt")
    seq = tmp_path / "dataset" / "sequences" / "00"
    seq.mkdir(parents=True)
    (seq / "times.txt").symlink_to(times)
    (seq / "calib.txt").write_text(kitti_calib_text(FX, CX, CY, P2_T))
    (tmp_path / "dataset" / "poses").mkdir()
    (tmp_path / "dataset" / "poses" / "00.txt").symlink_to(poses)
    colours = [write_png(seq / "image_2" / f"{i:06d}.png", 1241, 376, value=i) for i in range(5)]
    return tmp_path, poses, times, colours


def test_kitti00_end_to_end(kitti00):
    root, poses, times, colours = kitti00
    seq = KittiOdometry(root, max_frames=5).load("00")
    assert len(seq) == 5 and seq.environment == "outdoor"
    np.testing.assert_array_equal(seq.camera.K, [[FX, 0, CX], [0, FX, CY], [0, 0, 1]])  # P2's K
    frame = seq.load_frame(2)
    np.testing.assert_array_equal(frame.image, colours[2][:, :, ::-1])  # BGR file -> RGB frame
    np.testing.assert_array_equal(seq.timestamps_s, read_kitti_times(times)[:5])


def test_kitti00_gt_is_camera_2(kitti00):
    root, poses, times, _ = kitti00
    gt = KittiOdometry(root, max_frames=5).load("00").gt
    cam0 = read_kitti(poses, times=times)
    assert len(gt) == 4541
    np.testing.assert_array_equal(gt.timestamps_s, read_kitti_times(times))  # stamps from times.txt
    # P2 = K [I | t]: camera 2's centre sits at -t in camera 0 (t = K^-1 P2[:, 3]).
    t = np.linalg.solve(np.array([[FX, 0, CX], [0, FX, CY], [0, 0, 1]]), np.array(P2_T))
    assert np.linalg.norm(t) == pytest.approx(0.06, abs=0.002) and t[0] > 0
    np.testing.assert_allclose(gt.positions_m[0], -t, atol=1e-9)  # first cam0 pose is identity
    np.testing.assert_allclose(gt.positions_m, cam0.positions_m - cam0.rotations @ t, atol=1e-9)
    np.testing.assert_array_equal(gt.rotations, cam0.rotations)  # rectified: same rotation


def test_kitti00_stride_keeps_times(kitti00):
    root, _, times, _ = kitti00
    seq = KittiOdometry(root, stride=3, max_frames=2).load("0")
    np.testing.assert_array_equal(seq.timestamps_s, read_kitti_times(times)[[0, 3]])


def test_kitti00_missing_images_named(kitti00):
    root, *_ = kitti00
    with pytest.raises(DatasetError, match=r"times.txt lists 4541 frames but 4536 images are "
                                           r"missing \(first: image_2/000005.png\)"):
        KittiOdometry(root).load("00")


def test_sequences_without_public_poses(tmp_path):
    make_kitti(tmp_path, "11", poses=False)
    assert KittiOdometry(tmp_path).load("11").gt is None  # 11-21 have no public GT
    make_kitti(tmp_path, "05", poses=False)
    with pytest.raises(DatasetError, match="poses/05.txt: ground truth not found"):
        KittiOdometry(tmp_path).load("05")
    assert KittiOdometry(tmp_path, require_gt=False).load("05").gt is None


def test_image_size_must_match_calibration(tmp_path):
    make_kitti(tmp_path)
    write_png(tmp_path / "dataset" / "sequences" / "00" / "image_2" / "000002.png", 40, 24)
    seq = KittiOdometry(tmp_path).load("00")
    with pytest.raises(DatasetError, match="000002.png: image is 40x24 but the calibration is for 32x24"):
        seq.load_frame(2)


def test_calib_requires_all_projections(tmp_path):
    path = tmp_path / "calib.txt"
    path.write_text("\n".join(kitti_calib_text().splitlines()[:2]) + "\n")
    with pytest.raises(DatasetError, match="calib.txt: missing P2, P3"):
        read_calib(path)


def test_grey_only_download_names_the_cameras_present(real_sequences):
    """KITTI 00 frames 0-149 as downloaded in data_odometry_gray: image_0 only."""
    root = need(real_sequences / "kitti_odometry")
    with pytest.raises(DatasetError, match=r"image_2: not found; sequences/00 has image_0 only; "
                                           r"set camera: image_0"):
        KittiOdometry(root).load("00")
    seq = KittiOdometry(root, camera="image_0").load("00")
    assert len(seq) == 150 and (seq.camera.width, seq.camera.height) == (1241, 376)
    frame = seq.load_frame(149).image
    assert frame.shape == (376, 1241, 3) and (frame[..., 0] == frame[..., 2]).all()  # grey
    poses = read_kitti(root / "dataset" / "poses" / "00.txt",
                       times=root / "dataset" / "sequences" / "00" / "times.txt")
    np.testing.assert_array_equal(seq.gt.world_from_cam, poses.world_from_cam)  # P0: cam0 itself


def test_camera_auto_takes_the_colour_camera_where_there_is_one(kitti00, real_sequences):
    """``camera: auto`` (make table-real, any copy of the data): image_2 with its P2 and the
    ground truth moved to it where the copy has it; the grey image_0 of a grey-only copy."""
    root, poses, times, _ = kitti00
    (root / "dataset" / "sequences" / "00" / "image_0").mkdir()
    auto = KittiOdometry(root, camera="auto", max_frames=5).load("00")
    colour = KittiOdometry(root, max_frames=5).load("00")
    assert auto.frame_paths == colour.frame_paths and auto.frame_paths[0].parent.name == "image_2"
    np.testing.assert_array_equal(auto.gt.world_from_cam, colour.gt.world_from_cam)
    grey_root = need(real_sequences / "kitti_odometry")
    grey = KittiOdometry(grey_root, camera="auto").load("00")
    assert grey.frame_paths[0].parent.name == "image_0" and len(grey) == 150
    empty = root / "empty" / "sequences" / "00"
    empty.mkdir(parents=True)
    (empty / "times.txt").write_text("0.0\n0.1\n")
    with pytest.raises(DatasetError, match="no image folder; sequences/00 has no image_0"):
        KittiOdometry(root / "empty", camera="auto").load("00")


def test_camera_hint_lists_every_camera_folder(tmp_path):
    make_kitti(tmp_path, "00")
    seq_dir = tmp_path / "dataset" / "sequences" / "00"
    (seq_dir / "image_3").mkdir()
    with pytest.raises(DatasetError, match="sequences/00 has image_2, image_3; set camera: to one "
                                           "of them"):
        KittiOdometry(tmp_path, camera="image_0").load("00")
