"""End to end: every registered dataset adapter reads its synthetic layout back.

The adapters own the conventions (EuRoC T_BS, KITTI cam0 -> cam2, 4Seasons scale,
Cambridge quaternions, TUM calibration.txt); here their output must equal the generator's
intrinsics and camera poses (up to the choice of world frame: poses relative to the first).
"""

from __future__ import annotations

import numpy as np
import pytest

from datasets import DATASETS
from datasets.synthetic.suite import DATASET_KEYS, build_scene, plan_motion
from harness.geometry import invert_se3

EXPECTED_SEQUENCES = {"cambridge": 2}


def _adapter(key: str, root):
    try:
        return DATASETS.get(key)(root)
    except (ImportError, KeyError) as exc:  # adapter not written yet
        pytest.skip(f"adapter {key!r} unavailable: {exc}")


@pytest.mark.parametrize("key", DATASET_KEYS)
def test_adapter_reads_the_synthetic_layout(key, tiny_suite, tiny_specs):
    spec = tiny_specs[key]
    adapter = _adapter(key, tiny_suite / key)
    names = adapter.sequence_names()
    assert len(names) == EXPECTED_SEQUENCES.get(key, 1)
    scene = build_scene(spec)
    for video_index, name in enumerate(names):
        seq = adapter.load(name)
        assert len(seq) == spec.frames
        np.testing.assert_allclose(seq.camera.K, spec.camera.K, rtol=1e-9)
        frame = seq.load_frame(0)
        assert frame.image.shape == (spec.camera.height, spec.camera.width, 3)
        assert seq.gt is not None and seq.gt_is_metric
        index = np.searchsorted(seq.timestamps_s, seq.gt.timestamps_s)
        index = np.clip(index, 0, len(seq) - 1)
        at_image = np.abs(seq.timestamps_s[index] - seq.gt.timestamps_s) < 1e-6
        assert at_image.sum() >= 3
        motion = plan_motion(spec, scene, video_index)
        t_s = seq.timestamps_s - seq.timestamps_s[0]
        if key == "cambridge":  # no stamps in the files: the generator's rate, not the adapter's
            t_s = np.arange(len(seq)) / spec.fps
        expected = motion.world_from_cam(t_s)[index[at_image]]
        got = seq.gt.world_from_cam[at_image]
        relative_expected = invert_se3(expected[0])[None] @ expected
        relative_got = invert_se3(got[0])[None] @ got
        np.testing.assert_allclose(relative_got, relative_expected, atol=1e-5)
