"""DROID network: published checkpoint layout, correlation lookup, the learned flow model."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import torch

from romeo_harness.methods.vo.droid_net import (
    CheckpointError,
    CorrPyramid,
    GradientClip,
    WeightsNotFound,
    build_random,
    convex_upsample,
    load_weights,
    read_manifest,
)
from romeo_harness.methods.vo.flow import FlowModel, pool_to_grid
from romeo_harness.methods.vo.learned_flow import (
    LearnedFlow,
    LearnedFlowConfig,
    _to_full_resolution,
    pool_coordinates,
)


def _published_checkpoint(path: Path, drop: str | None = None,
                          reshape: tuple[str, tuple[int, ...]] | None = None) -> Path:
    """Random tensors with exactly the manifest's names/shapes, saved as DataParallel does."""
    gen = torch.Generator().manual_seed(0)
    state = {}
    for name, shape in read_manifest().items():
        if name == drop:
            continue
        if reshape is not None and name == reshape[0]:
            shape = reshape[1]
        state["module." + name] = torch.randn(shape, generator=gen, dtype=torch.float32) * 0.01
    torch.save(state, path)
    return path


def test_model_state_dict_equals_the_manifest():
    state = build_random().state_dict()
    manifest = read_manifest()
    assert list(state) == list(manifest)
    assert {k: tuple(v.shape) for k, v in state.items()} == manifest
    assert sum(int(np.prod(s)) for s in manifest.values()) == 4_004_871


def test_generated_published_checkpoint_loads_strict(tmp_path):
    path = _published_checkpoint(tmp_path / "droid.pth")
    raw = torch.load(path, weights_only=True)
    assert all(k.startswith("module.") for k in raw)
    model = build_random(seed=1)
    load_weights(model, path)
    loaded = model.state_dict()
    for key, value in raw.items():
        torch.testing.assert_close(loaded[key.removeprefix("module.")], value, rtol=0, atol=0)
    flow = LearnedFlow(LearnedFlowConfig(weights=str(path)))
    assert flow.trained and flow.weights_source == str(path)


def test_heads_in_the_public_architecture_shape_are_padded(tmp_path):
    """The public loader slices the heads to 2 outputs; such a file loads too."""
    path = tmp_path / "sliced.pth"
    state = torch.load(_published_checkpoint(tmp_path / "droid.pth"), weights_only=True)
    for head in ("weight", "delta"):
        for p in ("weight", "bias"):
            key = f"module.update.{head}.2.{p}"
            state[key] = state[key][:2]
    torch.save(state, path)
    model = build_random()
    load_weights(model, path)
    head = model.update.delta[2].weight
    torch.testing.assert_close(head[:2], state["module.update.delta.2.weight"])
    assert float(model.update.delta[2].weight[2].detach().abs().max()) == 0.0


def test_missing_key_is_named(tmp_path):
    path = _published_checkpoint(tmp_path / "droid.pth", drop="update.gru.convq_glo.bias")
    with pytest.raises(CheckpointError, match=r"missing key\(s\) update\.gru\.convq_glo\.bias"):
        load_weights(build_random(), path)


def test_misshaped_key_is_named_with_both_shapes(tmp_path):
    bad = ("cnet.conv2.weight", (128, 128, 1, 1))
    path = _published_checkpoint(tmp_path / "droid.pth", reshape=bad)
    expected = r"'cnet\.conv2\.weight' has shape \(128, 128, 1, 1\).*\(256, 128, 1, 1\)"
    with pytest.raises(CheckpointError, match=expected):
        load_weights(build_random(), path)


def test_missing_weights_file_says_where_to_put_it(tmp_path):
    where = tmp_path / "weights" / "droid.pth"
    with pytest.raises(WeightsNotFound, match=f"not found at {where}: put the published"):
        LearnedFlow(LearnedFlowConfig(weights=str(where)))


def _published_lookup(volume: np.ndarray, coords: np.ndarray, r: int) -> np.ndarray:
    """The published CUDA kernel's definition, written out: for each query pixel, bilinear
    weights of the (2r+2)^2 integer neighbours scattered into the (2r+1)^2 window, x-major."""
    n, h1, w1, h2, w2 = volume.shape
    k = 2 * r + 1
    out = np.zeros((n, k, k, h1, w1))
    for b in range(n):
        for y in range(h1):
            for x in range(w1):
                x0, y0 = coords[b, 0, y, x], coords[b, 1, y, x]
                dx, dy = x0 - np.floor(x0), y0 - np.floor(y0)
                for i in range(k + 1):
                    for j in range(k + 1):
                        x1, y1 = int(np.floor(x0)) - r + i, int(np.floor(y0)) - r + j
                        if not (0 <= x1 < w2 and 0 <= y1 < h2):
                            continue
                        s = volume[b, y, x, y1, x1]
                        if i > 0 and j > 0:
                            out[b, i - 1, j - 1, y, x] += s * dx * dy
                        if i > 0 and j < k:
                            out[b, i - 1, j, y, x] += s * dx * (1 - dy)
                        if i < k and j > 0:
                            out[b, i, j - 1, y, x] += s * (1 - dx) * dy
                        if i < k and j < k:
                            out[b, i, j, y, x] += s * (1 - dx) * (1 - dy)
    return out.reshape(n, k * k, h1, w1)


def test_correlation_lookup_matches_the_published_kernel():
    gen = torch.Generator().manual_seed(3)
    e, c, h, w = 2, 8, 5, 6
    fi = torch.randn(e, c, h, w, generator=gen, dtype=torch.float32)
    fj = torch.randn(e, c, h, w, generator=gen, dtype=torch.float32)
    span = torch.tensor([w + 2.0, h + 2.0], dtype=torch.float32)  # reaches past the borders
    coords = torch.rand(e, h, w, 2, generator=gen, dtype=torch.float32) * span - 1.0
    pyramid = CorrPyramid(fi, fj, levels=2, radius=2)
    got = pyramid.lookup(coords).numpy()
    assert got.shape == (e, 2 * 25, h, w)
    for level, volume in enumerate(pyramid.pyramid):
        vol = volume.reshape(e, h, w, volume.shape[-2], volume.shape[-1]).double().numpy()
        scaled = (coords / 2**level).permute(0, 3, 1, 2).double().numpy()
        expected = _published_lookup(vol, scaled, 2)
        np.testing.assert_allclose(got[:, level * 25:(level + 1) * 25], expected, atol=1e-5)
    dense = torch.einsum("ecp,ecq->epq", fi.reshape(e, c, -1), fj.reshape(e, c, -1)) / 16.0
    torch.testing.assert_close(pyramid.pyramid[0].reshape(e, h * w, h * w), dense)
    assert pyramid.pyramid[1].shape[-2:] == (2, 3)  # floor sizes, as the published model


def test_correlation_pyramid_of_tiny_maps_keeps_one_pixel_levels():
    fmap = torch.ones(1, 4, 6, 8, dtype=torch.float32)
    pyramid = CorrPyramid(fmap, fmap)
    assert [tuple(v.shape[-2:]) for v in pyramid.pyramid] == [(6, 8), (3, 4), (1, 2), (1, 1)]
    features = pyramid.lookup(torch.zeros(1, 6, 8, 2, dtype=torch.float32))
    assert features.shape == (1, 196, 6, 8) and torch.isfinite(features).all()


def test_gradient_clip_zeroes_large_and_nan_gradients():
    x = torch.zeros(3, dtype=torch.float32, requires_grad=True)
    GradientClip()(x).backward(torch.tensor([2.0**-8, 0.5, float("nan")], dtype=torch.float32))
    assert x.grad.tolist() == [2.0**-8, 0.0, 0.0]


def test_aggregation_and_convex_upsampling():
    model = build_random()
    gen = torch.Generator().manual_seed(0)
    net = torch.randn(3, 128, 4, 5, generator=gen, dtype=torch.float32)
    eta, upmask = model.update.agg(net, torch.tensor([2, 0, 2]))
    assert eta.shape == (2, 4, 5) and upmask.shape == (2, 576, 4, 5) and (eta >= 0).all()
    up = convex_upsample(torch.full((2, 1, 4, 5), 0.7, dtype=torch.float32), upmask.detach())
    assert up.shape == (2, 1, 32, 40)
    # Convex weights: a constant stays constant away from the zero-padded border.
    torch.testing.assert_close(up[:, :, 8:-8, 8:-8], torch.full_like(up[:, :, 8:-8, 8:-8], 0.7))


def test_full_resolution_prediction_pools_back_to_the_grid_result():
    rng = np.random.default_rng(0)
    v, u = np.mgrid[0:43, 0:50].astype(np.float32)  # not multiples of 8: a remainder band
    induced = np.stack([u * 1.02 + 1.5, v + 0.3 * np.sin(u / 7)], -1).astype(np.float32)
    delta = rng.normal(size=(5, 6, 2))
    conf = rng.uniform(0.1, 1.0, size=(5, 6)).astype(np.float32)
    pred = _to_full_resolution(induced, delta, conf, 8)
    target, pooled_conf = pool_to_grid(pred, 8)
    expected = pool_coordinates(induced.astype(np.float64)) + delta
    np.testing.assert_allclose(target, expected, atol=1e-4)
    np.testing.assert_allclose(pooled_conf, conf, atol=1e-6)
    assert (pred.confidence[40:] == 0).all() and (pred.confidence[:, 48:] == 0).all()


def _pair(height: int = 240, width: int = 320):
    rng = np.random.default_rng(0)
    import cv2

    base = cv2.GaussianBlur(rng.random((height, width + 8)).astype(np.float32), (5, 5), 1.0)
    image_i, image_j = base[:, :width], base[:, 4:width + 4]  # j: content moved 4 px left
    v, u = np.mgrid[0:height, 0:width].astype(np.float32)
    induced = np.stack([u - 3.0, v], -1)
    return image_i, image_j, induced


def test_predict_on_a_240x320_pair_is_finite_and_shaped():
    flow = LearnedFlow(LearnedFlowConfig(iterations=2))
    assert isinstance(flow, FlowModel)
    assert not flow.trained and flow.weights_source == "random"
    image_i, image_j, induced = _pair()
    flow.predict(image_i, image_j, induced, (0, 1))  # encodes both frames
    start = time.process_time()
    pred = flow.predict(image_i, image_j, induced, (0, 1))
    print(f"\nlearned flow predict 240x320, cached encoders, 2 GRU steps: "
          f"{time.process_time() - start:.3f} s CPU, {torch.get_num_threads()} threads")
    assert pred.target_px.shape == (240, 320, 2) and pred.target_px.dtype == np.float32
    assert pred.confidence.shape == (240, 320) and pred.confidence.dtype == np.float32
    assert np.isfinite(pred.target_px).all() and np.isfinite(pred.confidence).all()
    assert pred.confidence.min() >= 0.0 and pred.confidence.max() <= 1.0
    target, _ = pool_to_grid(pred)
    assert target.shape == (30, 40, 2)


def test_encoder_outputs_are_cached_per_frame_and_bounded(monkeypatch):
    flow = LearnedFlow(LearnedFlowConfig(frame_cache=3, edge_cache=2))
    calls = []
    encode = flow.net.encode
    monkeypatch.setattr(flow.net, "encode", lambda images: calls.append(1) or encode(images))
    image_i, image_j, induced = _pair(48, 64)
    first = flow.predict(image_i, image_j, induced, (0, 1))
    again = flow.predict(image_i, image_j, induced, (0, 1))
    assert len(calls) == 2  # frames 0 and 1 once each
    assert not np.array_equal(first.target_px, again.target_px)  # the edge's GRU state moved on
    flow.predict(image_j, image_i, induced, (1, 0))
    assert len(calls) == 2
    flow.predict(image_i[::-1].copy(), image_j, induced, (0, 1))  # another image under index 0
    assert len(calls) == 3
    for k in range(2, 6):
        flow.predict(image_i, image_j, induced, (k, 1))
    assert len(flow._frames) == 3 and len(flow._edges) == 2
    flow.reset()
    assert not flow._frames and not flow._edges
