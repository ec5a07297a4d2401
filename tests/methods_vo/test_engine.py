"""Engine behaviour: one pose per frame whatever happens, bounded memory, honest status."""

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.methods.vo.engine import EngineConfig, VOEngine
from romeo_harness.methods.vo.flow import DisFlow


def test_loss_while_adding_a_keyframe_still_gives_one_pose_per_frame():
    rng = np.random.default_rng(0)
    cam = Camera.from_params(64, 48, 50.0, 50.0, 31.5, 23.5)
    engine = VOEngine(cam, DisFlow(), EngineConfig(warmup_keyframes=2, keyframe_min_flow_px=1.0))
    base = rng.integers(0, 255, (48, 64), dtype=np.uint8)
    frames = [np.roll(base, 3 * k, axis=1) for k in range(6)] + [np.full((48, 64), 128, np.uint8)] * 4
    for k, image in enumerate(frames):
        engine.track(k, np.stack([image] * 3, -1))
    poses, valid = engine.trajectory()
    assert poses.shape == (len(frames), 4, 4)
    assert engine.lost_at is not None and not valid[engine.lost_at:].any()
    assert np.isfinite(poses).all()


def test_window_bounds_memory():
    rng = np.random.default_rng(1)
    cam = Camera.from_params(64, 48, 50.0, 50.0, 31.5, 23.5)
    config = EngineConfig(window=4, warmup_keyframes=2, keyframe_min_flow_px=0.5, flow_rounds=1)
    engine = VOEngine(cam, DisFlow(), config)
    base = rng.integers(0, 255, (48, 400), dtype=np.uint8)
    for k in range(40):
        image = base[:, 4 * k: 4 * k + 64]
        engine.track(k, np.stack([image] * 3, -1))
    assert len(engine.window) <= config.window
    frames_in_edges = {f for key in engine.edges for f in key}
    assert frames_in_edges <= {kf.frame_index for kf in engine.window}
    assert engine.trajectory()[0].shape == (40, 4, 4)
