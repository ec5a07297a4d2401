"""The ``sensor`` depth prior: the dataset's depth images unchanged, holes masked, not an ORACLE."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from romeo_harness.methods.base import MethodError
from romeo_harness.methods.priors import MonoDepthConfig, make_mono_depth
from romeo_harness.methods.priors.sensor_depth import SensorDepth
from romeo_harness.methods.romeo.guidance import (
    GuidanceConfig,
    RomeoDepth,
    pool_inverse_depth,
    pool_valid,
    sample_inverse_depth_at_centres,
)
from romeo_harness.report.tables.layout import SENSOR_MARK, TableOptions


def _depth_with_hole() -> np.ndarray:
    depth = np.full((16, 24), 2.0, np.float32)
    depth[:8, :8] = 0.0  # one 8x8 cell the sensor did not measure
    depth[10, 20] = np.nan
    return depth


def test_the_prior_is_the_depth_image_itself_with_holes_kept_as_zero() -> None:
    model = make_mono_depth(MonoDepthConfig(model="sensor"), "indoor")
    assert isinstance(model, SensorDepth) and not model.is_oracle and model.masks_invalid
    image = np.zeros((16, 24, 3), np.uint8)
    out = model.predict(image, 3, _depth_with_hole())
    assert out.dtype == np.float32
    assert (out[:8, :8] == 0).all() and out[10, 20] == 0
    expected = np.nan_to_num(_depth_with_hole(), nan=0.0)
    np.testing.assert_array_equal(out, expected)  # nothing else changed: no noise, no scale


def test_no_depth_or_an_empty_depth_image_is_a_clear_error() -> None:
    model = SensorDepth()
    with pytest.raises(MethodError, match="no depth image"):
        model.predict(np.zeros((4, 4, 3), np.uint8), 0, None)
    with pytest.raises(MethodError, match="no valid pixel"):
        model.predict(np.zeros((4, 4, 3), np.uint8), 0, np.zeros((4, 4), np.float32))
    with pytest.raises(MethodError, match="does not match"):
        model.predict(np.zeros((4, 4, 3), np.uint8), 0, np.ones((5, 4), np.float32))


def test_cells_without_a_valid_pixel_are_masked_not_filled() -> None:
    depth = _depth_with_hole()
    assert pool_valid(depth, 8, (2, 3)).tolist() == [[False, True, True], [True, True, True]]
    guidance = RomeoDepth(SensorDepth(), GuidanceConfig(regularization="always"), "indoor", 8)
    guidance.set_frame(5, np.zeros((16, 24, 3), np.uint8), depth)
    rho = guidance.initial_inv_depth(5, None, (2, 3), None)
    assert np.isclose(rho[0, 0], 0.5)  # the engine starts the hole at the median ...
    prior = guidance.prior([5], torch.ones(1, 2, 3, dtype=torch.float64))
    weight = prior.weight[0]
    assert weight[0, 0] == 0  # ... but the depth term does not pull towards that guess
    assert torch.allclose(weight.flatten()[1:], torch.full((5,), guidance.config.lam, dtype=torch.float64))


def test_a_keyframe_the_sensor_has_no_depth_for_goes_without_a_depth_term() -> None:
    """TUM's depth stream drops frames (fr3/teddy's frame 148 has no depth image within
    20 ms): once the sequence has brought depth, such a keyframe starts from the previous
    keyframe's depths, as DROID-VO's do, and has no depth term; a sequence that has
    brought none is still the sensor's clear error."""
    guidance = RomeoDepth(SensorDepth(), GuidanceConfig(regularization="always"), "indoor", 8)
    image = np.zeros((16, 24, 3), np.uint8)
    guidance.set_frame(0, image, None)
    with pytest.raises(MethodError, match="no depth image"):
        guidance.initial_inv_depth(0, None, (2, 3), None)
    guidance.set_frame(1, image, _depth_with_hole())
    guidance.initial_inv_depth(1, None, (2, 3), None)
    guidance.set_frame(2, image, None)
    previous = np.array([[np.nan, 0.5, 0.5], [0.25, 0.5, 1.0]])
    rho = guidance.initial_inv_depth(2, None, (2, 3), previous)
    np.testing.assert_array_equal(rho, [[0.5, 0.5, 0.5], [0.25, 0.5, 1.0]])  # the hole: the median
    prior = guidance.prior([1, 2], torch.ones(2, 2, 3, dtype=torch.float64))
    assert (prior.weight[1] == 0).all() and (prior.weight[0].flatten()[1:] > 0).all()


def test_tables_mark_sensor_depth_rows() -> None:
    assert SENSOR_MARK == " [SENSOR DEPTH]"
    assert TableOptions(sensor_depth=frozenset({"romeo_vo_sensor"})).sensor_depth == {"romeo_vo_sensor"}


def test_centre_sampling_reads_the_cell_centre_not_the_block_across_an_edge() -> None:
    """A depth edge inside the first cell column (x = 7 of 0..7): the block mean mixes the
    two surfaces, the centre read (between x = 3 and 4) stays on the near one."""
    depth = np.full((16, 16), 2.0)
    depth[:, :7] = 1.0
    rho, cells = sample_inverse_depth_at_centres(depth, 8, (2, 2))
    np.testing.assert_allclose(rho, [[1.0, 0.5], [1.0, 0.5]])
    np.testing.assert_allclose(pool_inverse_depth(depth, 8, (2, 2))[:, 0], 0.9375)
    assert cells.all()


def test_centre_sampling_uses_valid_taps_only_and_marks_cells_without_any() -> None:
    depth = np.full((16, 16), 4.0)
    depth[3, 3] = 0.0  # one of the first cell's four centre taps: the other three answer
    depth[11:13, 11:13] = 0.0  # all four taps of the last cell: no prior there
    rho, cells = sample_inverse_depth_at_centres(depth, 8, (2, 2))
    assert cells.tolist() == [[True, True], [True, False]]
    np.testing.assert_allclose(rho, 0.25)  # the empty cell takes the others' median
    with pytest.raises(ValueError, match="no valid pixel"):
        sample_inverse_depth_at_centres(np.zeros((16, 16)), 8, (2, 2))
    with pytest.raises(ValueError, match="prior_sampling"):
        GuidanceConfig(prior_sampling="nearest")


def test_the_disparity_noise_model_weights_each_cell_by_its_depth_to_the_minus_four() -> None:
    """A sensor that measures disparity has one noise level in inverse depth, so a cell
    twice as far has four times the depth noise and a sixteenth of the weight; a cell at
    1 m keeps lam. The uniform model (the paper's) weights every valid cell lam."""
    depth = np.full((16, 24), 2.0, np.float32)
    depth[:8, 8:16] = 1.0
    depth[8:, 16:] = 4.0
    depth[:8, :8] = 0.0  # a hole: no term whatever the model
    weights = {}
    for noise in ("uniform", "disparity"):
        config = GuidanceConfig(regularization="always", lam=5.0, prior_noise=noise, prior_sampling="centre")
        guidance = RomeoDepth(SensorDepth(), config, "indoor", 8)
        guidance.set_frame(5, np.zeros((16, 24, 3), np.uint8), depth)
        guidance.initial_inv_depth(5, None, (2, 3), None)
        weights[noise] = guidance.prior([5], torch.full((1, 2, 3), 0.5, dtype=torch.float64)).weight[0]
    np.testing.assert_allclose(weights["uniform"].numpy(), [[0, 2.5, 2.5], [2.5, 2.5, 2.5]])
    np.testing.assert_allclose(weights["disparity"].numpy(),
                               [[0, 2.5, 2.5 / 16], [2.5 / 16, 2.5 / 16, 2.5 / 256]])
    with pytest.raises(ValueError, match="prior_noise"):
        GuidanceConfig(prior_noise="kinect")
