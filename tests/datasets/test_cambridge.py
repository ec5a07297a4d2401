"""Cambridge: the real ShopFacade split files (paths prefixed by a third party) and a tiny scene."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.errors import DatasetError
from romeo_harness.datasets.cambridge import (
    CambridgeLandmarks,
    read_split_file,
    world_from_cam_of_rows,
)
from tests.datasets.conftest import need
from tests.datasets.layouts import make_cambridge, write_png


@pytest.fixture
def shop(real_data):
    return need(real_data / "cambridge_landmarks" / "_third_party_modified" / "ShopFacade")


def raw_rows(path):
    lines = path.read_text().splitlines()[3:]
    return [line.split() for line in lines if line.strip()]


@pytest.mark.parametrize("split, count", [("dataset_train.txt", 231), ("dataset_test.txt", 103)])
def test_split_poses_are_world_from_cam(shop, split, count):
    rows = read_split_file(shop / split)
    raw = raw_rows(shop / split)
    assert len(rows) == len(raw) == count
    assert rows[0].file == raw[0][0].split("/")[-1] and rows[0].seq == raw[0][0].split("/")[-2]
    poses = world_from_cam_of_rows(rows)
    xyz = np.array([[float(v) for v in r[1:4]] for r in raw])
    wpqr = np.array([[float(v) for v in r[4:8]] for r in raw])
    np.testing.assert_array_equal(poses[:, :3, 3], xyz)  # translation = the camera centre
    cam_from_world = Rotation.from_quat(wpqr[:, [1, 2, 3, 0]]).as_matrix()
    np.testing.assert_allclose(poses[:, :3, :3], np.swapaxes(cam_from_world, 1, 2), atol=1e-12)


def test_frame_rate_gives_walking_speed(shop):
    """At the default 2 Hz consecutive frames imply a walk (22 m/s if it were 30 Hz)."""
    rows = sorted((r for r in read_split_file(shop / "dataset_train.txt") if r.seq == "seq2"),
                  key=lambda r: r.frame)
    centres = np.stack([r.centre_m for r in rows])
    frames = np.array([r.frame for r in rows])
    consecutive = np.diff(frames) == 1
    speed_mps = np.linalg.norm(np.diff(centres, axis=0), axis=1)[consecutive] * 2.0
    assert 0.8 < np.median(speed_mps) < 2.5


def test_shop_facade_videos_from_both_splits(shop, tmp_path):
    scene = tmp_path / "ShopFacade"
    scene.mkdir()
    for name in ("dataset_train.txt", "dataset_test.txt"):
        (scene / name).symlink_to(shop / name)
    rows = [r for r in read_split_file(shop / "dataset_test.txt") if r.seq == "seq1"]
    first = sorted(r.frame for r in rows)[:3]
    for frame in first:
        write_png(scene / "seq1" / f"frame{frame:05d}.png", 1920, 1080)
    adapter = CambridgeLandmarks(tmp_path, max_frames=3, focal_px=1670.0)
    assert adapter.sequence_names() == ["ShopFacade/seq1", "ShopFacade/seq2", "ShopFacade/seq3"]
    seq = adapter.load("ShopFacade/seq1")
    np.testing.assert_allclose(seq.timestamps_s, np.array(first) / 2.0)
    assert len(seq.gt) == len(rows) and np.all(np.diff(seq.gt.timestamps_s) > 0)
    np.testing.assert_array_equal(seq.camera.K, [[1670, 0, 959.5], [0, 1670, 539.5], [0, 0, 1]])
    assert seq.environment == "outdoor" and seq.notes
    assert adapter.sequence_dir("ShopFacade").name == "seq3"  # most test frames (67 vs 36)
    with pytest.raises(DatasetError, match="reconstruction.nvm: file not found"):
        CambridgeLandmarks(tmp_path, max_frames=3).load("ShopFacade/seq1")


def test_nvm_focal_and_image_centre(tmp_path):
    make_cambridge(tmp_path)
    seq = CambridgeLandmarks(tmp_path).load("ShopFacade/seq1")
    assert seq.camera.fx == seq.camera.fy == 22.5  # median of 21..24
    assert (seq.camera.cx, seq.camera.cy) == (15.5, 11.5)
    np.testing.assert_allclose(seq.gt.positions_m[:, 0], [0.7, 1.4, 2.1, 2.8])
    assert len(CambridgeLandmarks(tmp_path, split="test").load("ShopFacade/seq1")) == 2
