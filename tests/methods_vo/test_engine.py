"""Engine behaviour: one pose per frame whatever happens, bounded memory, honest status,
and a window that code outside the engine reads but changes only through the engine."""

import cv2
import numpy as np
import pytest

from romeo_harness.core.camera import Camera
from romeo_harness.methods.vo import ConstantDepth, EngineConfig, VOEngine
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
    window = engine.window
    assert len(window) <= config.window
    frames_in_edges = {f for key in window.edges for f in key}
    assert frames_in_edges <= set(window.frame_indices)
    assert engine.trajectory()[0].shape == (40, 4, 4)


def _sliding_frames(n: int, seed: int = 1) -> list[np.ndarray]:
    """A smooth texture sliding 3 px per frame (DIS tracks it without losing)."""
    texture = cv2.GaussianBlur(np.random.default_rng(seed).random((48, 400)).astype(np.float32),
                               (0, 0), 1.5)
    grey = ((texture - texture.min()) / (texture.max() - texture.min()) * 255).astype(np.uint8)
    return [np.stack([grey[:, 3 * k: 3 * k + 64]] * 3, -1) for k in range(n)]


def _small_engine(depth=None) -> VOEngine:
    cam = Camera.from_params(64, 48, 50.0, 50.0, 31.5, 23.5)
    # A sliding flat texture has no parallax: the two-view start would wait for ever (it
    # needs depth differences to tell translation from rotation), so these mechanics tests
    # start from constant depth.
    config = EngineConfig(window=4, warmup_keyframes=2, keyframe_min_flow_px=0.5, flow_rounds=1,
                          two_view_init=False)
    return VOEngine(cam, DisFlow(), config, depth=depth)


def test_the_window_view_is_read_only():
    engine = _small_engine()
    for k, image in enumerate(_sliding_frames(8)):
        engine.track(k, image)
    window = engine.window
    newest = window[-1]
    assert newest.frame_index == window.frame_indices[-1] and len(window.edges) > 0
    for array in (newest.grey, newest.cam_from_world, newest.inv_depth):
        with pytest.raises(ValueError, match="read-only"):
            array[0, 0] = 0.0
    edge = next(iter(window.edges.values()))
    assert edge.target.shape == (*window.grid_shape, 2) and edge.confidence.shape == window.grid_shape
    with pytest.raises(ValueError, match="read-only"):
        edge.confidence[0, 0] = 1.0
    with pytest.raises(TypeError):
        window.edges[(0, 1)] = edge
    assert window.pairs() == tuple(engine.window_edges())


class _DepthSetter(ConstantDepth):
    """After BA iteration 1 of every keyframe: a constant depth and half the pixels dropped,
    set through the engine's call, as RoMeO's MVS does."""

    def __init__(self) -> None:
        super().__init__(1.0)
        self.applied: list[bool] = []  # per call: the engine's window showed the new depth

    def after_iteration(self, engine, iteration):
        if iteration != 1:
            return False
        window = engine.window
        h, w = window.grid_shape
        keep = np.zeros((h, w), bool)
        keep[:, : w // 2] = True
        engine.set_keyframe_depth(window[-1].frame_index, np.full((h, w), 4.0), keep)
        self.applied.append(bool(np.all(engine.window[-1].inv_depth == 0.25)))
        return True


def test_a_depth_source_changes_depths_only_through_the_engine_call():
    source = _DepthSetter()
    engine = _small_engine(source)
    for k, image in enumerate(_sliding_frames(12)):
        engine.track(k, image)
    assert engine.lost_at is None and len(source.applied) == engine.n_keyframes - 1
    assert all(source.applied)
    for keyframe in engine.window:  # every optimised keyframe keeps the mask it was given
        assert keyframe.keep is not None
        assert keyframe.keep[:, :4].all() and not keyframe.keep[:, 4:].any()


def test_set_keyframe_depth_refuses_what_it_cannot_use():
    engine = _small_engine()
    for k, image in enumerate(_sliding_frames(4)):
        engine.track(k, image)
    window = engine.window
    frame, shape = window[-1].frame_index, window.grid_shape
    with pytest.raises(ValueError, match="not a keyframe in the window"):
        engine.set_keyframe_depth(999, np.ones(shape))
    with pytest.raises(ValueError, match=f"keyframe {frame}: depth must be finite, > 0"):
        engine.set_keyframe_depth(frame, np.zeros(shape))
    with pytest.raises(ValueError, match="grid shape"):
        engine.set_keyframe_depth(frame, np.ones((2, 2)))
    with pytest.raises(ValueError, match="keep must be"):
        engine.set_keyframe_depth(frame, np.ones(shape), keep=np.ones((2, 2), bool))
    engine.set_keyframe_depth(frame, np.full(shape, 2.0))
    np.testing.assert_array_equal(engine.window[-1].inv_depth, np.full(shape, 0.5))
    assert window[-1].inv_depth[0, 0] != 0.5  # an earlier view is a snapshot


class _FadingFlow(DisFlow):
    """DIS whose confident cells shrink by a fifth per frame between an edge's two frames,
    as a matcher's coverage does while the views part."""

    def predict_grid(self, image_i, image_j, induced_px, edge, factor):
        target, conf = super().predict_grid(image_i, image_j, induced_px, edge, factor)
        kept = max(0.1, 1.0 - 0.2 * abs(edge[1] - edge[0]))
        conf = conf.copy()
        conf[int(np.ceil(kept * conf.shape[0])):] = 0.0
        return target, conf


def test_a_frame_whose_edge_lost_coverage_becomes_a_keyframe():
    """The motion thresholds never fire here (1000 px); only the coverage rule makes
    keyframes: with 0.5, the third frame after a keyframe keeps 40 % of the rows. Without
    it every frame is tracked against the first keyframe, whose overlap runs out."""
    cam = Camera.from_params(64, 48, 50.0, 50.0, 31.5, 23.5)
    runs = {}
    for below in (0.0, 0.5):
        config = EngineConfig(window=4, warmup_keyframes=2, keyframe_min_flow_px=1e3,
                              keyframe_min_parallax_px=1e3, flow_rounds=1, two_view_init=False,
                              min_confident_fraction=0.01, keyframe_below_coverage=below)
        engine = VOEngine(cam, _FadingFlow(), config)
        for k, image in enumerate(_sliding_frames(12)):
            engine.track(k, image)
        runs[below] = engine
    assert tuple(runs[0.0].window.frame_indices) == (0,)
    assert runs[0.5].lost_at is None and len(runs[0.5].window.frame_indices) >= 3


class _RecordingFlow(DisFlow):
    """DIS, recording which edges (frame i, frame j) it was asked to measure."""

    def __init__(self) -> None:
        super().__init__()
        self.edges: list[tuple[int, int]] = []

    def predict_grid(self, image_i, image_j, induced_px, edge, factor):
        self.edges.append(tuple(edge))
        return super().predict_grid(image_i, image_j, induced_px, edge, factor)


@pytest.mark.parametrize("fill", [64, 0])
def test_frames_between_keyframes_are_fitted_again_against_the_keyframe_after_them(fill):
    """With ``fill_max_frames`` a non-keyframe is measured, once the next keyframe exists,
    from that keyframe too (DROID-SLAM's trajectory filler does so at the end of a run);
    with 0 only from the keyframe before it. Every frame keeps one valid pose."""
    cam = Camera.from_params(64, 48, 50.0, 50.0, 31.5, 23.5)
    config = EngineConfig(window=4, warmup_keyframes=2, keyframe_min_flow_px=8.0, flow_rounds=1,
                          two_view_init=False, fill_max_frames=fill)
    flow = _RecordingFlow()
    engine = VOEngine(cam, flow, config)
    frames = _sliding_frames(16)
    for k, image in enumerate(frames):
        engine.track(k, image)
    keyframes = sorted(engine.keyframe_poses) + list(engine.window.frame_indices)
    between = [(b, f) for a, b in zip(keyframes, keyframes[1:]) for f in range(a + 1, b)]
    assert between, keyframes  # the motion filter left frames between keyframes
    measured_from_after = [edge for edge in between if edge in flow.edges]
    if fill:
        assert measured_from_after == between
    else:
        assert measured_from_after == []
    poses, valid = engine.trajectory()
    assert valid.all() and np.isfinite(poses).all()
