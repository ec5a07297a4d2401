"""MVS priors: plane sweep recovers a known slanted plane from 3 posed views (with
exposure changes and a textureless patch); the ORACLE MVS; config and errors."""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.config import ConfigError, build_config
from romeo_harness.methods.base import MethodError, MethodUnavailable
from romeo_harness.methods.priors.mvs import MVSConfig, OracleMVSNoise, make_mvs

H, W = 240, 320
INTRINSICS = (260.0, 260.0, (W - 1) / 2, (H - 1) / 2)
OUT = (30, 40)  # the engine's 1/8 grid
INV_RANGE = (1 / 10.0, 1 / 0.5)
PLANE = (2.0, 0.3, -0.15)  # z = z0 + a x + b y in the reference camera (= world) frame
FLAT = (0.1, 0.6, -0.5, -0.1)  # x0, x1, y0, y1 of a constant-grey patch on the plane
TEXTURE_M = 3.0  # metres the photograph spans on the plane


def _texture() -> np.ndarray:
    import skimage.data

    grey = cv2.cvtColor(skimage.data.astronaut(), cv2.COLOR_RGB2GRAY).astype(np.float32) / 255
    return cv2.GaussianBlur(grey, (0, 0), 1.0)  # pre-filter: the views see it at ~1 px/texel


def _pose(rotvec_deg, centre_m) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_rotvec(np.deg2rad(rotvec_deg)).as_matrix()
    pose[:3, 3] = centre_m
    return pose


def _render(texture, world_from_cam, intrinsics, shape, gain=1.0, bias=0.0):
    """Exact ray-plane intersection: (image, z-depth, in-flat-patch mask)."""
    fx, fy, cx, cy = intrinsics
    v, u = np.mgrid[0 : shape[0], 0 : shape[1]].astype(np.float64)
    rays = np.stack([(u - cx) / fx, (v - cy) / fy, np.ones_like(u)], -1) @ world_from_cam[:3, :3].T
    z0, a, b = PLANE
    normal = np.array([-a, -b, 1.0])
    centre = world_from_cam[:3, 3]
    t = (z0 - normal @ centre) / (rays @ normal)  # rays have z = 1 in the camera: t is z-depth
    hit = centre + t[..., None] * rays
    tu = ((hit[..., 0] / TEXTURE_M + 0.5) * (texture.shape[1] - 1)).astype(np.float32)
    tv = ((hit[..., 1] / TEXTURE_M + 0.5) * (texture.shape[0] - 1)).astype(np.float32)
    image = cv2.remap(texture, tu, tv, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    flat = ((hit[..., 0] > FLAT[0]) & (hit[..., 0] < FLAT[1])
            & (hit[..., 1] > FLAT[2]) & (hit[..., 1] < FLAT[3]))
    image = np.where(flat, 0.5, image)
    return np.clip(gain * image + bias, 0, 1).astype(np.float32), t, flat


@dataclass(frozen=True)
class Views:
    images: list
    cam_from_world: list
    gt_full: np.ndarray  # (H, W) reference depth
    gt_cells: np.ndarray  # (30, 40) reference depth at the cell centres
    flat_cells: np.ndarray  # (30, 40) bool: cells entirely inside the textureless patch


@pytest.fixture(scope="module")
def views() -> Views:
    texture = _texture()
    world_from_cam = [_pose([0, 0, 0], [0, 0, 0]),  # reference: the newest keyframe
                      _pose([1, -3, 0.5], [0.12, 0.02, -0.05]),
                      _pose([-1, 2.5, 0], [-0.1, -0.04, 0.03])]
    exposure = [(1.0, 0.0), (1.2, 0.02), (0.85, -0.03)]  # auto-exposure between keyframes
    images = []
    for pose, (gain, bias) in zip(world_from_cam, exposure):
        images.append(_render(texture, pose, INTRINSICS, (H, W), gain, bias)[0])
    _, gt_full, flat_full = _render(texture, world_from_cam[0], INTRINSICS, (H, W))
    s = OUT[1] / W  # cell-centre intrinsics (pixel-centre convention, as Camera.resized)
    fx, fy, cx, cy = INTRINSICS
    cell_k = (fx * s, fy * s, (cx + 0.5) * s - 0.5, (cy + 0.5) * s - 0.5)
    _, gt_cells, _ = _render(texture, world_from_cam[0], cell_k, OUT)
    flat_area = cv2.resize(flat_full.astype(np.float32), OUT[::-1], interpolation=cv2.INTER_AREA)
    flat_cells = flat_area > 0.99
    assert flat_cells.sum() >= 12
    return Views(images, [np.linalg.inv(p) for p in world_from_cam], gt_full, gt_cells, flat_cells)


def _sweep(model, v: Views, **kwargs):
    return model.estimate(v.images[0], v.images[1:], v.cam_from_world[0], v.cam_from_world[1:],
                          INTRINSICS, INV_RANGE, OUT, **kwargs)


# ----------------------------------------------------------------------------- plane sweep


@pytest.mark.parametrize("aggregation", ["mean", "min"])
def test_plane_sweep_recovers_a_slanted_plane(views, aggregation):
    model = make_mvs(MVSConfig(aggregation=aggregation))
    depth, confidence = _sweep(model, views)
    assert depth.shape == OUT and confidence.shape == OUT
    assert depth.dtype == np.float32 and confidence.dtype == np.float32
    assert np.isfinite(depth).all() and (depth > 0).all()
    assert depth.min() >= 1 / INV_RANGE[1] - 1e-4 and depth.max() <= 1 / INV_RANGE[0] + 1e-4
    assert confidence.min() >= 0 and confidence.max() <= 1
    confident = confidence > 0.5
    assert confident.mean() > 0.4
    rel = np.abs(depth - views.gt_cells) / views.gt_cells
    assert np.median(rel[confident]) < 0.03
    assert np.percentile(rel[confident], 90) < 0.1


def test_plane_sweep_confidence_is_low_without_texture(views):
    _, confidence = _sweep(make_mvs(MVSConfig()), views)
    flat = views.flat_cells
    assert np.median(confidence[flat]) < 0.15
    assert np.median(confidence[~flat]) > 0.5
    # RoMeO drops the lowest 20 % of the confidence map: the textureless patch goes first
    threshold = np.percentile(confidence, 20)
    assert (confidence[flat] <= threshold).mean() > 0.8


def test_plane_sweep_is_fast_and_deterministic(views):
    model = make_mvs(MVSConfig(n_hypotheses=48))
    first = _sweep(model, views)
    cpu_s = []
    for _ in range(3):  # CPU time, not wall time: other jobs on the machine do not count
        start = time.process_time()
        again = _sweep(model, views)
        cpu_s.append(time.process_time() - start)
    np.testing.assert_array_equal(again[0], first[0])
    assert np.median(cpu_s) < 1.0  # 240x320, 3 views, 48 planes: about 0.15 s on one core


def test_plane_sweep_input_errors(views):
    model = make_mvs(MVSConfig())
    ref, srcs = views.images[0], views.images[1:]
    poses = views.cam_from_world
    with pytest.raises(MethodError, match="at least one source image"):
        model.estimate(ref, [], poses[0], [], INTRINSICS, INV_RANGE, OUT)
    with pytest.raises(MethodError, match="source images must have the reference's shape"):
        model.estimate(ref, [srcs[0][:100]], poses[0], poses[1:2], INTRINSICS, INV_RANGE, OUT)
    with pytest.raises(MethodError, match="2 source images but 1 source poses"):
        model.estimate(ref, srcs, poses[0], poses[1:2], INTRINSICS, INV_RANGE, OUT)
    with pytest.raises(MethodError, match="inv_depth_range"):
        model.estimate(ref, srcs, poses[0], poses[1:], INTRINSICS, (0.5, 0.1), OUT)
    with pytest.raises(MethodError, match="intrinsics"):
        model.estimate(ref, srcs, poses[0], poses[1:], (0.0, 1.0, 2.0, 3.0), INV_RANGE, OUT)
    with pytest.raises(MethodError, match="out_shape"):
        model.estimate(ref, srcs, poses[0], poses[1:], INTRINSICS, INV_RANGE, (0, 40))
    with pytest.raises(MethodError, match="ref_image must be an"):
        model.estimate(np.zeros((4, 4, 3)), srcs, poses[0], poses[1:], INTRINSICS, INV_RANGE, OUT)


# ----------------------------------------------------------------------------- ORACLE MVS


def test_oracle_mvs_without_noise_is_the_cell_mean(views):
    exact = OracleMVSNoise(pixel_sigma=0.0, outlier_fraction=0.0)
    model = make_mvs(MVSConfig(model="oracle", oracle=exact))
    assert model.is_oracle and "ORACLE" in type(model).__doc__
    depth, confidence = _sweep(model, views, frame_index=3, gt_depth_m=views.gt_full)
    np.testing.assert_allclose(depth, views.gt_cells, rtol=1e-3)  # plane: 1/z is affine
    assert ((confidence >= 0.6) & (confidence <= 1.0)).all()


def test_oracle_mvs_noise_confidence_and_determinism(views):
    model = make_mvs(MVSConfig(model="oracle", seed=2))
    depth, confidence = _sweep(model, views, frame_index=7, gt_depth_m=views.gt_full)
    rel = np.abs(depth - views.gt_cells) / views.gt_cells
    confident = confidence > 0.5
    assert np.median(rel[confident]) < 0.03
    assert (rel > 0.2).mean() > 0.03  # outliers exist ...
    assert np.median(confidence[rel > 0.2]) < 0.5  # ... and mostly look unreliable
    again = _sweep(model, views, frame_index=7, gt_depth_m=views.gt_full)
    np.testing.assert_array_equal(again[0], depth)
    other = _sweep(model, views, frame_index=8, gt_depth_m=views.gt_full)
    assert not np.array_equal(other[0], depth)


def test_oracle_mvs_unknown_and_out_of_range_cells(views):
    gt = views.gt_full.copy()
    gt[:, : W // 2] = 0.0  # no GT on the left half (sky)
    model = make_mvs(MVSConfig(model="oracle", oracle=OracleMVSNoise(outlier_fraction=0.0)))
    depth, confidence = _sweep(model, views, gt_depth_m=gt)
    assert (confidence[:, : OUT[1] // 2] == 0).all()
    assert np.isfinite(depth).all() and (depth > 0).all()
    narrow = (1 / 1.5, 1 / 0.5)  # the plane (1.4 - 2.9 m) partly beyond 1.5 m
    depth, confidence = model.estimate(views.images[0], views.images[1:], views.cam_from_world[0],
                                       views.cam_from_world[1:], INTRINSICS, narrow, OUT,
                                       gt_depth_m=views.gt_full)
    beyond = views.gt_cells > 1.55
    assert beyond.any() and (confidence[beyond] == 0).all()
    assert depth.max() <= 1.5 + 1e-4


def test_oracle_mvs_without_gt_is_a_clear_error(views):
    with pytest.raises(MethodError, match=r"ORACLE MVS.*frame 5.*ground-truth depth"):
        _sweep(make_mvs(MVSConfig(model="oracle")), views, frame_index=5)


# ----------------------------------------------------------------------------- config, factory


def test_mvs_factory_and_config():
    assert make_mvs(MVSConfig(model="none")) is None
    with pytest.raises(MethodUnavailable, match="MaGNet cannot be built here"):
        make_mvs(MVSConfig(model="magnet"), "indoor")
    conf = build_config(MVSConfig, {"n_hypotheses": 32, "oracle": {"outlier_fraction": 0.2}})
    assert conf.n_hypotheses == 32 and conf.oracle.outlier_fraction == 0.2
    with pytest.raises(ConfigError, match="mvs: .*window_px must be odd"):
        build_config(MVSConfig, {"window_px": 4}, where="mvs")
    with pytest.raises(ConfigError, match="is not one of"):
        build_config(MVSConfig, {"model": "colmap"})
    with pytest.raises(MethodError, match="outlier_fraction must be in"):
        OracleMVSNoise(outlier_fraction=1.5)


def test_non_finite_images_are_refused(views):
    broken = views.images[1].copy()
    broken[3, 4] = np.nan
    with pytest.raises(MethodError, match="images must be finite"):
        make_mvs(MVSConfig()).estimate(views.images[0], [broken], views.cam_from_world[0],
                                       views.cam_from_world[1:2], INTRINSICS, INV_RANGE, OUT)
