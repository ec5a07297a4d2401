"""Builders of tiny, valid native layouts (generated data) for adapter tests.

Each returns the dataset root; tests then break one file to check the error it gives.
Images are small and the generated calibration matches their size.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from romeo_harness.core.formats import write_euroc, write_tum
from romeo_harness.core.geometry import se3_from_rt
from romeo_harness.core.trajectory import Trajectory

W, H = 32, 24


def write_png(path: Path, width: int = W, height: int = H, channels: int = 3, value: int = 0,
              dtype=np.uint8) -> np.ndarray:
    """Write an image with a gradient plus ``value``; returns the array as written (BGR)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    grad = (np.arange(width)[None, :] + np.arange(height)[:, None] + value) % 250
    image = grad.astype(dtype)
    if channels == 3:
        image = np.stack([image, image // 2, image // 3], axis=2)
    assert cv2.imwrite(str(path), image)
    return image


def walk(n: int, t0_s: float, dt_s: float) -> Trajectory:
    """A smooth test trajectory: 0.1 m steps along x, slow yaw."""
    rot = Rotation.from_euler("z", np.linspace(0, 0.3, n)[:, None]).as_matrix()
    pos = np.column_stack([0.1 * np.arange(n), np.zeros(n), np.zeros(n)])
    return Trajectory(t0_s + dt_s * np.arange(n), se3_from_rt(rot, pos))


def make_tum_like(root: Path, name: str, n: int = 4, calibration: str | None = "20 20 15.5 11.5",
                  gt_from: int = 0) -> Path:
    """TUM/ETH3D layout: rgb.txt, depth.txt, groundtruth.txt (from frame gt_from), images."""
    seq = root / name
    stamps = 100.0 + np.arange(n) / 30.0
    rgb, depth = ["# color images", "# x", "# timestamp filename"], ["# depth", "# x", "# t f"]
    for i, t in enumerate(stamps):
        write_png(seq / "rgb" / f"{t:.6f}.png", value=i)
        depth_png = (np.full((H, W), 5000 + 100 * i)).astype(np.uint16)
        (seq / "depth").mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(seq / "depth" / f"{t + 0.004:.6f}.png"), depth_png)
        rgb.append(f"{t:.6f} rgb/{t:.6f}.png")
        depth.append(f"{t + 0.004:.6f} depth/{t + 0.004:.6f}.png")
    (seq / "rgb.txt").write_text("\n".join(rgb) + "\n")
    (seq / "depth.txt").write_text("\n".join(depth) + "\n")
    write_tum(seq / "groundtruth.txt", walk(n - gt_from, stamps[gt_from], 1 / 30.0))
    if calibration is not None:
        (seq / "calibration.txt").write_text(calibration)
    return root


def make_euroc(root: Path, name: str = "V1_01_easy", n: int = 3) -> Path:
    cam = root / name / "mav0" / "cam0"
    ns = 1_403_715_273_262_142_976 + 50_000_000 * np.arange(n, dtype=np.int64)
    lines = ["#timestamp [ns],filename"]
    for i, stamp in enumerate(ns):
        write_png(cam / "data" / f"{stamp}.png", channels=1, value=i)
        lines.append(f"{stamp},{stamp}.png")
    (cam / "data.csv").write_text("\n".join(lines) + "\n")
    (cam / "sensor.yaml").write_text(
        "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n"
        "  data: [1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"
        f"rate_hz: 20\nresolution: [{W}, {H}]\ncamera_model: pinhole\n"
        "intrinsics: [20.0, 20.0, 15.5, 11.5]\ndistortion_model: radial-tangential\n"
        "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n"
    )
    gt = walk(4 * n, ns[0] * 1e-9 - 0.01, 0.0125)
    write_euroc(root / name / "mav0" / "state_groundtruth_estimate0" / "data.csv", gt)
    return root


def kitti_calib_text(fx: float = 20.0, cx: float = 15.5, cy: float = 11.5,
                     p2_t: tuple[float, float, float] = (1.2, 0.0, 0.0)) -> str:
    def row(name: str, t: tuple[float, float, float]) -> str:
        values = [fx, 0, cx, t[0], 0, fx, cy, t[1], 0, 0, 1, t[2]]
        return f"{name}: " + " ".join(f"{v:.12e}" for v in values)

    lines = [row("P0", (0, 0, 0)), row("P1", (-10.0, 0, 0)), row("P2", p2_t), row("P3", (-9.0, 0, 0)),
             "Tr: " + " ".join(["1", "0", "0", "0", "0", "1", "0", "0", "0", "0", "1", "0"])]
    return "\n".join(lines) + "\n"


def make_kitti(root: Path, name: str = "00", n: int = 4, poses: bool = True) -> Path:
    seq = root / "dataset" / "sequences" / name
    for i in range(n):
        write_png(seq / "image_2" / f"{i:06d}.png", value=i)
    (seq / "times.txt").write_text("".join(f"{0.1 * i:.6e}\n" for i in range(n)))
    (seq / "calib.txt").write_text(kitti_calib_text())
    if poses:
        traj = walk(n, 0.0, 0.1)
        (root / "dataset" / "poses").mkdir(parents=True, exist_ok=True)
        rows = traj.world_from_cam[:, :3, :].reshape(n, 12)
        np.savetxt(root / "dataset" / "poses" / f"{name}.txt", rows, fmt="%.9e")
    return root


def make_four_seasons(root: Path, name: str = "recording_2020-01-01_00-00-00", n: int = 6) -> Path:
    seq = root / name
    calib = root / "calibration"
    calib.mkdir(parents=True, exist_ok=True)
    (calib / "undistorted_calib_0.txt").write_text(
        f"Pinhole 20.0 20.0 15.5 11.5 0.0 0.0 0.0 0.0\n{W} {H}\ncrop\n{W} {H}\n"
    )
    ns = 1_602_074_877_357_449_216 + 33_000_000 * np.arange(n, dtype=np.int64)
    lines = []
    for i, stamp in enumerate(ns):
        write_png(seq / "undistorted_images" / "cam0" / f"{stamp}.png", channels=1, value=i)
        lines.append(f"{stamp} {stamp * 1e-9:.10f} 0.2457180023")
    (seq / "times.txt").write_text("\n".join(lines) + "\n")
    gnss = ["# timestamp_ns, tran_x, tran_y, tran_z, quat_x, quat_y, quat_z, quat_w, scale, fusion_quality, v3"]
    for i in range(0, n, 2):
        gnss.append(f"{ns[i]},{0.5 * i:.6f},0.000000,0.000000,0.000000,0.000000,0.000000,1.000000,2.000000,2")
    (seq / "GNSSPoses.txt").write_text("\n".join(gnss) + "\n")
    (seq / "Transformations.txt").write_text(
        "# transform_S_AS: translation vector, rotation quaternion\n0,0,0,0,0,0,1\n\n"
        "# TS_cam_imu: translation vector, rotation quaternion\n0,0,0,0,0,0,1\n\n"
        "# transform_w_gpsw: translation vector, rotation quaternion\n0,0,0,0,0,0,1\n\n"
        "# GNSS scale\n2.0\n"
    )
    return root


def make_cambridge(root: Path, scene: str = "ShopFacade", n: int = 4) -> Path:
    folder = root / scene
    lines = ["Visual Landmark Dataset V1", "ImageFile, Camera Position [X Y Z W P Q R]", ""]
    nvm = ["NVM_V3", "", str(n)]
    for i in range(1, n + 1):
        write_png(folder / "seq1" / f"frame{i:05d}.png", value=i)
        lines.append(f"seq1/frame{i:05d}.png {0.7 * i:.6f} 0.0 0.0 1.0 0.0 0.0 0.0")
        nvm.append(f"seq1/frame{i:05d}.jpg {20.0 + i} 1 0 0 0 {0.7 * i} 0 0 0 0")
    (folder / "dataset_train.txt").write_text("\n".join(lines[:3] + lines[3:5]) + "\n")
    (folder / "dataset_test.txt").write_text("\n".join(lines[:3] + lines[5:]) + "\n")
    (folder / "reconstruction.nvm").write_text("\n".join(nvm) + "\n")
    return root


class TinyLayout(NamedTuple):
    """How to write one dataset's tiny layout, and what it holds."""

    build: Callable[[Path], Path]  # a folder -> the dataset root written in it
    sequence: str  # the sequence it writes
    has_depth: bool  # whether the adapter finds GT depth in it


# Keyed by dataset registry key. The contract tests run over the registry and use the
# layout of each dataset that has one here (tests/datasets/test_contract.py).
LAYOUTS = {
    "tum_rgbd": TinyLayout(lambda root: make_tum_like(root, "rgbd_dataset_freiburg3_tiny"),
                           "rgbd_dataset_freiburg3_tiny", True),
    "eth3d": TinyLayout(lambda root: make_tum_like(root, "cables_1"), "cables_1", True),
    "euroc": TinyLayout(make_euroc, "V1_01_easy", False),
    "kitti": TinyLayout(make_kitti, "00", False),
    "four_seasons": TinyLayout(make_four_seasons, "recording_2020-01-01_00-00-00", False),
    "cambridge": TinyLayout(make_cambridge, "ShopFacade/seq1", False),
}
