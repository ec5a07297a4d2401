"""RoMeO's mechanisms on constructed cases with known answers: the gate (Eq. 2), the MVS
trigger (Eq. 3), the prior term's wiring (Eq. 1) and metric initialisation."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest
import torch

from romeo_harness.core.camera import Camera
from romeo_harness.methods.romeo.gate import AdaptiveGate, photometric_error
from romeo_harness.methods.romeo.guidance import (
    GuidanceConfig,
    RomeoDepth,
    pool_inverse_depth,
    prior_abs_rel,
)
from romeo_harness.methods.romeo.mvs_trigger import mvs_condition
from romeo_harness.methods.vo import EngineConfig, KeyframeView, VOEngine, WindowView
from romeo_harness.methods.vo.flow import DisFlow

H, W, FX = 96, 128, 100.0
DEPTH_M = 2.0
STEP_M = 0.15  # sideways camera step between keyframes


def _pose(x: float) -> torch.Tensor:
    """cam_from_world of a camera at (x, 0, 0) looking down +z."""
    pose = torch.eye(4, dtype=torch.float64)
    pose[0, 3] = -x
    return pose


def _plane_window(noise: float = 0.02) -> WindowView:
    """Three keyframes looking at a textured fronto-parallel plane at DEPTH_M, each
    STEP_M to the right of the last: image k samples the texture shifted by k * fx * t / d.
    The engine supplies the grid; the window is the read-only view the gate reads."""
    rng = np.random.default_rng(0)
    margin = 64
    texture = cv2.GaussianBlur(rng.random((H, W + 2 * margin)).astype(np.float32), (0, 0), 1.5)
    texture = (texture - texture.min()) / (texture.max() - texture.min())
    u, v = np.meshgrid(np.arange(W, dtype=np.float32), np.arange(H, dtype=np.float32))
    camera = Camera.from_params(W, H, FX, FX, (W - 1) / 2, (H - 1) / 2)
    empty = VOEngine(camera, DisFlow(), EngineConfig()).window
    inv_depth = np.full(empty.grid_shape, 1.0 / DEPTH_M)
    keyframes = []
    for k in range(3):
        shift = k * FX * STEP_M / DEPTH_M
        image = cv2.remap(texture, u + margin + shift, v, cv2.INTER_LINEAR)
        image = np.clip(image + rng.normal(0, noise, image.shape), 0, 1).astype(np.float32)
        keyframes.append(KeyframeView(k, image, _pose(k * STEP_M).numpy(), inv_depth))
    return dataclasses.replace(empty, keyframes=tuple(keyframes), n_keyframes=3)


def test_photometric_error_is_small_for_the_true_depth_and_grows_with_scale_error():
    window = _plane_window()
    true_error = photometric_error(window, 2)
    scaled = window[2].inv_depth / 1.5  # depth 1.5x too far
    assert photometric_error(window, 2, scaled) > 3 * true_error


@pytest.mark.parametrize("scale,expected", [(1.5, False), (1 / 1.5, False), (1.01, True), (1.0, True)])
def test_gate_turns_regularisation_off_for_a_1_5x_scale_error_and_on_for_a_good_prior(scale, expected):
    window = _plane_window()
    gate = AdaptiveGate(alpha=1.5)
    gate.set_initial(photometric_error(window, 2))  # eta_init: the BA depth (here the truth)
    rng = np.random.default_rng(3)
    prior_depth = DEPTH_M * scale * np.exp(rng.normal(0, 0.01, window.grid_shape))
    eta_prime = photometric_error(window, 2, torch.as_tensor(1.0 / prior_depth))
    assert gate.decide(eta_prime) is expected


def test_photometric_error_at_full_resolution_sees_a_wrong_patch_the_grid_blurs():
    """A wrong depth in a quarter of the keyframe: both resolutions see it, and the full
    resolution's relative increase is at least the grid's (texture is finer than a cell)."""
    window = _plane_window(noise=0.0)
    wrong = window[2].inv_depth.copy()
    h, w = wrong.shape
    wrong[: h // 2, : w // 2] /= 2.0  # twice as far in the top-left quarter
    ratios = {res: photometric_error(window, 2, wrong, res) / photometric_error(window, 2, None, res)
              for res in ("grid", "full")}
    assert ratios["grid"] > 1.5 and ratios["full"] >= ratios["grid"], ratios
    with pytest.raises(ValueError, match="grid', 'full'"):
        photometric_error(window, 2, None, "half")


def test_prior_abs_rel_counts_only_pixels_with_ground_truth():
    gt = np.array([[2.0, 0.0], [4.0, np.nan]])
    assert prior_abs_rel(np.array([[3.0, 9.0], [4.0, 9.0]]), gt) == pytest.approx(0.25)
    assert np.isnan(prior_abs_rel(np.ones((2, 2)), None))
    assert np.isnan(prior_abs_rel(np.ones((2, 2)), np.zeros((2, 2))))


@pytest.mark.parametrize("key,value", [("gate_resolution", "half"), ("gate_reference", "median")])
def test_guidance_refuses_unknown_gate_settings(key, value):
    from romeo_harness.core.config import ConfigError, build_config

    with pytest.raises(ValueError, match=key):
        GuidanceConfig(**{key: value})
    with pytest.raises(ConfigError, match=f"guidance.*{key}"):
        build_config(GuidanceConfig, {key: value}, where="guidance")


def test_gate_stays_off_before_the_initial_graph():
    gate = AdaptiveGate(alpha=1.75)
    assert not gate.active and gate.decide(0.0) is False
    gate.set_initial(float("nan"))  # no overlap: still waiting
    assert not gate.active


def _poses_with_turn(step_m: float, turn_deg: float) -> list[np.ndarray]:
    """cam_from_world of keyframes k-2, k-1, k: two steps of step_m, the second turned."""
    centres = [np.zeros(3), np.array([step_m, 0, 0])]
    a = np.radians(turn_deg)
    centres.append(centres[1] + step_m * np.array([np.cos(a), 0.0, np.sin(a)]))
    poses = []
    for c in centres:
        pose = np.eye(4)
        pose[:3, 3] = -c
        poses.append(pose)
    return poses


@pytest.mark.parametrize("step_m,turn_deg,fires", [
    (0.1, 20.0, True), (0.1, 10.5, True), (0.1, 29.5, True),
    (0.1, 9.5, False), (0.1, 30.5, False), (0.1, 0.0, False), (0.1, 90.0, False),
    (0.049, 20.0, False),  # 0.098 m in total: not enough translation
    (0.051, 20.0, True),
])
def test_mvs_trigger_fires_exactly_on_eq3(step_m, turn_deg, fires):
    assert mvs_condition(*_poses_with_turn(step_m, turn_deg)) is fires


def test_mvs_trigger_uses_relative_translations_of_the_ba_poses():
    # A pure rotation of the last camera changes t_{k-1,k} without moving any centre.
    poses = _poses_with_turn(0.1, 0.0)
    yaw = np.radians(20.0)
    rotation = np.array([[np.cos(yaw), 0, np.sin(yaw)], [0, 1, 0], [-np.sin(yaw), 0, np.cos(yaw)]])
    turned = np.eye(4)
    turned[:3, :3] = rotation
    poses[2] = turned @ poses[2]
    assert mvs_condition(*poses)


class _ScaledOracle:
    """A mono 'model' returning GT depth times a factor (a constructed prior)."""

    name = "scaled-gt (ORACLE)"

    def __init__(self, factor: float) -> None:
        self.factor = factor

    is_oracle = True

    def predict(self, image, frame_index, gt_depth_m):
        return gt_depth_m * self.factor


def test_metric_initialisation_pools_the_prior_to_the_grid_in_inverse_depth():
    depth = np.full((16, 16), 2.0)
    depth[:8, :8] = 4.0
    depth[0, 0] = 0.0  # invalid pixel: ignored by the mean
    pooled = pool_inverse_depth(depth, 8, (2, 2))
    assert np.allclose(pooled, [[0.25, 0.5], [0.5, 0.5]])
    source = RomeoDepth(_ScaledOracle(1.0), GuidanceConfig(), "indoor", 8)
    source.set_frame(7, np.zeros((16, 16, 3), np.uint8), depth)
    rho = source.initial_inv_depth(7, None, (2, 2), None)
    assert np.allclose(rho, pooled)
    with pytest.raises(RuntimeError, match="set_frame"):
        source.initial_inv_depth(8, None, (2, 2), None)


@pytest.mark.parametrize("mode,expect_prior", [("always", True), ("never", False), ("adaptive", False)])
def test_prior_term_follows_the_regularisation_mode(mode, expect_prior):
    source = RomeoDepth(_ScaledOracle(1.0), GuidanceConfig(regularization=mode), "outdoor", 8)
    depth = np.full((16, 16), 3.0)
    source.set_frame(0, np.zeros((16, 16, 3), np.uint8), depth)
    source.initial_inv_depth(0, None, (2, 2), None)
    confidence = torch.full((1, 2, 2), 0.5, dtype=torch.float64)
    prior = source.prior([0], confidence)
    assert (prior is not None) is expect_prior
    if prior is not None:  # Eq. 1: C_i * lambda * w, towards the prior depth
        assert torch.allclose(prior.weight, torch.full((1, 2, 2), 0.05 * 0.5, dtype=torch.float64))
        assert torch.allclose(prior.depth, torch.full((1, 2, 2), 3.0, dtype=torch.float64))
    assert source.gate.alpha == 1.75
