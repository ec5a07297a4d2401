"""Each writer produces its dataset's native layout, and the ground truth round-trips.

Layout details (file names, header lines, column counts) are checked against the real
samples where they are available; poses read back with harness.io, after undoing the
dataset's convention (EuRoC T_BS, KITTI cam0 -> cam2, 4Seasons scale, Cambridge
world-to-camera quaternions), equal the generator's camera poses.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from romeo_harness.core.formats import read_euroc, read_kitti, read_kitti_times, read_tum
from romeo_harness.core.geometry import invert_se3, matrix_from_quat_xyzw
from romeo_harness.datasets.synthetic.render import render_depth
from romeo_harness.datasets.synthetic.suite import MARKER, build_scene, plan_motion

POSE_ATOL = 2e-6  # independent of the exact round trip in test_adapters.py (1e-9) (KITTI: 10 significant digits)


def _poses(spec, stamps_ns, video_index=0):
    """The generator's poses of the imaging camera at the given stamps."""
    motion = plan_motion(spec, build_scene(spec), video_index)
    stamps_ns = np.asarray(stamps_ns, np.int64)
    return motion.world_from_cam((stamps_ns - stamps_ns[0]) / 1e9)


def _us_text_to_ns(text: str) -> int:
    whole, frac = text.split(".")
    return int(whole) * 10**9 + int(frac.ljust(6, "0")) * 1000


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def _real(real_root: Path, relative: str) -> Path:
    path = real_root / relative
    if not path.is_file():
        pytest.skip(f"real sample {relative} not present")
    return path


def _check_rgbd(seq: Path, spec, headers: dict[str, list[str]], depth_delay_ns: int) -> np.ndarray:
    """Shared TUM/ETH3D checks; returns image stamps in ns."""
    stamps = []
    for kind in ("rgb", "depth"):
        lines = _lines(seq / f"{kind}.txt")
        assert lines[: len(headers[kind])] == headers[kind]
        rows = [line.split() for line in lines[len(headers[kind]):]]
        assert len(rows) == spec.frames and all(len(row) == 2 for row in rows)
        for stamp, name in rows:
            assert name == f"{kind}/{stamp}.png" and len(stamp.split(".")[1]) == 6
            assert (seq / name).is_file()
        stamps.append(np.array([_us_text_to_ns(row[0]) for row in rows]))
    np.testing.assert_array_equal(stamps[1] - stamps[0], depth_delay_ns)
    first_rgb = _lines(seq / "rgb.txt")[len(headers["rgb"])].split()[1]
    rgb = cv2.imread(str(seq / first_rgb), cv2.IMREAD_UNCHANGED)
    assert rgb.shape == (spec.camera.height, spec.camera.width, 3) and rgb.dtype == np.uint8
    calib = [float(v) for v in _lines(seq / "calibration.txt")[0].split()]
    cam = spec.camera
    assert len(_lines(seq / "calibration.txt")) == 1 and calib == [cam.fx, cam.fy, cam.cx, cam.cy]
    return stamps[0]


def _check_depth_png(seq: Path, spec, stamps_ns: np.ndarray, depth_delay_ns: int) -> None:
    """Depth PNGs hold the exact render depth, quantised to 1/5000 m."""
    scene = build_scene(spec)
    poses = _poses(spec, stamps_ns)
    for i in (0, len(stamps_ns) - 1):
        ns = stamps_ns[i] + depth_delay_ns
        name = f"{ns // 10**9}.{(ns % 10**9) // 1000:06d}.png"
        png = cv2.imread(str(seq / "depth" / name), cv2.IMREAD_UNCHANGED)
        assert png.dtype == np.uint16
        exact = render_depth(scene, poses[i], spec.camera)
        valid = png > 0
        assert valid.mean() > 0.95
        np.testing.assert_allclose(png[valid] / 5000.0, exact[valid], atol=1.01e-4)


def _check_gt_at_images(gt, stamps_ns, expected):
    image_s = (stamps_ns // 1000) / 1e6
    index = np.searchsorted(gt.timestamps_s, image_s)
    np.testing.assert_array_equal(gt.timestamps_s[index], image_s)  # GT holds every image stamp
    np.testing.assert_allclose(gt.world_from_cam[index], expected, atol=POSE_ATOL)


def test_tum_rgbd(tiny_suite, tiny_specs):
    spec = tiny_specs["tum_rgbd"]
    seq = tiny_suite / "tum_rgbd" / f"rgbd_dataset_freiburg1_{spec.name}"
    bag = f"# file: '{seq.name}.bag'"
    headers = {"rgb": ["# color images", bag, "# timestamp filename"],
               "depth": ["# depth maps", bag, "# timestamp filename"]}
    stamps = _check_rgbd(seq, spec, headers, depth_delay_ns=36_000)
    _check_depth_png(seq, spec, stamps, depth_delay_ns=36_000)
    gt_lines = _lines(seq / "groundtruth.txt")
    assert gt_lines[:3] == ["# ground truth trajectory", bag, "# timestamp tx ty tz qx qy qz qw"]
    assert all(len(line.split()) == 8 for line in gt_lines[3:])
    gt = read_tum(seq / "groundtruth.txt")
    assert len(gt) > 3 * spec.frames  # 100 Hz ground truth, 30 Hz images
    assert gt.timestamps_s[0] < (stamps[0] // 1000) / 1e6 - 0.4  # starts before the images
    _check_gt_at_images(gt, stamps, _poses(spec, stamps))


def test_tum_rgbd_headers_match_the_real_sample(tiny_suite, tiny_specs, real_data):
    real = real_data / "tum_rgbd" / "rgbd_dataset_freiburg1_rpy"
    ours = tiny_suite / "tum_rgbd" / f"rgbd_dataset_freiburg1_{tiny_specs['tum_rgbd'].name}"
    for name in ("rgb.txt", "depth.txt", "groundtruth.txt"):
        real_head = _lines(_real(real_data, f"tum_rgbd/rgbd_dataset_freiburg1_rpy/{name}"))[:3]
        our_head = _lines(ours / name)[:3]
        assert [our_head[0], our_head[2]] == [real_head[0], real_head[2]]
        assert our_head[1].replace(ours.name, real.name) == real_head[1]


def test_eth3d(tiny_suite, tiny_specs):
    spec = tiny_specs["eth3d"]
    seq = tiny_suite / "eth3d" / spec.name
    headers = {"rgb": ["# timestamp filename"], "depth": ["# timestamp filename"]}
    stamps = _check_rgbd(seq, spec, headers, depth_delay_ns=0)
    _check_depth_png(seq, spec, stamps, depth_delay_ns=0)
    assert len(_lines(seq / "associated.txt")) == spec.frames
    gt = read_tum(seq / "groundtruth.txt")
    assert len(gt) == spec.frames
    _check_gt_at_images(gt, stamps, _poses(spec, stamps))


def _euroc_yaml(path: Path) -> dict:
    text = path.read_text()
    assert text.startswith("%YAML:1.0\n")
    return yaml.safe_load(text.split("\n", 1)[1])


def test_euroc(tiny_suite, tiny_specs):
    spec = tiny_specs["euroc"]
    mav0 = tiny_suite / "euroc" / spec.name / "mav0"
    lines = _lines(mav0 / "cam0" / "data.csv")
    assert lines[0] == "#timestamp [ns],filename" and len(lines) == spec.frames + 1
    stamps = np.array([int(line.split(",")[0]) for line in lines[1:]])
    assert all(line == f"{ns},{ns}.png" for line, ns in zip(lines[1:], stamps))
    image = cv2.imread(str(mav0 / "cam0" / "data" / f"{stamps[0]}.png"), cv2.IMREAD_UNCHANGED)
    assert image.shape == (spec.camera.height, spec.camera.width) and image.dtype == np.uint8
    sensor = _euroc_yaml(mav0 / "cam0" / "sensor.yaml")
    cam = spec.camera
    assert sensor["intrinsics"] == [cam.fx, cam.fy, cam.cx, cam.cy]
    assert sensor["resolution"] == [cam.width, cam.height] and sensor["rate_hz"] == 20
    body_from_cam = np.array(sensor["T_BS"]["data"]).reshape(4, 4)
    assert np.linalg.norm(body_from_cam[:3, 3]) > 0.05  # a real lever arm: must be applied
    gt_path = mav0 / "state_groundtruth_estimate0" / "data.csv"
    gt_lines = _lines(gt_path)
    assert gt_lines[0].startswith("#timestamp, p_RS_R_x [m]")
    assert all(len(line.split(",")) == 17 for line in gt_lines)
    gt = read_euroc(gt_path)
    image_s = (stamps // 10**9).astype(float) + (stamps % 10**9) * 1e-9  # as read_euroc converts
    index = np.searchsorted(gt.timestamps_s, image_s)
    np.testing.assert_array_equal(gt.timestamps_s[index], image_s)
    assert np.median(np.diff(gt.timestamps_s)) == pytest.approx(0.005, abs=1e-6)  # 200 Hz
    world_from_cam = gt.world_from_cam[index] @ body_from_cam
    np.testing.assert_allclose(world_from_cam, _poses(spec, stamps), atol=POSE_ATOL)


def test_euroc_files_match_the_real_sample(tiny_suite, tiny_specs, real_data):
    ours = tiny_suite / "euroc" / tiny_specs["euroc"].name / "mav0"
    real_sensor = _euroc_yaml(_real(real_data, "euroc_mav/V1_01_easy/mav0/cam0/sensor.yaml"))
    assert set(_euroc_yaml(ours / "cam0" / "sensor.yaml")) == set(real_sensor)
    real_gt_path = "euroc_mav/V1_02_medium/mav0/state_groundtruth_estimate0/data.csv"
    real_gt = _lines(_real(real_data, real_gt_path))
    assert _lines(ours / "state_groundtruth_estimate0" / "data.csv")[0] == real_gt[0]
    real_csv = _lines(_real(real_data, "euroc_mav/V1_01_easy/mav0/cam0/data.csv"))
    assert _lines(ours / "cam0" / "data.csv")[0] == real_csv[0]


def test_kitti(tiny_suite, tiny_specs):
    spec = tiny_specs["kitti"]
    root = tiny_suite / "kitti" / "dataset"
    seq = root / "sequences" / spec.name
    calib = {}
    for line in _lines(seq / "calib.txt"):
        key, values = line.split(":")
        calib[key] = np.array(values.split(), float)
    assert list(calib) == ["P0", "P1", "P2", "P3", "Tr"]
    assert all(v.size == 12 for v in calib.values())
    p2 = calib["P2"].reshape(3, 4)
    np.testing.assert_allclose(p2[:, :3], spec.camera.K, rtol=1e-11)
    cam2_from_cam0 = np.eye(4)
    cam2_from_cam0[:3, 3] = np.linalg.solve(p2[:, :3], p2[:, 3])
    assert 0.05 < np.linalg.norm(cam2_from_cam0[:3, 3]) < 0.07  # camera 2 is ~6 cm from camera 0
    names = sorted(p.name for p in (seq / "image_2").iterdir())
    assert names == [f"{i:06d}.png" for i in range(spec.frames)]
    times = read_kitti_times(seq / "times.txt")
    assert times[0] == 0.0 and len(times) == spec.frames
    gt = read_kitti(root / "poses" / f"{spec.name}.txt", seq / "times.txt")
    np.testing.assert_allclose(gt.world_from_cam[0], np.eye(4), atol=1e-12)
    world_from_cam2 = gt.world_from_cam @ invert_se3(cam2_from_cam0)
    expected = _poses(spec, np.round(times * 1e9).astype(np.int64))  # camera 2, generator world
    first_cam0 = expected[0] @ cam2_from_cam0
    np.testing.assert_allclose(world_from_cam2, invert_se3(first_cam0) @ expected, atol=POSE_ATOL)


def test_four_seasons_ground_truth_is_metric_after_the_scale(tiny_suite, tiny_specs):
    spec = tiny_specs["four_seasons"]
    root = tiny_suite / "four_seasons"
    rec = root / spec.name
    calib = _lines(root / "calibration" / "undistorted_calib_0.txt")
    cam = spec.camera
    assert calib[0].split() == ["Pinhole", repr(cam.fx), repr(cam.fy), repr(cam.cx), repr(cam.cy),
                                "0.0", "0.0", "0.0", "0.0"]
    assert calib[1:] == [f"{cam.width} {cam.height}", "crop", f"{cam.width} {cam.height}"]
    times = [line.split() for line in _lines(rec / "times.txt")]
    assert len(times) == spec.frames and all(len(row) == 3 for row in times)
    stamps = np.array([int(row[0]) for row in times])
    assert all(float(row[1]) == pytest.approx(int(row[0]) * 1e-9, abs=1e-6) for row in times)
    image_path = rec / "undistorted_images" / "cam0" / f"{stamps[0]}.png"
    image = cv2.imread(str(image_path), cv2.IMREAD_UNCHANGED)
    assert image.shape == (cam.height, cam.width) and image.dtype == np.uint8
    gnss = _lines(rec / "GNSSPoses.txt")
    rows = np.array([line.split(",") for line in gnss[1:]], float)
    assert gnss[0].startswith("# timestamp_ns, tran_x") and rows.shape[1] == 10
    transformations = _lines(rec / "Transformations.txt")
    scale = float(transformations[transformations.index("# GNSS scale") + 1])
    assert scale == spec.writer_options["gnss_scale"] != 1.0
    assert np.all(rows[:, 8] == scale)
    keyframe_ns = np.array([int(line.split(",")[0]) for line in gnss[1:]])
    assert set(keyframe_ns) <= set(stamps) and 3 <= len(keyframe_ns) < spec.frames
    expected = _poses(spec, stamps)[np.searchsorted(stamps, keyframe_ns)]
    np.testing.assert_allclose(scale * rows[:, 1:4], expected[:, :3, 3], atol=POSE_ATOL)
    rotations = matrix_from_quat_xyzw(rows[:, 4:8])
    np.testing.assert_allclose(rotations, expected[:, :3, :3], atol=POSE_ATOL)
    # Metric after scaling: the car's speed between keyframes is 8-12 m/s, not 8-12 / scale.
    step_m = np.linalg.norm(np.diff(scale * rows[:, 1:4], axis=0), axis=1)
    speed = step_m / (np.diff(keyframe_ns) * 1e-9)
    assert 7.5 < speed.min() and speed.max() < 12.5


def test_four_seasons_files_match_the_real_sample(tiny_suite, tiny_specs, real_data):
    rec = tiny_suite / "four_seasons" / tiny_specs["four_seasons"].name
    real_rec = "fourseasons/recording_2020-10-07_14-47-51"
    real_gnss = _lines(_real(real_data, f"{real_rec}/GNSSPoses.txt"))
    assert _lines(rec / "GNSSPoses.txt")[0] == real_gnss[0]
    assert len(real_gnss[1].split(",")) == len(_lines(rec / "GNSSPoses.txt")[1].split(","))
    real_tf = _lines(_real(real_data, f"{real_rec}/Transformations.txt"))
    ours_tf = _lines(rec / "Transformations.txt")
    def comments(lines):
        return [line for line in lines if line.startswith("#")]

    assert comments(ours_tf) == comments(real_tf)
    assert len(ours_tf) == len(real_tf)
    real_times = _lines(_real(real_data, f"{real_rec}/times.txt"))[0].split()
    ours_times = _lines(rec / "times.txt")[0].split()
    def decimals(fields):
        return [len(t.split(".")[-1]) for t in fields[1:]]

    assert decimals(ours_times) == decimals(real_times)
    real_calib = _lines(_real(real_data, "fourseasons/calibration/undistorted_calib_0.txt"))
    ours_calib = _lines(tiny_suite / "four_seasons" / "calibration" / "undistorted_calib_0.txt")
    assert [len(line.split()) for line in ours_calib] == [len(line.split()) for line in real_calib]


def test_cambridge(tiny_suite, tiny_specs):
    spec = tiny_specs["cambridge"]
    scene_dir = tiny_suite / "cambridge" / spec.name
    header = ["Visual Landmark Dataset V1", "ImageFile, Camera Position [X Y Z W P Q R]", ""]
    videos = spec.writer_options["videos"]
    n_images = 0
    for k, (video, split) in enumerate(videos.items()):
        lines = _lines(scene_dir / f"dataset_{split}.txt")
        assert lines[:3] == header
        rows = [line.split() for line in lines[3:] if line.startswith(f"{video}/")]
        assert len(rows) == spec.frames and all(len(row) == 8 for row in rows)
        names = [f"{video}/frame{i + 1:05d}.png" for i in range(spec.frames)]
        assert [row[0] for row in rows] == names
        values = np.array([row[1:] for row in rows], float)
        cam_from_world = Rotation.from_quat(values[:, [4, 5, 6, 3]]).as_matrix()  # WPQR -> xyzw
        world_from_cam = np.tile(np.eye(4), (len(rows), 1, 1))
        world_from_cam[:, :3, :3] = np.swapaxes(cam_from_world, 1, 2)
        world_from_cam[:, :3, 3] = values[:, :3]
        stamps = np.round(np.arange(spec.frames) * 1e9 / spec.fps).astype(np.int64)
        expected = _poses(spec, stamps, video_index=k)
        np.testing.assert_allclose(world_from_cam, expected, atol=POSE_ATOL)
        image = cv2.imread(str(scene_dir / rows[0][0]), cv2.IMREAD_UNCHANGED)
        assert image.shape == (spec.camera.height, spec.camera.width, 3)
        n_images += len(rows)
    nvm = _lines(scene_dir / "reconstruction.nvm")
    assert nvm[0] == "NVM_V3" and int(nvm[2]) == n_images
    first = nvm[3].split()
    assert first[0] == "seq1/frame00001.jpg" and len(first) == 11
    assert float(first[1]) == spec.camera.fx


def test_cambridge_header_matches_the_real_sample(tiny_suite, tiny_specs, real_data):
    real_path = "cambridge_landmarks/_third_party_modified/ShopFacade/dataset_train.txt"
    real = _lines(_real(real_data, real_path))
    ours = _lines(tiny_suite / "cambridge" / tiny_specs["cambridge"].name / "dataset_train.txt")
    assert ours[:3] == real[:3] and len(ours[3].split()) == len(real[3].split())


def test_every_unit_has_its_completion_marker(tiny_suite):
    markers = sorted(p.relative_to(tiny_suite).as_posix() for p in tiny_suite.rglob(MARKER))
    assert markers == [
        f"cambridge/SynthCampus/{MARKER}",
        f"eth3d/synth_lab/{MARKER}",
        f"euroc/V9_01_synth/{MARKER}",
        f"four_seasons/recording_2030-01-01_12-00-00/{MARKER}",
        f"kitti/dataset/sequences/90/{MARKER}",
        f"tum_rgbd/rgbd_dataset_freiburg1_synth_office/{MARKER}",
    ]
