"""Missing or malformed files: each is a DatasetError that names the file (and line)."""

from __future__ import annotations

import pytest

from romeo_harness.core.errors import DatasetError
from romeo_harness.run.plugins import DATASETS
from tests.datasets.layouts import LAYOUTS


def broken(tmp_path, key, relpath, text=None):
    """Build the tiny layout of ``key``, then delete (text None) or overwrite one file."""
    layout = LAYOUTS[key]
    root, name = layout.build(tmp_path), layout.sequence
    path = next(root.rglob(relpath)) if "*" in relpath else root / relpath
    if text is None:
        path.unlink()
    else:
        path.write_text(text)
    return DATASETS.get(key)(root), name, path


CASES = [
    ("tum_rgbd", "rgbd_dataset_freiburg3_tiny/rgb.txt", None, "rgb.txt: file not found"),
    ("tum_rgbd", "rgbd_dataset_freiburg3_tiny/rgb.txt", "100.0 rgb/a.png extra\n", r"rgb.txt:1: 3 values"),
    ("tum_rgbd", "rgbd_dataset_freiburg3_tiny/rgb.txt", "1.0 rgb/a.png\n0.5 rgb/b.png\n",
     r"rgb.txt:2: timestamp 0.5 does not increase"),
    ("tum_rgbd", "rgbd_dataset_freiburg3_tiny/groundtruth.txt", "1 2 3\n", r"groundtruth.txt:1: 3 values"),
    ("tum_rgbd", "rgbd_dataset_freiburg3_tiny/groundtruth.txt", None,
     "groundtruth.txt: ground truth not found"),
    ("eth3d", "cables_1/calibration.txt", "726.2 726.2 359.2", r"calibration.txt: expected one line"),
    ("eth3d", "cables_1/calibration.txt", "726.2 726.2 x 202.4", r"calibration.txt:1: 'x' is not a number"),
    ("euroc", "V1_01_easy/mav0/cam0/sensor.yaml", "%YAML:1.0\nintrinsics: [20, 20, 15.5, 11.5]\n"
     "resolution: [32, 24]\ndistortion_coefficients: [0, 0, 0, 0]\n",
     r"sensor.yaml: 'T_BS' must hold 16"),
    ("euroc", "V1_01_easy/mav0/cam0/data.csv", "#t,f\n12.5x,a.png\n",
     r"data.csv:2: '12.5x' is not an integer nanosecond"),
    ("euroc", "V1_01_easy/mav0/state_groundtruth_estimate0/data.csv", "#h\n1,2,3\n",
     r"state_groundtruth_estimate0/data.csv:2: 3 values"),
    ("kitti", "dataset/sequences/00/calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n", "calib.txt: missing P1"),
    ("kitti", "dataset/sequences/00/calib.txt", "P0 1 2\n", r"calib.txt:1: expected 'KEY: 12 values'"),
    ("kitti", "dataset/sequences/00/times.txt", None, "times.txt: file not found"),
    ("kitti", "dataset/poses/00.txt", "1 0 0\n", r"poses/00.txt:1: 3 values"),
    ("four_seasons", "recording_2020-01-01_00-00-00/Transformations.txt", "# GNSS scale\n1.0\n",
     "Transformations.txt: missing or malformed 'transform_S_AS'"),
    ("four_seasons", "recording_2020-01-01_00-00-00/GNSSPoses.txt", "# h\n1602074877357449216,0,0,zz,0,0,0,1,1,2\n",
     r"GNSSPoses.txt:2: 'zz' is not a number"),
    ("four_seasons", "calibration/undistorted_calib_0.txt", "KannalaBrandt 1 2 3 4\n32 24\n",
     "undistorted_calib_0.txt: expected 'Pinhole"),
    ("four_seasons", "recording_2020-01-01_00-00-00/times.txt", None, "times.txt: file not found"),
    ("cambridge", "ShopFacade/dataset_test.txt", "h\nh\n\nseq1/frame00003.png 1 2 3 1 0 0\n",
     r"dataset_test.txt:4: 7 values"),
    ("cambridge", "ShopFacade/dataset_test.txt", "h\nh\n\nseq1/frame00003.png 1 2 3 2 0 0 0\n",
     r"dataset_test.txt:4: quaternion norm 2"),
    ("cambridge", "ShopFacade/dataset_train.txt", None, "dataset_train.txt: file not found"),
]


@pytest.mark.parametrize("key, relpath, text, message", CASES, ids=[f"{c[0]}-{c[1].split('/')[-1]}-{i}"
                                                                   for i, c in enumerate(CASES)])
def test_malformed_file_is_named(tmp_path, key, relpath, text, message):
    adapter, name, path = broken(tmp_path, key, relpath, text)
    with pytest.raises(DatasetError, match=message) as exc:
        adapter.load(name)
    assert path.name in str(exc.value)
    assert any(message.split(":")[0].replace("\\", "") in p for p in adapter.check(name))


@pytest.mark.parametrize("key", sorted(LAYOUTS))
def test_corrupt_image_is_named_when_read(tmp_path, key):
    layout = LAYOUTS[key]
    adapter = DATASETS.get(key)(layout.build(tmp_path))
    seq = adapter.load(layout.sequence)
    seq.frame_paths[1].write_bytes(b"\x89PNG\r\n\x1a\n truncated")
    with pytest.raises(DatasetError, match=f"{seq.frame_paths[1].name}: cannot read image"):
        seq.load_frame(1)


def test_missing_depth_map_is_named(tmp_path):
    adapter, name, path = broken(tmp_path, "tum_rgbd", "rgbd_dataset_freiburg3_tiny/depth/*.png")
    with pytest.raises(DatasetError, match=rf"depth.txt lists 4 frames but 1 depth maps are missing "
                                           rf"\(first: depth/{path.name}\)"):
        adapter.load(name)
    assert adapter.__class__(adapter.root, load_depth=False).load(name).has_depth is False
