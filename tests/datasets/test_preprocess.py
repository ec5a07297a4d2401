"""Undistort/resize/crop: straight lines come out straight and K follows the pixels."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from romeo_harness.core.camera import Camera
from romeo_harness.core.config import ConfigError
from romeo_harness.datasets.preprocess import Preprocess
from romeo_harness.datasets.tum_rgbd import TUM_CAMERAS

FR1 = Camera.from_params(640, 480, *TUM_CAMERAS["fr1"][0], dist=np.array(TUM_CAMERAS["fr1"][1]))
LINE_X = 60.0  # a vertical line near the left border, where fr1's distortion is strong


def distorted_line_image(camera: Camera) -> np.ndarray:
    """The image a distorted camera sees of the pinhole line x = LINE_X (rendered per pixel)."""
    u, v = np.meshgrid(np.arange(camera.width, dtype=np.float64), np.arange(camera.height))
    pixels = np.stack([u.ravel(), v.ravel()], axis=1)[:, None, :]
    ideal = cv2.undistortPoints(pixels, camera.K, camera.dist, P=camera.K)[:, 0, :]
    tent = np.clip(1.0 - np.abs(ideal[:, 0] - LINE_X) / 2.0, 0.0, 1.0)  # anti-aliased, 4 px
    return np.round(tent.reshape(camera.height, camera.width) * 255).astype(np.uint8)


def line_columns(image: np.ndarray, rows: slice) -> np.ndarray:
    """Per row, the intensity-weighted column of the line."""
    band = image[rows].astype(np.float64)
    cols = np.arange(image.shape[1])
    return (band * cols).sum(axis=1) / band.sum(axis=1)


def test_undistortion_straightens_lines():
    raw = distorted_line_image(FR1)
    prep = Preprocess(FR1)
    out = prep.image(raw)
    rows = slice(20, 460)
    raw_cols, out_cols = line_columns(raw, rows), line_columns(out, rows)
    assert np.ptp(raw_cols) > 3.0  # the distorted line bows by 3 px
    assert np.ptp(out_cols) < 0.3 and abs(out_cols.mean() - LINE_X) < 0.1
    assert prep.camera.dist is None
    np.testing.assert_array_equal(prep.camera.K, FR1.K)  # new K = original K by default


def test_remap_matches_cv2_undistort():
    rng = np.random.default_rng(0)
    image = rng.integers(0, 255, size=(480, 640, 3), dtype=np.uint8)
    expected = cv2.undistort(image, FR1.K, FR1.dist)
    got = Preprocess(FR1).image(image)
    assert np.abs(got.astype(int) - expected.astype(int)).mean() < 1.0


def test_new_intrinsics_option():
    class Options:
        undistort, new_intrinsics, resize, crop = True, (400.0, 400.0, 320.0, 240.0), None, (0, 0, 0, 0)

    prep = Preprocess.from_options(FR1, Options())
    np.testing.assert_array_equal(prep.camera.K, [[400, 0, 320], [0, 400, 240], [0, 0, 1]])


def test_resize_and_crop_move_the_principal_point_with_the_pixels():
    """A bright dot at the principal point stays at the principal point."""
    camera = Camera.from_params(640, 480, 500.0, 500.0, 300.0, 200.0)
    image = np.zeros((480, 640), np.uint8)
    image[198:203, 298:303] = 255
    prep = Preprocess(camera, resize_wh=(352, 256), crop_ltrb=(16, 8, 16, 8))
    out = prep.image(image)
    assert out.shape == (240, 320) and (prep.camera.width, prep.camera.height) == (320, 240)
    ys, xs = np.nonzero(out > 0)
    weights = out[ys, xs].astype(float)
    centre = np.array([np.average(xs, weights=weights), np.average(ys, weights=weights)])
    np.testing.assert_allclose(centre, [prep.camera.cx, prep.camera.cy], atol=0.15)
    assert prep.camera.fx == pytest.approx(500 * 352 / 640)
    assert prep.camera.fy == pytest.approx(500 * 256 / 480)


def test_depth_uses_nearest_neighbour():
    depth = np.zeros((480, 640), np.float32)
    depth[:, 320:] = 2.0  # a depth edge: no 1.0 m "ghost" may appear
    out = Preprocess(FR1, resize_wh=(352, 256)).depth(depth)
    assert out.dtype == np.float32 and set(np.unique(out)) <= {0.0, 2.0}


def test_resized_depth_keeps_the_image_pixel_centres():
    """Each resized depth pixel is the source pixel nearest to its centre's position,
    (u + 0.5) * 640 / 352 - 0.5, the convention the image's own resize follows."""
    pinhole = Camera.from_params(640, 480, *TUM_CAMERAS["fr3"][0])  # no undistortion
    columns = np.tile(np.arange(1, 641, dtype=np.float32), (480, 1))  # depth = column + 1
    out = Preprocess(pinhole, resize_wh=(352, 256)).depth(columns)
    centres = (np.arange(352) + 0.5) * 640 / 352 - 0.5
    assert np.abs(out[100] - 1 - centres).max() <= 0.5 + 1e-6  # INTER_NEAREST: up to 1.4 off
    image = Preprocess(pinhole, resize_wh=(352, 256)).image(np.tile(np.arange(640, dtype=np.float32), (480, 1)))
    np.testing.assert_allclose(image[100][1:-1], centres[1:-1], atol=1e-3)  # the image: the same centres


def test_crop_larger_than_image_is_an_error():
    with pytest.raises(ConfigError, match="leaves no pixels"):
        Preprocess(FR1, crop_ltrb=(320, 0, 320, 0)).camera
