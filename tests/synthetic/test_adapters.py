"""End to end: every registered dataset adapter reads its synthetic layout back exactly.

The adapters own the conventions (EuRoC T_BS, KITTI cam0 -> cam2, 4Seasons scale,
Cambridge quaternions, TUM calibration.txt); here their output must equal what the
generator wrote: intrinsics bit for bit, pixels bit for bit, and each ground-truth pose
to 1e-9 in the adapter's own world frame. Expected poses come from the generator's
integer-ns stamps (``plan_videos``), matched to GT rows by frame, never from float
seconds (near 1.4e9 s those carry ~1e-7 s of rounding).
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from romeo_harness.core.geometry import invert_se3
from romeo_harness.datasets.synthetic.layouts import WRITERS
from romeo_harness.datasets.synthetic.layouts.base import us_stamp_text
from romeo_harness.datasets.synthetic.layouts.kitti import cam2_from_cam0
from romeo_harness.datasets.synthetic.suite import plan_suite, plan_videos, suite_datasets
from romeo_harness.run.plugins import DATASETS

# The registered datasets the tiny suite writes: the registry names them, the suite's
# config picks which get a synthetic layout.
TINY = suite_datasets(plan_suite("tiny"))
KEYS = [key for key in DATASETS.names() if key in TINY]
EXPECTED_SEQUENCES = {"cambridge": 2}
POSE_ATOL = 1e-9  # on every entry of the 4x4 world_from_cam
IMAGE_CHECKS = (0, 1, -1)  # frames whose pixels are compared


def test_every_suite_dataset_and_layout_is_a_registered_dataset():
    """A suite folder is read back by the registry's adapter of its name, so the suite may
    only name registered datasets; each layout writer is keyed like the adapter it feeds."""
    registered = set(DATASETS.names())
    for variant in ("tiny", "bench"):
        assert set(suite_datasets(plan_suite(variant))) <= registered, variant
    assert KEYS and set(WRITERS) <= registered


def _adapter(key: str, root):
    try:
        return DATASETS.get(key)(root)
    except (ImportError, KeyError) as exc:  # adapter not written yet
        pytest.skip(f"adapter {key!r} unavailable: {exc}")


def _written_png(key: str, root, spec, video: str, index: int, stamp_ns: int):
    """Where the writer put frame ``index`` (its own naming, not the adapter's)."""
    unit = root / spec.name
    return {
        "kitti": lambda: root / "dataset/sequences" / spec.name / f"image_2/{index:06d}.png",
        "four_seasons": lambda: unit / f"undistorted_images/cam0/{stamp_ns}.png",
        "cambridge": lambda: unit / video / f"frame{index + 1:05d}.png",
        "euroc": lambda: unit / f"mav0/cam0/data/{stamp_ns}.png",
        "eth3d": lambda: unit / f"rgb/{us_stamp_text(stamp_ns)}.png",
        "tum_rgbd": lambda: (root / f"rgbd_dataset_freiburg1_{spec.name}"
                             / f"rgb/{us_stamp_text(stamp_ns)}.png"),
    }[key]()


def _adapter_world_from_cam(key: str, world_from_cam: np.ndarray) -> np.ndarray:
    """The generator's poses in the adapter's world frame.

    Every layout keeps the generator's world except KITTI, whose poses file starts at the
    identity for camera 0: its world is camera 0 at frame 0.
    """
    if key == "kitti":
        return invert_se3(world_from_cam[0] @ cam2_from_cam0())[None] @ world_from_cam
    return world_from_cam


@pytest.mark.parametrize("key", KEYS)
def test_adapter_reads_the_synthetic_layout(key, tiny_suite, tiny_specs):
    spec = tiny_specs[key]
    root = tiny_suite / key
    adapter = _adapter(key, root)
    names = adapter.sequence_names()
    videos = plan_videos(spec)
    assert len(names) == len(videos) == EXPECTED_SEQUENCES.get(key, 1)
    for video, name in zip(videos, names):
        assert name.endswith(video.name)
        seq = adapter.load(name)
        assert len(seq) == spec.frames == len(video.stamps_ns)
        assert (seq.camera.width, seq.camera.height) == (spec.camera.width, spec.camera.height)
        np.testing.assert_array_equal(seq.camera.K, spec.camera.K)
        assert seq.camera.dist is None
        if key != "cambridge":  # Cambridge has no stamps: frame number / frame_rate_hz
            np.testing.assert_allclose(seq.timestamps_s, video.stamps_ns / 1e9, rtol=0, atol=1e-6)

        for i in IMAGE_CHECKS:
            i = i % len(seq)
            path = _written_png(key, root, spec, video.name, i, int(video.stamps_ns[i]))
            written = np.asarray(Image.open(path))
            if written.ndim == 2:  # grey layouts: the adapter replicates it to RGB
                written = np.repeat(written[:, :, None], 3, axis=2)
            image = seq.load_frame(i).image
            assert image.dtype == np.uint8
            np.testing.assert_array_equal(image, written)

        assert seq.gt is not None and seq.gt_is_metric
        # Each GT row at an image is that frame's pose; rows between images are skipped
        # (TUM's and EuRoC's GT grids keep >= 1 ms away from images, frames are >= 33 ms apart).
        frame = np.abs(seq.gt.timestamps_s[:, None] - seq.timestamps_s[None, :]).argmin(axis=1)
        at_image = np.abs(seq.gt.timestamps_s - seq.timestamps_s[frame]) < 1e-6
        keyframes_only = key == "four_seasons"
        assert at_image.sum() >= (3 if keyframes_only else spec.frames)
        assert len(np.unique(frame[at_image])) == at_image.sum()
        expected = _adapter_world_from_cam(key, video.world_from_cam(video.stamps_ns))
        np.testing.assert_allclose(seq.gt.world_from_cam[at_image], expected[frame[at_image]],
                                   rtol=0, atol=POSE_ATOL)


DEPTH_QUANTUM_M = {"tum_rgbd": 1 / 5000, "eth3d": 1 / 5000}  # others: sidecar, metres * 256


@pytest.mark.parametrize("key", KEYS)
def test_every_layout_carries_gt_depth(key, tiny_suite, tiny_specs):
    """Native depth (TUM, ETH3D) or the sidecar depth of the others: the generator's exact
    z-depth to within the file's quantisation, sky and out-of-range as 0."""
    from romeo_harness.datasets.synthetic.oracle import depth_map
    from romeo_harness.datasets.synthetic.suite import build_scene

    spec = tiny_specs[key]
    adapter = _adapter(key, tiny_suite / key)
    video = plan_videos(spec)[0]
    seq = adapter.load(adapter.sequence_names()[0])
    assert seq.has_depth
    i = len(seq) // 2
    depth = seq.load_frame(i).depth_m
    world_from_cam = video.world_from_cam(video.stamps_ns[i: i + 1])[0]
    truth = depth_map(build_scene(spec), world_from_cam, spec.camera)
    quantum = DEPTH_QUANTUM_M.get(key, 1 / 256)
    stored = depth > 0
    assert stored.mean() > 0.5
    np.testing.assert_allclose(depth[stored], truth[stored], rtol=0, atol=quantum / 2 + 1e-6)
    dropped = truth[~stored]  # sky (0) or beyond what uint16 holds (13.1 m TUM/ETH3D, 256 m)
    assert ((dropped == 0) | (dropped > 65535.4 * quantum)).all()
