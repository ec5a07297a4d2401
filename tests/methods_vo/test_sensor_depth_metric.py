"""The Kinect depth the `sensor` prior reads is metric against the mocap ground truth, to
about a percent.

On real TUM fr3/teddy (real-sequences, 320x240 as configs/datasets/tum_rgbd.yaml makes it),
each edge i -> i + 10 is measured by DIS refining the flow that the ground-truth poses and
frame i's depth image induce; then the depth scale s and a small rotation are fitted to
those targets with the ground-truth translation fixed (the rotation absorbs the ground
truth's per-frame jitter, up to a degree between frames). The parallax ties depth to
translation, so s is how far the adapter's depth (scale factor 5000, the undistortion,
the intrinsics) is from the mocap's metres. The same fit with the depth 5 % too large
finds s near 0.95.

Over every edge from frame 6 on (this module's ``_depth_scale``, 133 edges; frames 0-5
start with a jerk the mocap lags) the median s is 1.0049 (bootstrap 95 %: 0.998-1.013),
1.0074 at i -> i + 5 (1.001-1.014) and 1.0067 at i -> i + 20 (1.005-1.009). An
independent flow, pyramidal Lucas-Kanade with a forward-backward check, gives 1.0090 at
i -> i + 10 (1.003-1.019) and 1.0146 at i -> i + 20 (1.0076 and 1.0090 on the native
640x480 frames: not the resize). On the synthetic TUM office (exact depth) the same fits
give 0.9988 (DIS, 0.998-1.000) and 1.0008 (LK, 0.999-1.003). So the image motion and the
mocap agree with a depth 0.5-1.5 % larger than the Kinect's: most of the Sim(3) scale of
1.009 that RoMeO-VO [SENSOR DEPTH], always regularising with one weight for every depth,
has on teddy (reports/real/real.md) is what its inputs say, not an error the engine adds.
The cells beyond 1.8 m agree least (s 1.03 at i -> i + 10, loosely held by their small
parallax) and weigh least under the sensor's disparity noise model (prior_noise).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.association import interpolate_poses
from romeo_harness.methods.vo.engine import to_grey
from romeo_harness.methods.vo.flow import DisFlow
from romeo_harness.methods.vo.flow_factory import FlowConfig
from romeo_harness.run.config_files import real_data_root
from romeo_harness.run.dataset_config import load_dataset_config
from romeo_harness.run.job import dataset_class

GAP = 10
FIRST_FRAMES = range(6, 126, 10)  # twelve edges; frames 0-5 start with a jerk the mocap lags
FACTOR = 8  # the engine's grid


@pytest.fixture(scope="module")
def teddy():
    root = real_data_root().parent / "real-sequences" / "tum_rgbd"
    if not root.is_dir():
        pytest.skip(f"real sequences not found at {root} (set HARNESS_REAL_DATA)")
    options = load_dataset_config("tum_rgbd", {"stride": 1, "max_frames": max(FIRST_FRAMES) + GAP + 1}).options
    seq = dataset_class("tum_rgbd")(root, **options).load("rgbd_dataset_freiburg3_teddy")
    frames = {k: seq.load_frame(k) for i in FIRST_FRAMES for k in (i, i + GAP)}
    poses = dict(zip(sorted(frames), interpolate_poses(
        seq.gt, np.array([frames[k].timestamp_s for k in sorted(frames)])).world_from_cam))
    return frames, poses


def _project(camera, points: np.ndarray) -> np.ndarray:
    return np.stack([camera.fx * points[..., 0] / points[..., 2] + camera.cx,
                     camera.fy * points[..., 1] / points[..., 2] + camera.cy], -1)


def _depth_scale(frame_i, frame_j, pose_i, pose_j, depth_gain: float, dis: DisFlow) -> float:
    """The depth scale that fits DIS's targets on edge i -> j, ground-truth translation
    fixed, a rotation correction free (robust Gauss-Newton on 4 parameters)."""
    camera = frame_i.camera
    h, w = (camera.height // FACTOR) * FACTOR, (camera.width // FACTOR) * FACTOR
    depth = frame_i.depth_m[:h, :w].astype(np.float64) * depth_gain
    cam_j_from_cam_i = np.linalg.inv(pose_j) @ pose_i
    rotation, translation = cam_j_from_cam_i[:3, :3], cam_j_from_cam_i[:3, 3]
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    rays = np.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, np.ones_like(u)], -1)
    filled = np.where(depth > 0, depth, np.median(depth[depth > 0]))
    induced = _project(camera, (rays * filled[..., None]) @ rotation.T + translation)
    target, confidence = dis.predict_grid(to_grey(frame_i.image)[:h, :w], to_grey(frame_j.image)[:h, :w],
                                          induced.astype(np.float32), (0, GAP), FACTOR)
    centre = FACTOR // 2  # the fine pixel nearest the grid cell's centre, as the ORACLE reads it
    cell_depth = depth[centre::FACTOR, centre::FACTOR]
    usable = (confidence > 0.5) & (cell_depth > 0)
    # The target is where the cell's centre, FACTOR (u + 0.5) - 0.5, goes: its ray, not the
    # nearest pixel's half a pixel off (which biased s by -0.7 % on the synthetic office).
    gv, gu = np.mgrid[0:h // FACTOR, 0:w // FACTOR].astype(np.float64)
    cu, cv = FACTOR * (gu + 0.5) - 0.5, FACTOR * (gv + 0.5) - 0.5
    centre_rays = np.stack([(cu - camera.cx) / camera.fx, (cv - camera.cy) / camera.fy, np.ones_like(cu)], -1)
    points = (centre_rays * cell_depth[..., None])[usable]
    observed = ((target + 0.5) * FACTOR - 0.5)[usable]

    def residual(params: np.ndarray) -> np.ndarray:
        turn = Rotation.from_rotvec(params[1:]).as_matrix()
        return (_project(camera, (params[0] * points @ rotation.T + translation) @ turn.T) - observed).ravel()

    params = np.array([1.0, 0.0, 0.0, 0.0])
    for _ in range(10):
        r = residual(params)
        jacobian = np.stack([(residual(params + step) - r) / step.sum() for step in np.diag([1e-5, 1e-6, 1e-6, 1e-6])], -1)
        weight = np.repeat(1.0 / (1.0 + np.linalg.norm(r.reshape(-1, 2), axis=1) ** 2), 2)  # Cauchy, 1 px
        params = params + np.linalg.solve(jacobian.T @ (jacobian * weight[:, None]), -jacobian.T @ (weight * r))
    return float(params[0])


@pytest.mark.parametrize("gain, expected", [(1.0, 1.0), (1.05, 1 / 1.05)])
def test_the_depth_images_agree_with_the_mocap_metres(teddy, gain, expected):
    frames, poses = teddy
    dis = DisFlow(FlowConfig().dis)
    scales = [_depth_scale(frames[i], frames[i + GAP], poses[i], poses[i + GAP], gain, dis) for i in FIRST_FRAMES]
    assert abs(np.median(scales) - expected) < 0.015, np.round(scales, 4)
