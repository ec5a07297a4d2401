"""How dense flow reaches the engine's 1/8 grid, and what the motion filter measures."""

import cv2
import numpy as np
import pytest

from romeo_harness.core.camera import Camera
from romeo_harness.methods.vo import EngineConfig, VOEngine
from romeo_harness.methods.vo.flow import FlowModel, FlowPrediction, pool_to_grid, sample_at_grid


def _step_edge_prediction(edge_x: int = 13, jump_px: float = 16.0) -> FlowPrediction:
    """A 32x16 field whose pixels left of ``edge_x`` stay and the rest move ``jump_px``
    right: two surfaces meeting inside grid block 1 (fine x 8-15), after its centre 11.5."""
    h, w = 16, 32
    grid = np.stack(np.meshgrid(np.arange(w), np.arange(h)), -1).astype(np.float32)
    target = grid.copy()
    target[:, edge_x:, 0] += jump_px
    return FlowPrediction(target, np.ones((h, w), np.float32))


def test_sampling_at_grid_centres_keeps_a_depth_edge_that_pooling_mixes():
    prediction = _step_edge_prediction()
    sampled, conf = sample_at_grid(prediction, 8)
    pooled, _ = pool_to_grid(prediction, 8)
    # Grid pixel u sits at fine x = 8 (u + 0.5) - 0.5: its block's own motion, in grid units.
    assert sampled.shape == (2, 4, 2) and np.allclose(conf, 1.0)
    assert np.allclose(sampled[:, 1, 0], 1.0)  # block 1's centre is on the surface that stays
    assert np.allclose(sampled[:, 2, 0], 2.0 + 16.0 / 8)  # block 2 moved 16 px = 2 grid px
    assert abs(pooled[0, 1, 0] - 1.0) > 0.5  # the block mean is between the two surfaces


class _ShiftWithOutliers(FlowModel):
    """Every grid pixel moves ``shift`` grid px right, except a fraction replaced by random
    grid pixels (gross mismatches); confidence 1 everywhere, as an uncertified matcher."""

    name = "test-shift"

    def __init__(self, shift: float, outlier_fraction: float) -> None:
        self.shift, self.outlier_fraction = shift, outlier_fraction
        self.rng = np.random.default_rng(0)

    def predict(self, image_i, image_j, induced_px, edge):
        raise NotImplementedError

    def predict_grid(self, image_i, image_j, induced_px, edge, factor):
        h, w = image_i.shape[0] // factor, image_i.shape[1] // factor
        target = np.stack(np.meshgrid(np.arange(w), np.arange(h)), -1).astype(np.float64)
        target[..., 0] += self.shift
        wrong = self.rng.random((h, w)) < self.outlier_fraction
        target[wrong] = self.rng.uniform([0, 0], [w - 1, h - 1], size=(int(wrong.sum()), 2))
        return target, np.ones((h, w), np.float32)


@pytest.mark.parametrize("shift_grid_px, outliers, keyframes", [
    (0.5, 0.1, 1),  # 4 px of motion: below the 8 px filter, whatever the outliers say
    (0.5, 0.0, 1),
    (2.0, 0.0, 2),  # 16 px: a keyframe
])
def test_motion_filter_measures_the_fitted_motion_not_the_raw_targets(shift_grid_px, outliers, keyframes):
    """One match in ten at a random pixel of a 40x30 grid is ~15 grid px off: the raw
    targets' mean flow would be ~0.9 x 4 + 0.1 x 120 = 16 px, a keyframe at every frame.
    The filter reads the flow the robustly fitted pose induces instead."""
    camera = Camera.from_params(320, 240, 200.0, 200.0, 159.5, 119.5)
    engine = VOEngine(camera, _ShiftWithOutliers(shift_grid_px, outliers), EngineConfig(two_view_init=False))
    image = np.zeros((240, 320, 3), np.uint8)
    engine.track(0, image)
    engine.track(1, image)
    assert engine.lost_at is None
    assert engine.n_keyframes == keyframes


def test_unknown_motion_model_is_refused():
    camera = Camera.from_params(64, 48, 50.0, 50.0, 31.5, 23.5)
    with pytest.raises(ValueError, match="motion_model"):
        VOEngine(camera, _ShiftWithOutliers(0.0, 0.0), EngineConfig(motion_model="spline"))


def test_dis_grid_answer_equals_the_dense_answer_read_at_the_centres():
    """DisFlow.predict_grid computes its confidence only at the 4 fine pixels each grid
    centre reads; it must equal sample_at_grid of the full-resolution answer."""
    from romeo_harness.methods.vo.flow import DisFlow

    rng = np.random.default_rng(3)
    texture = cv2.GaussianBlur(rng.random((64, 96)).astype(np.float32), (0, 0), 1.5)
    image_i = (texture - texture.min()) / (texture.max() - texture.min())
    image_j = np.roll(image_i, 2, axis=1)
    induced = np.stack(np.meshgrid(np.arange(96), np.arange(64)), -1).astype(np.float32)
    induced[..., 0] += 1.5  # half of the true motion: DIS measures the rest
    flow = DisFlow()
    dense = sample_at_grid(flow.predict(image_i, image_j, induced, (0, 1)), 8)
    grid = flow.predict_grid(image_i, image_j, induced, (0, 1), 8)
    np.testing.assert_allclose(grid[0], dense[0], atol=1e-5)
    np.testing.assert_allclose(grid[1], dense[1], atol=1e-5)
    assert grid[1].mean() > 0.2  # a textured pair: most of the grid is confident


def _textured_pair(h: int, w: int, shift: tuple[float, float], seed: int = 5):
    """A smooth random texture and the same texture moved by ``shift`` (x, y) px."""
    rng = np.random.default_rng(seed)
    texture = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32), (0, 0), 2.0)
    image_i = (texture - texture.min()) / (texture.max() - texture.min())
    grid = np.stack(np.meshgrid(np.arange(w), np.arange(h)), -1).astype(np.float32)
    image_j = cv2.remap(image_i, grid[..., 0] - shift[0], grid[..., 1] - shift[1], cv2.INTER_CUBIC,
                        borderMode=cv2.BORDER_REFLECT)
    return image_i, image_j, grid


def test_dis_on_a_shrunk_pair_still_measures_the_residual_to_a_fraction_of_a_pixel():
    """Above max_pixels DIS runs on the pair shrunk to that size; its flow is read back at
    full-size positions in full-size pixels, so the grid targets stay sub-pixel. Measured
    on this pair (median error, full-size px): the preset's smoothing 0.08 full size, 0.04
    shrunk; the engine's weak smoothing 0.13 full size, 0.29 shrunk (noisier, unbiased)."""
    from romeo_harness.methods.vo.flow import DisFlow, DisFlowConfig

    h, w = 320, 512  # KITTI's configured size: shrunk by 0.68 under the default cap
    shift = (3.3, -1.6)
    image_i, image_j, grid = _textured_pair(h, w, shift)
    induced = grid.copy()
    induced[..., 0] += 1.0  # the induced flow is 2.3 px and 1.6 px off: DIS measures that
    centres = np.stack(np.meshgrid(np.arange(w // 8), np.arange(h // 8)), -1)
    inner = (slice(3, -3), slice(3, -3))  # away from the borders DIS cannot see past

    def median_error_px(config: DisFlowConfig) -> float:
        flow = DisFlow(config)
        if config.max_pixels:
            assert not (flow._both_ways(image_i, image_i, flow._dis)[2] == 1).all()  # it did shrink
        target, conf = flow.predict_grid(image_i, image_j, induced, (0, 1), 8)
        assert conf[inner].mean() > 0.5
        return float(np.median(np.linalg.norm((target - centres)[inner] * 8 - np.array(shift), axis=-1)))

    smooth = {"variational_refinement_alpha": 20.0}
    assert median_error_px(DisFlowConfig(**smooth)) < 0.1
    assert median_error_px(DisFlowConfig(**smooth)) <= median_error_px(DisFlowConfig(max_pixels=0, **smooth)) + 0.05
    assert median_error_px(DisFlowConfig()) < 0.35


@pytest.mark.parametrize("width, height, keyframes", [(320, 240, 2), (640, 480, 1)])
def test_motion_filter_thresholds_grow_with_images_wider_than_320(width, height, keyframes):
    """12 px of motion is a keyframe at 320 px wide (> 8 px of parallax) but not at 640,
    where the same scene motion is 24 px and the thresholds are twice as large: the same
    motion gives the same keyframes at any size (here 12 px is given at both sizes)."""
    camera = Camera.from_params(width, height, 200.0, 200.0, width / 2 - 0.5, height / 2 - 0.5)
    engine = VOEngine(camera, _ShiftWithOutliers(12.0 / 8, 0.0), EngineConfig(two_view_init=False))
    assert engine.threshold_scale == max(1.0, width / 320)
    image = np.zeros((height, width, 3), np.uint8)
    engine.track(0, image)
    engine.track(1, image)
    assert engine.n_keyframes == keyframes


def test_dis_falls_back_to_the_presets_smoothing_only_where_the_weak_answer_is_seldom_confident(monkeypatch):
    from romeo_harness.methods.vo.flow import DisFlow

    flow = DisFlow()
    h, w = 16, 24
    answers = {"weak": None, "smooth": (np.full((h, w, 2), 7.0, np.float32), np.full((h, w), 0.9, np.float32))}
    calls = []

    def measure_with(dis, image_i, warped_j, induced_px, rows, cols):
        which = "weak" if dis is flow._dis else "smooth"
        calls.append(which)
        return answers[which]

    monkeypatch.setattr(flow, "_measure_with", measure_with)
    image = np.zeros((h, w), np.float32)
    induced = np.zeros((h, w, 2), np.float32)
    answers["weak"] = (np.zeros((h, w, 2), np.float32), np.full((h, w), 0.1, np.float32))  # blur: 0 % confident
    target, conf = flow._measure(image, image, induced, np.arange(h), np.arange(w))
    assert calls == ["weak", "smooth"] and np.all(target == 7.0) and np.all(conf == 0.9)
    calls.clear()
    answers["weak"] = (np.zeros((h, w, 2), np.float32), np.full((h, w), 0.8, np.float32))  # confident: kept
    target, conf = flow._measure(image, image, induced, np.arange(h), np.arange(w))
    assert calls == ["weak"] and np.all(target == 0.0)
