"""3D exports read back with the tools users open them with: open3d, pycolmap, rerun."""

from __future__ import annotations

import struct
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import cv2  # before pycolmap (environment.md: pycolmap imported first breaks PNG writes)
import numpy as np
import pytest

from romeo_harness.core.geometry import invert_se3, matrix_from_quat_xyzw
from romeo_harness.report.export import ExportConfig, ExportError, export_run, read_record
from romeo_harness.report.export.fusion import FusionConfig, PointCloud, backproject
from romeo_harness.report.export.ply import read_ply_points, write_ply
from tests.reports.conftest import KEYFRAMES, gt_poses

RRD_MAGIC = b"RRF2"  # rerun-sdk 0.41 file header (earlier releases wrote RRF0 / RRF1)
REPO = Path(__file__).resolve().parents[2]
EXACT = ExportConfig(alignment="none", fusion=FusionConfig(max_depth_ratio=None, min_views=1))


def _entity_paths(rrd: Path) -> set[str]:
    from rerun.chunk import RrdReader

    return {chunk.entity_path for chunk in RrdReader(rrd).stream()}


def _check_rrd(rrd: Path) -> set[str]:
    import rerun_bindings

    data = rrd.read_bytes()
    assert len(data) > 1000 and data[:4] == RRD_MAGIC
    assert rerun_bindings.check_for_rrd_footer(str(rrd))  # fully flushed and closed
    return _entity_paths(rrd)


def _classic_images_bin(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray, int]]:
    """name -> (qvec wxyz, tvec, number of 2D points), parsed with the images.bin layout of
    COLMAP < 3.12 that Gaussian-splatting loaders read, independently of pycolmap."""
    data = path.read_bytes()
    (count,), offset, out = struct.unpack_from("<Q", data, 0), 8, {}
    for _ in range(count):
        values = struct.unpack_from("<I7dI", data, offset)
        offset += struct.calcsize("<I7dI")
        end = data.index(b"\0", offset)
        name, offset = data[offset:end].decode(), end + 1
        (n_points,) = struct.unpack_from("<Q", data, offset)
        offset += 8 + 24 * n_points  # x, y (double) and point3D_id (int64) each
        out[name] = (np.array(values[1:5]), np.array(values[5:8]), n_points)
    assert offset == len(data)
    return out


def test_gt_depth_record_exports_exact_cloud_model_and_recording(
        gt_depth_record, tum_sequence, tmp_path) -> None:
    import pycolmap

    seq = tum_sequence
    result = export_run(gt_depth_record, seq, tmp_path / "out", EXACT)
    poses = gt_poses(seq).world_from_cam
    frames = {i: seq.load_frame(i) for i in KEYFRAMES}
    n_valid = {i: int((frames[i].depth_m > 0).sum()) for i in KEYFRAMES}
    assert result.alignment == "none" and result.n_keyframes == 3
    assert result.n_points == result.n_points_fused == sum(n_valid.values())

    # PLY: the expected count, keyframe 0's points first and exactly back-projected.
    points, colors = read_ply_points(result.ply)
    assert points.shape == (result.n_points, 3) and colors is not None
    first, _ = backproject(frames[0].depth_m, seq.camera, poses[0])
    np.testing.assert_allclose(points[: n_valid[0]], first, atol=1e-9)

    # COLMAP: cameras, images, points; poses round-trip; observations reproject.
    rec = pycolmap.Reconstruction(str(result.colmap / "sparse" / "0"))
    assert (rec.num_cameras(), rec.num_images(), rec.num_points3D()) == (1, 3, result.n_points)
    cam = rec.cameras[1]
    np.testing.assert_allclose(cam.params, [seq.camera.fx, seq.camera.fy, seq.camera.cx + 0.5,
                                            seq.camera.cy + 0.5], atol=1e-12)
    by_name = {image.name: image for image in rec.images.values()}
    assert sorted(by_name) == [f"{i:06d}.png" for i in KEYFRAMES]
    for i in KEYFRAMES:
        image = by_name[f"{i:06d}.png"]
        np.testing.assert_allclose(image.cam_from_world().matrix(), invert_se3(poses[i])[:3],
                                   atol=1e-9)
        written = cv2.imread(str(result.colmap / "images" / image.name))
        written = cv2.cvtColor(written, cv2.COLOR_BGR2RGB)
        np.testing.assert_array_equal(written, frames[i].image)
        observed = [(p.xy, p.point3D_id) for p in image.points2D if p.has_point3D()]
        assert len(observed) >= n_valid[i]  # its own pixels, plus points other keyframes see
        for xy, point_id in observed[:: max(1, len(observed) // 50)]:
            xyz = rec.points3D[point_id].xyz
            np.testing.assert_allclose(image.project_point(xyz), xy, atol=1e-6)
    assert rec.compute_mean_track_length() > 1.2  # GT depths agree across keyframes
    for name, (qvec_wxyz, tvec, n_points) in _classic_images_bin(
            result.colmap / "sparse" / "0" / "images.bin").items():
        cam_from_world = invert_se3(poses[int(name[:6])])
        rotation = matrix_from_quat_xyzw(np.roll(qvec_wxyz, -1)[None])[0]
        np.testing.assert_allclose(rotation, cam_from_world[:3, :3], atol=1e-9)
        np.testing.assert_allclose(tvec, cam_from_world[:3, 3], atol=1e-9)
        assert n_points == by_name[name].num_points2D()

    # rerun: header, footer, and every part of the layout.
    paths = _check_rrd(result.rrd)
    assert {"/world/estimate/trajectory", "/world/estimate/camera", "/world/estimate/camera/image",
            "/world/estimate/camera/image/gt_depth", "/world/points"} <= paths
    assert {f"/world/keyframes/{i:06d}/depth" for i in KEYFRAMES} <= paths
    assert "/world/ground_truth" not in paths  # the method's own frame: GT would not overlay
    assert (result.out_dir / "export.json").is_file()


def test_sim3_export_with_voxels_and_text_model(gt_depth_record, tum_sequence, tmp_path) -> None:
    import pycolmap

    config = replace(ExportConfig(), voxel_size_m=0.1, colmap_format="text")
    result = export_run(gt_depth_record, tum_sequence, tmp_path / "out", config)
    assert result.alignment == "sim3"
    assert result.world_from_estimate.scale == pytest.approx(1.0, abs=1e-9)  # GT against GT
    points, _ = read_ply_points(result.ply)
    assert 0 < points.shape[0] == result.n_points < result.n_points_fused
    sparse = result.colmap / "sparse" / "0"
    assert {"cameras.txt", "images.txt", "points3D.txt"} <= {p.name for p in sparse.iterdir()}
    rec = pycolmap.Reconstruction(str(sparse))
    assert rec.num_points3D() == result.n_points_fused and rec.num_images() == 3
    assert "/world/ground_truth" in _check_rrd(result.rrd)


def test_droid_vo_record_exports_its_keyframes(tiny_store, tmp_path) -> None:
    record_dir = next((tiny_store / "runs").glob("*/*/droid_vo/trial_0"))
    record = read_record(record_dir)
    # Every depth pixel the filters keep (min_views=1): the test is about the files, not
    # about how well DROID-VO's depths on a 32-frame sequence agree with each other.
    config = ExportConfig(fusion=FusionConfig(min_views=1))
    result = export_run(record_dir, None, tmp_path / "droid", config)  # sequence from the record
    assert result.n_keyframes == len(record.keyframe_depths) >= 2
    assert 0 < result.n_points_fused <= sum(d.size for d in record.keyframe_depths.values())
    points, _ = read_ply_points(result.ply)
    assert points.shape[0] == result.n_points == result.n_points_fused
    import pycolmap

    rec = pycolmap.Reconstruction(str(result.colmap / "sparse" / "0"))
    assert rec.num_images() == result.n_keyframes and rec.num_points3D() == result.n_points_fused
    assert "/world/points" in _check_rrd(result.rrd)


def test_pose_only_record_gets_the_recording_alone(tiny_store, tmp_path) -> None:
    record_dir = next((tiny_store / "runs").glob("*/*/gt_noisy/trial_0"))
    result = export_run(record_dir, None, tmp_path / "gt_noisy")
    assert result.ply is None and result.colmap is None
    assert "keyframes.npz" in result.skipped["ply"]
    paths = _check_rrd(result.rrd)
    assert "/world/estimate/camera" in paths and "/world/points" not in paths


def test_unfinished_record_and_wrong_sequence_are_refused(gt_depth_record, tum_sequence,
                                                          tmp_path) -> None:
    with pytest.raises(ExportError, match=r"run\.json: missing"):
        export_run(tmp_path / "nothing", tum_sequence, tmp_path / "out")
    short = replace(tum_sequence, timestamps_s=tum_sequence.timestamps_s[:-1])
    with pytest.raises(ExportError, match="estimate.npz: 32 frames, but sequence"):
        export_run(gt_depth_record, short, tmp_path / "out")
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "run.json").write_text("{}")
    with pytest.raises(ExportError, match=r"run\.json: expected 'key'"):
        read_record(bad)
    with pytest.raises(ExportError, match="no points to write"):
        write_ply(PointCloud.empty(), tmp_path / "empty.ply")
    (tmp_path / "garbage.ply").write_text("not a point cloud")
    with pytest.raises(ExportError, match="garbage.ply: no points"):
        read_ply_points(tmp_path / "garbage.ply")


def test_cli_exports_and_reports_errors_in_one_line(gt_depth_record, tmp_path) -> None:
    out = tmp_path / "cli"
    ok = subprocess.run([sys.executable, "-m", "harness", "export", "--record", str(gt_depth_record),
                         "--out", str(out), "--image-stride", "4"],
                        cwd=REPO, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert (out / "points.ply").is_file() and (out / "recording.rrd").is_file()
    bad = subprocess.run([sys.executable, "-m", "harness", "export", "--record",
                          str(tmp_path / "none"), "--out", str(out)],
                         cwd=REPO, capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.startswith("error: ") and "run.json" in bad.stderr
