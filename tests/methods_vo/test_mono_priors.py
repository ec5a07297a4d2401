"""Monocular depth priors: the ORACLE's noise statistics, determinism and errors; the
DPT-Hybrid and Depth-Anything-V2 loaders on small generated weights."""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest

from romeo_harness.core.camera import Camera
from romeo_harness.core.config import ConfigError, build_config
from romeo_harness.core.registry import RegistryError
from romeo_harness.datasets.synthetic.render import render_depth
from romeo_harness.datasets.synthetic.scene import indoor_room, street_scene
from romeo_harness.methods.base import MethodError, MethodUnavailable
from romeo_harness.methods.priors.mono import DPT_CONVERSION, MonoDepthConfig, make_mono_depth
from romeo_harness.methods.priors.noise import (
    CORRUPTION_AT_ONE,
    CORRUPTION_KINDS,
    NOISE_PROFILES,
    NoiseConfig,
    corrupted_noise,
    noise_profile,
    noisy_depth,
)

CAMERA = Camera.from_params(160, 120, 120.0, 120.0, 79.5, 59.5)


def _look(yaw: float, x: float, y: float, z: float) -> np.ndarray:
    """world_from_cam looking horizontally along ``yaw`` (OpenCV axes, world z up)."""
    forward = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    pose = np.eye(4)
    pose[:3, :3] = np.stack([right, [0.0, 0.0, -1.0], forward], axis=1)
    pose[:3, 3] = [x, y, z]
    return pose


@pytest.fixture(scope="module")
def room_depths() -> list[np.ndarray]:
    """Exact depth of 10 views of a furnished room (walls, boxes: discontinuities)."""
    scene = indoor_room(np.random.default_rng(0))
    return [render_depth(scene, _look(0.7 * k, 0.3 * np.cos(k), 0.2 * np.sin(k), 1.4), CAMERA)
            for k in range(10)]


@pytest.fixture(scope="module")
def street_depth() -> np.ndarray:
    """A street view with sky (GT depth 0 there)."""
    scene = street_scene(np.random.default_rng(3), 200.0)
    depth = render_depth(scene, _look(0.0, 0.0, 0.0, 1.6), CAMERA)
    assert 0.05 < (depth <= 0).mean() < 0.95
    return depth


def _stats(pred: np.ndarray, gt: np.ndarray) -> tuple[float, float, float]:
    """AbsRel, delta1 and median ratio pred / gt on pixels with GT."""
    valid = gt > 0
    ratio = pred[valid] / gt[valid]
    abs_rel = float(np.mean(np.abs(ratio - 1.0)))
    delta1 = float(np.mean(np.maximum(ratio, 1.0 / ratio) < 1.25))
    return abs_rel, delta1, float(np.median(ratio))


def _profile_stats(depths, config: NoiseConfig, seed: int = 0) -> np.ndarray:
    return np.array([_stats(noisy_depth(gt, config, seed, k), gt) for k, gt in enumerate(depths)])


# ----------------------------------------------------------------------------- ORACLE noise


def test_default_profile_is_dpt_hybrid_class(room_depths):
    stats = _profile_stats(room_depths, NOISE_PROFILES["default"])
    abs_rel, delta1, _ = stats.mean(axis=0)
    # DPT-Hybrid fine-tuned on NYUv2: AbsRel 0.110, delta1 0.904 (the docstring's anchor)
    assert 0.07 <= abs_rel <= 0.14
    assert 0.85 <= delta1 <= 0.97
    assert np.median(stats[:, 2]) == pytest.approx(1.0, abs=0.04)


def test_biased_profile_has_1_5x_scale(room_depths):
    stats = _profile_stats(room_depths, noise_profile("biased"))
    assert np.median(stats[:, 2]) == pytest.approx(1.5, rel=0.03)


@pytest.mark.parametrize("scale_bias", [0.7, 1.0, 1.3])
def test_median_ratio_equals_scale_bias_per_frame(room_depths, scale_bias):
    config = dataclasses.replace(NOISE_PROFILES["default"], scale_bias=scale_bias,
                                 frame_scale_sigma=0.0, depth_exponent=1.0)
    stats = _profile_stats(room_depths, config)
    np.testing.assert_allclose(stats[:, 2], scale_bias, rtol=0.03)


def test_profiles_are_ordered_by_quality(room_depths):
    abs_rel = {name: _profile_stats(room_depths, cfg)[:, 0].mean()
               for name, cfg in NOISE_PROFILES.items() if name != "biased"}
    assert abs_rel["good"] < 0.04
    assert abs_rel["good"] < abs_rel["default"] < abs_rel["bad"]
    assert abs_rel["bad"] > 0.2


def test_without_noise_terms_the_oracle_is_exact(room_depths):
    clean = NoiseConfig(frame_scale_sigma=0.0, depth_exponent=1.0, warp_sigma=0.0,
                        pixel_sigma=0.0, edge_blur_px=0.0, blob_rate=0.0)
    gt = room_depths[0]
    np.testing.assert_allclose(noisy_depth(gt, clean, 0, 0), gt, rtol=1e-6)
    shifted = dataclasses.replace(clean, shift_m=0.5)
    np.testing.assert_allclose(noisy_depth(gt, shifted, 0, 0), gt + 0.5, rtol=1e-6)
    inv = dataclasses.replace(clean, inv_shift_per_m=0.1)
    np.testing.assert_allclose(noisy_depth(gt, inv, 0, 0), 1.0 / (1.0 / gt + 0.1), rtol=1e-5)


def test_edges_are_blurred_and_blobs_are_wrong(room_depths):
    gt = room_depths[1]
    base = NoiseConfig(frame_scale_sigma=0.0, depth_exponent=1.0, warp_sigma=0.0,
                       pixel_sigma=0.0, edge_blur_px=0.0, blob_rate=0.0)
    blurred = noisy_depth(gt, dataclasses.replace(base, edge_blur_px=3.0), 0, 1)
    changed = np.abs(blurred / gt - 1) > 1e-3
    assert 0 < changed.mean() < 0.3  # only a band around the discontinuities moves
    blobs = noisy_depth(gt, dataclasses.replace(base, blob_rate=4.0, blob_factor=(1.5, 1.6)), 0, 1)
    ratio = blobs / gt
    assert (np.abs(np.log(ratio)) > np.log(1.4)).mean() > 0.005  # whole regions wrong by ~1.5x


def test_invalid_gt_gets_a_far_finite_wrong_depth(street_depth):
    pred = oracle().predict(np.zeros((*street_depth.shape, 3), np.uint8), 3, street_depth)
    assert pred.shape == street_depth.shape and pred.dtype == np.float32
    assert np.isfinite(pred).all() and (pred > 0).all()
    sky = street_depth <= 0
    far = np.percentile(street_depth[~sky], 99)
    assert np.median(pred[sky]) > far


def oracle(**kwargs):
    return make_mono_depth(MonoDepthConfig(model="oracle", **kwargs), "outdoor")


def test_oracle_is_deterministic_by_seed_and_frame(room_depths):
    gt = room_depths[2]
    image = np.zeros((*gt.shape, 3), np.uint8)
    model = oracle(seed=7)
    first = model.predict(image, 5, gt)
    model.predict(image, 6, gt)  # another frame in between changes nothing
    np.testing.assert_array_equal(model.predict(image, 5, gt), first)
    np.testing.assert_array_equal(oracle(seed=7).predict(image, 5, gt), first)
    assert not np.array_equal(model.predict(image, 6, gt), first)
    assert not np.array_equal(oracle(seed=8).predict(image, 5, gt), first)


def test_oracle_is_named_so():
    model = oracle()
    assert model.is_oracle and model.name == "oracle"
    assert "ORACLE" in type(model).__doc__


def test_oracle_without_gt_depth_is_a_clear_error():
    with pytest.raises(MethodError, match=r"ORACLE.*frame 4.*ground-truth depth.*None"):
        oracle().predict(np.zeros((8, 8, 3), np.uint8), 4, None)
    with pytest.raises(MethodError, match="no valid pixel"):
        oracle().predict(np.zeros((8, 8, 3), np.uint8), 4, np.zeros((8, 8)))
    with pytest.raises(MethodError, match="does not match"):
        oracle().predict(np.zeros((8, 8, 3), np.uint8), 4, np.ones((8, 9)))


def test_profiles_and_config_checks():
    assert set(NOISE_PROFILES) == {"default", "biased", "good", "bad"}
    assert NOISE_PROFILES["default"] == NoiseConfig()
    assert NOISE_PROFILES["biased"].scale_bias == 1.5
    with pytest.raises(MethodError, match="known: bad, biased, default, good"):
        noise_profile("terrible")
    with pytest.raises(MethodError, match="either noise_profile or noise"):
        MonoDepthConfig(model="oracle", noise_profile="bad", noise=NoiseConfig(scale_bias=2.0))
    conf = MonoDepthConfig(model="oracle", noise_profile="good")
    assert conf.resolved_noise() == NOISE_PROFILES["good"]
    with pytest.raises(MethodError, match="scale_bias must be > 0"):
        NoiseConfig(scale_bias=0.0)


# ----------------------------------------------------------------------------- severity


def test_severity_zero_is_the_good_profile_for_every_kind():
    for kind in CORRUPTION_KINDS:
        assert corrupted_noise(kind, 0.0) == NOISE_PROFILES["good"]


@pytest.mark.parametrize("kind", CORRUPTION_KINDS)
def test_severity_moves_only_its_kind_and_goes_beyond_bad(kind):
    good, bad, top = NOISE_PROFILES["good"], NOISE_PROFILES["bad"], corrupted_noise(kind, 1.0)
    changed = {f.name for f in dataclasses.fields(NoiseConfig) if getattr(top, f.name) != getattr(good, f.name)}
    assert set(CORRUPTION_AT_ONE[kind]) <= changed
    assert changed <= set(CORRUPTION_AT_ONE[kind]) | {"blob_radius", "blob_factor", "warp_cells"}
    for name, value in CORRUPTION_AT_ONE[kind].items():
        # beyond bad: farther from good than bad is (scale: bad's 0.8 is 0.2 from 1; 2.0 is 1.0)
        assert abs(value - getattr(good, name)) > abs(getattr(bad, name) - getattr(good, name))
        half = getattr(corrupted_noise(kind, 0.5), name)
        assert half == pytest.approx((getattr(good, name) + value) / 2)


@pytest.mark.parametrize("kind", ["jitter", "blobs", "warp", "scale"])
def test_abs_rel_grows_with_severity(room_depths, kind):
    """The kinds that change depth values in bulk pass the bad profile's AbsRel at 1."""
    means = [_profile_stats(room_depths, corrupted_noise(kind, s))[:, 0].mean() for s in (0.0, 0.33, 0.67, 1.0)]
    assert np.all(np.diff(means) > 0), means
    assert means[0] < 0.04
    assert means[-1] > 0.2, means


def test_edge_bleeding_grows_but_stays_local(room_depths):
    """Edge bleeding only touches the band at discontinuities: AbsRel grows, stays small."""
    means = [_profile_stats(room_depths, corrupted_noise("edges", s))[:, 0].mean() for s in (0.0, 0.5, 1.0)]
    assert means[0] < means[1] < means[2] < 0.15, means


def test_corruption_config_rules():
    conf = MonoDepthConfig(model="oracle", corruption="blobs", severity=0.67)
    assert conf.resolved_noise() == corrupted_noise("blobs", 0.67)
    with pytest.raises(MethodError, match="corruption and severity go together"):
        MonoDepthConfig(model="oracle", corruption="blobs")
    with pytest.raises(MethodError, match="corruption and severity go together"):
        MonoDepthConfig(model="oracle", severity=0.5)
    with pytest.raises(MethodError, match="cannot be combined with noise_profile"):
        MonoDepthConfig(model="oracle", corruption="blobs", severity=0.5, noise_profile="bad")
    with pytest.raises(MethodError, match="cannot be combined"):
        MonoDepthConfig(model="oracle", corruption="blobs", severity=0.5, noise=NoiseConfig(scale_bias=2.0))
    with pytest.raises(MethodError, match="known: jitter, blobs, edges, warp, scale"):
        MonoDepthConfig(model="oracle", corruption="fog", severity=0.5)
    with pytest.raises(MethodError, match=r"in \[0, 1\], got 1.5"):
        MonoDepthConfig(model="oracle", corruption="warp", severity=1.5)
    with pytest.raises(ConfigError, match="mono.*corruption and severity"):
        build_config(MonoDepthConfig, {"model": "oracle", "corruption": "warp"}, where="mono")


def test_config_builds_from_yaml_data():
    conf = build_config(MonoDepthConfig, {"model": "oracle", "seed": 3,
                                          "noise": {"scale_bias": 1.2, "blob_radius": [0.1, 0.2]}})
    assert conf.noise.scale_bias == 1.2 and conf.noise.blob_radius == (0.1, 0.2)
    assert conf.noise.pixel_sigma == NoiseConfig().pixel_sigma
    with pytest.raises(ConfigError, match="did you mean 'scale_bias'"):
        build_config(MonoDepthConfig, {"noise": {"scale_bais": 1.2}})
    with pytest.raises(ConfigError, match="prior.noise"):
        build_config(MonoDepthConfig, {"noise": {"warp_cells": 0}}, where="prior")
    with pytest.raises(ConfigError, match="is not one of"):
        build_config(MonoDepthConfig, {"model": "midas"})


def test_factory_none_and_unavailable_models(tmp_path):
    assert make_mono_depth(MonoDepthConfig(model="none"), "indoor") is None
    with pytest.raises(MethodError, match="'auto' must be resolved by the method"):
        make_mono_depth(MonoDepthConfig(model="auto"), "indoor")
    with pytest.raises(MethodUnavailable, match="Metric3D cannot be built here"):
        make_mono_depth(MonoDepthConfig(model="metric3d"), "outdoor")
    with pytest.raises(RegistryError, match="did you mean"):
        from romeo_harness.methods.priors.mono import MONO_DEPTH_MODELS

        MONO_DEPTH_MODELS.get("dpt_hybird")


def test_missing_weights_say_where_to_put_them(tmp_path, monkeypatch):
    missing = tmp_path / "nowhere" / "dpt"
    with pytest.raises(MethodUnavailable) as info:
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(missing)), "indoor")
    message = str(info.value)
    assert str(missing) in message and "put the DPT-Hybrid weights" in message
    assert "dpt-hybrid-midas" in message and "weights=PATH" in message
    monkeypatch.setenv("HARNESS_WEIGHTS", str(tmp_path))
    with pytest.raises(MethodUnavailable, match=str(tmp_path / "dpt_hybrid_midas")):
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid"), "outdoor")
    with pytest.raises(MethodUnavailable, match="depth_anything_v2_metric_indoor_small"):
        make_mono_depth(MonoDepthConfig(model="depth_anything_v2"), "indoor")


def test_dpt_needs_an_environment(tmp_path):
    with pytest.raises(MethodError, match="environment must be one of indoor, outdoor"):
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(tmp_path)), "unknown")


# ----------------------------------------------------------------------------- learned loaders


@pytest.fixture(scope="module")
def transformers():
    return pytest.importorskip(
        "transformers", reason="transformers (pin 5.23.0) is not installed: no DPT/DA loaders"
    )


def _image(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    coarse = rng.integers(0, 255, (8, 10, 3)).astype(np.uint8)
    return cv2.resize(coarse, (80, 64), interpolation=cv2.INTER_LINEAR)


def _perturb(model, seed: int) -> None:
    """Random, non-degenerate weights (fresh initialisation leaves heads near constant)."""
    import torch

    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for param in model.parameters():
            param.add_(0.2 * torch.randn(param.shape, generator=generator))


@pytest.fixture(scope="module")
def tiny_dpt(transformers, tmp_path_factory):
    """A 0.1 M-parameter DPT-Hybrid (same classes as the real one) saved like the hub's."""
    import torch

    backbone = transformers.BitConfig(
        global_padding="same", layer_type="bottleneck", depths=[1, 1, 1],
        hidden_sizes=[16, 32, 64, 128], embedding_size=8, num_groups=4,
        out_features=["stage1", "stage2", "stage3"], embedding_dynamic_padding=True,
    )
    config = transformers.DPTConfig(
        is_hybrid=True, backbone_config=backbone, hidden_size=32, num_hidden_layers=2,
        num_attention_heads=2, intermediate_size=64, image_size=64, patch_size=16,
        backbone_out_indices=[0, 1, 0, 1], neck_hidden_sizes=[16, 32, 32, 32],
        reassemble_factors=[1, 1, 1, 0.5], backbone_featmap_shape=[1, 64, 4, 4],
        fusion_hidden_size=16,
    )
    model = transformers.DPTForDepthEstimation(config).eval()
    _perturb(model, 0)
    with torch.no_grad():  # disparities of a few hundred, where the conversion bends
        last = model.head.head[4]
        last.weight.mul_(20.0)
        last.bias.fill_(400.0)
    folder = tmp_path_factory.mktemp("dpt_tiny")
    model.save_pretrained(folder)
    return folder


def _dpt_reference(folder, image: np.ndarray) -> np.ndarray:
    """The documented preprocessing, written out: square bicubic resize, (x - 0.5) / 0.5."""
    import torch
    from transformers import DPTForDepthEstimation

    model = DPTForDepthEstimation.from_pretrained(str(folder), local_files_only=True).eval()
    size = model.config.image_size
    rgb = cv2.resize(image.astype(np.float32) / 255.0, (size, size), interpolation=cv2.INTER_CUBIC)
    pixels = torch.from_numpy(((rgb - 0.5) / 0.5).transpose(2, 0, 1)[None].copy())
    with torch.no_grad():
        disp = model(pixel_values=pixels).predicted_depth[0].numpy()
    disp = cv2.resize(disp, (image.shape[1], image.shape[0]), interpolation=cv2.INTER_LINEAR)
    return np.maximum(disp, 0.0)


@pytest.mark.parametrize("environment", ["indoor", "outdoor"])
def test_dpt_loader_applies_the_paper_conversion(tiny_dpt, environment):
    model = make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(tiny_dpt)), environment)
    assert model.name == "dpt_hybrid" and not model.is_oracle
    image = _image()
    depth = model.predict(image, 0)
    assert depth.shape == (64, 80) and depth.dtype == np.float32
    assert np.isfinite(depth).all() and (depth > 0).all()
    disp = _dpt_reference(tiny_dpt, image)
    assert disp.std() > 10.0  # the weights give a non-trivial disparity map
    scale, shift = DPT_CONVERSION[environment]
    np.testing.assert_allclose(depth, 1.0 / (scale * disp + shift), rtol=1e-4)
    assert depth.max() <= 1.0 / shift + 1e-3


def test_dpt_loads_single_files_and_refuses_foreign_layouts(tiny_dpt, tmp_path):
    import shutil

    import torch
    from safetensors.torch import save_file
    from transformers import DPTForDepthEstimation

    state = DPTForDepthEstimation.from_pretrained(str(tiny_dpt), local_files_only=True).state_dict()
    image = _image(1)
    expected = make_mono_depth(
        MonoDepthConfig(model="dpt_hybrid", weights=str(tiny_dpt)), "indoor").predict(image, 0)
    for name in ("weights.safetensors", "weights.pt"):
        folder = tmp_path / name.replace(".", "_")
        folder.mkdir()
        shutil.copy(tiny_dpt / "config.json", folder / "config.json")
        tensors = {k: v.contiguous() for k, v in state.items()}
        if name.endswith(".safetensors"):
            save_file(tensors, str(folder / name))
        else:
            torch.save({"state_dict": tensors}, folder / name)
        model = make_mono_depth(
            MonoDepthConfig(model="dpt_hybrid", weights=str(folder / name)), "indoor")
        np.testing.assert_allclose(model.predict(image, 0), expected, rtol=1e-5)

    midas = tmp_path / "dpt_hybrid-midas-501f0c75.pt"
    torch.save({"pretrained.model.cls_token": torch.zeros(1, 1, 8)}, midas)
    with pytest.raises(MethodError, match="original DPT-Hybrid release's layout"):
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(midas)), "indoor")
    bare = tmp_path / "bare" / "wrong.safetensors"
    bare.parent.mkdir()
    save_file({"head.head.4.bias": torch.zeros(1)}, str(bare))
    with pytest.raises(MethodError, match="do not fit the published DPT-Hybrid architecture"):
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(bare)), "indoor")
    incomplete = tmp_path / "incomplete"
    incomplete.mkdir()
    shutil.copy(tiny_dpt / "config.json", incomplete / "config.json")
    save_file({k: v.contiguous() for k, v in state.items() if k != "head.head.4.bias"},
              str(incomplete / "model.safetensors"))
    with pytest.raises(MethodError, match=r"1 missing \(e.g. \['head.head.4.bias'\]\)"):
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(incomplete)), "indoor")
    no_config = tmp_path / "empty_dir"
    no_config.mkdir()
    with pytest.raises(MethodError, match="needs config.json"):
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(no_config)), "indoor")


def test_dpt_published_architecture_builds(transformers):
    from romeo_harness.methods.priors.dpt import dpt_hybrid_config

    config = dpt_hybrid_config()
    assert config.is_hybrid and config.backbone_config.depths == [3, 4, 9]
    assert tuple(config.neck_hidden_sizes) == (256, 512, 768, 768)


def _tiny_depth_anything(transformers, kind: str, folder):
    backbone = transformers.Dinov2Config(
        hidden_size=32, num_hidden_layers=4, num_attention_heads=2, intermediate_size=64,
        image_size=56, patch_size=14, out_features=["stage1", "stage2", "stage3", "stage4"],
        reshape_hidden_states=False,
    )
    config = transformers.DepthAnythingConfig(
        backbone_config=backbone, reassemble_hidden_size=32, neck_hidden_sizes=[8, 16, 32, 32],
        fusion_hidden_size=16, head_hidden_size=8, depth_estimation_type=kind, max_depth=20,
    )
    model = transformers.DepthAnythingForDepthEstimation(config).eval()
    _perturb(model, 1)
    model.save_pretrained(folder)
    return folder


def test_depth_anything_loader_metric_output(transformers, tmp_path):
    import torch
    from transformers import DepthAnythingForDepthEstimation

    from romeo_harness.methods.priors.depth_anything import (
        IMAGENET_MEAN,
        IMAGENET_STD,
        network_size,
    )

    folder = _tiny_depth_anything(transformers, "metric", tmp_path / "da")
    model = make_mono_depth(
        MonoDepthConfig(model="depth_anything_v2", weights=str(folder), input_size=28), "indoor")
    image = _image(2)
    depth = model.predict(image, 0)
    assert depth.shape == (64, 80) and depth.dtype == np.float32
    assert np.isfinite(depth).all() and (depth > 0).all() and depth.max() <= 20.0

    h, w = network_size(64, 80, 28, 14)
    assert h % 14 == 0 and w % 14 == 0 and min(h, w) >= 28
    rgb = cv2.resize(image.astype(np.float32) / 255.0, (w, h), interpolation=cv2.INTER_CUBIC)
    normalised = (rgb - IMAGENET_MEAN) / IMAGENET_STD
    pixels = torch.from_numpy(normalised.transpose(2, 0, 1)[None].copy())
    reference = DepthAnythingForDepthEstimation.from_pretrained(str(folder), local_files_only=True)
    with torch.no_grad():
        raw = reference.eval()(pixel_values=pixels).predicted_depth[0].numpy()
    raw = cv2.resize(raw, (80, 64), interpolation=cv2.INTER_LINEAR)
    assert raw.std() > 1e-3
    np.testing.assert_allclose(depth, np.clip(raw, 0.05, 1000.0), rtol=1e-4)
    assert network_size(240, 320, 518) == (518, 686)


def test_depth_anything_refuses_relative_checkpoints(transformers, tmp_path):
    folder = _tiny_depth_anything(transformers, "relative", tmp_path / "da_rel")
    with pytest.raises(MethodError, match="no metric scale"):
        make_mono_depth(MonoDepthConfig(model="depth_anything_v2", weights=str(folder)), "indoor")


def test_dpt_non_finite_output_is_an_error(tiny_dpt, tmp_path):
    import torch
    from transformers import DPTForDepthEstimation

    broken = DPTForDepthEstimation.from_pretrained(str(tiny_dpt), local_files_only=True)
    with torch.no_grad():
        broken.head.head[4].bias.fill_(float("nan"))
    broken.save_pretrained(tmp_path / "broken")
    model = make_mono_depth(
        MonoDepthConfig(model="dpt_hybrid", weights=str(tmp_path / "broken")), "indoor")
    with pytest.raises(MethodError, match="non-finite depth"):
        model.predict(_image(), 0)


def test_learned_mono_priors_are_built_on_the_given_device(tiny_dpt, transformers, tmp_path):
    """``--device`` reaches the transformers models (``meta``: parameters without storage)."""
    folder = _tiny_depth_anything(transformers, "metric", tmp_path / "da")
    models = [
        make_mono_depth(MonoDepthConfig(model="dpt_hybrid", weights=str(tiny_dpt)), "indoor",
                        device="meta"),
        make_mono_depth(MonoDepthConfig(model="depth_anything_v2", weights=str(folder)), "indoor",
                        device="meta"),
    ]
    for model in models:
        assert model.device == "meta"
        assert {p.device.type for p in model.model.parameters()} == {"meta"}
