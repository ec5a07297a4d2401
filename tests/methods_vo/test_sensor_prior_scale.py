"""RoMeO-VO's sensor depth prior holds the metric scale on real frames.

The first 40 frames of TUM fr3/teddy (real-sequences: a Kinect's depth images, mocap
ground truth; 0.54 m of path), preprocessed as configs/datasets/tum_rgbd.yaml says (320x240,
as make table-real runs it), with the committed configuration
configs/methods/romeo_vo_sensor_always.yaml. With metric depth the estimate needs no
scale: the SE(3)-aligned ATE stays near the Sim(3)-aligned RTE and the Sim(3) scale near 1.
Measured (one torch thread): lambda 5 with the disparity noise model, the configuration's,
ATE/RTE 1.05 and Sim(3) scale 0.992 (uniform in depth: 1.06 and 1.009); the paper's term,
0.05 (tuned for DPT's ~10 % error) and uniform, ATE/RTE 1.51 and scale 0.972.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from romeo_harness.bench.ladder import run_estimate
from romeo_harness.core.association import associate
from romeo_harness.core.metrics import ate, rte
from romeo_harness.run.config_files import deep_merge, real_data_root
from romeo_harness.run.dataset_config import load_dataset_config
from romeo_harness.run.experiment import method_entry

FRAMES = 40
CONFIGS = Path(__file__).parents[2] / "configs" / "methods"


def _run(extra: dict) -> tuple[float, float]:
    root = real_data_root().parent / "real-sequences" / "tum_rgbd"
    if not root.is_dir():
        pytest.skip(f"real sequences not found at {root} (set HARNESS_REAL_DATA)")
    conf = deep_merge(method_entry("romeo_vo_sensor_always", [CONFIGS]).conf_for("tum_rgbd"), extra)
    options = load_dataset_config("tum_rgbd", {"stride": 1, "max_frames": FRAMES}).options
    seq, estimate, _, _ = run_estimate("romeo_vo", conf, "tum_rgbd", root, "rgbd_dataset_freiburg3_teddy", options)
    assert estimate.status.state == "ok"
    assoc = associate(ref=seq.gt, est=estimate.trajectory, max_dt_s=0.02)
    aligned = rte(assoc)
    return ate(assoc).stats.rmse / aligned.stats.rmse, aligned.ref_world_from_est_world.scale


def test_the_sensor_prior_sets_the_metric_scale() -> None:
    ratio, scale = _run({})
    assert ratio <= 1.25  # measured 1.05 (the paper's term: 1.51)
    assert abs(scale - 1.0) <= 0.02  # measured 0.008 (the paper's term: 0.028)
