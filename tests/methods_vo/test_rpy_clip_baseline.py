"""What the shared 30 frames of real TUM fr1/rpy can tell about beating the blind baseline.

The engine's real-frame goal asks DROID-VO to beat constant_velocity in RTE on every real
sequence; on fr1/rpy's 30 shared images it does not (reports/real/real.md). Over that one
second the ground-truth path is nearly straight at near-constant speed, which a constant
twist fits once Sim(3) alignment has chosen its direction and scale. A released result of
a dense RGB-D odometry (DVO, Kerl et al., the first 100 frames of fr1/rpy, beside the
shared copy) shows how far even a method with metric depth gets on the same frames: it too
loses to the baseline over the first 30, 45 and 60 frames, and beats it only over 100
(measured RTE, m: 30 frames 0.0062 vs 0.0047, 60: 0.0194 vs 0.0179, 100: 0.0238 vs 0.0390),
by then the baseline's line has left the path. So the shared clip is too short to decide
the goal; it needs the frames the copy left out.
"""

from __future__ import annotations

import numpy as np
import pytest

from romeo_harness.core.camera import Camera
from romeo_harness.core.evaluate import EvalSettings, evaluate
from romeo_harness.core.formats import read_tum
from romeo_harness.core.sequence import Frame
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import SequenceInfo
from romeo_harness.run.config_files import real_data_root
from romeo_harness.run.job import build_method

SETTINGS = EvalSettings(max_dt_s=0.02)  # configs/experiments/real.yaml's association


@pytest.fixture(scope="module")
def rpy() -> tuple[Trajectory, Trajectory]:
    tum = real_data_root() / "tum_rgbd"
    gt_file = tum / "rgbd_dataset_freiburg1_rpy" / "groundtruth.txt"
    dvo_file = tum / "estimates" / "jmstark_gpu_odometry" / "traj.txt.orig"
    if not (gt_file.is_file() and dvo_file.is_file()):
        pytest.skip(f"fr1/rpy ground truth or the DVO estimate not found under {tum}")
    return read_tum(gt_file), read_tum(dvo_file)


def _constant_velocity(stamps_s: np.ndarray) -> Trajectory:
    """The blind baseline's trajectory at these stamps (it reads no image)."""
    method = build_method("constant_velocity", {})
    camera = Camera(width=1, height=1, K=np.eye(3))
    method.start(camera, SequenceInfo("tum_rgbd", "rgbd_dataset_freiburg1_rpy", len(stamps_s)))
    for i, t in enumerate(stamps_s):
        method.track(Frame(i, float(t), np.zeros((0, 0, 3), np.uint8), camera))
    return method.finish().trajectory


def _rte(gt: Trajectory, est: Trajectory) -> float:
    return evaluate(ref=gt, est=est, settings=SETTINGS)["rte_rmse_m"]


@pytest.mark.parametrize(("frames", "dvo_wins"), [(30, False), (60, False), (100, True)])
def test_a_published_rgbd_odometry_beats_the_blind_baseline_on_rpy_only_past_the_shared_clip(
        rpy, frames: int, dvo_wins: bool) -> None:
    gt, dvo = rpy
    dvo = dvo.subset(slice(0, frames))
    baseline = _constant_velocity(dvo.timestamps_s)
    dvo_rte, baseline_rte = _rte(gt, dvo), _rte(gt, baseline)
    assert (dvo_rte < baseline_rte) == dvo_wins, (frames, dvo_rte, baseline_rte)
