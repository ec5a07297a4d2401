"""KITTI odometry layout: dataset/sequences/<XX>/{image_2/NNNNNN.png, calib.txt, times.txt},
dataset/poses/<XX>.txt.

The images are rendered from camera 2 (colour, left), but the poses file holds camera 0,
as in KITTI: ``world_from_cam0 = world_from_cam2 @ cam2_from_cam0``, re-expressed so the
first pose is the identity. In calib.txt every P shares K (rectified) and
``Pi = K [I | t_i]``, i.e. ``cam_i_from_cam0 = [I | K^-1 Pi[:, 3]]``; P2's offset is KITTI's
(camera 2 ~6 cm left of camera 0), so an adapter that forgets the conversion is off by it.
Synthetic sequences are named 90, 91, ... (real KITTI uses 00-21).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from romeo_harness.core.formats import write_kitti
from romeo_harness.core.geometry import invert_se3
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.datasets.synthetic.layouts.base import (
    LayoutWriter,
    Video,
    write_frame_with_sidecar_depth,
    write_text,
)

# cam_i_from_cam0 translations (metres), from KITTI 00's P0..P3 (t = K^-1 P[:, 3]).
CAM_FROM_CAM0_M = {
    0: np.zeros(3),
    1: np.array([-0.5371657, 0.0, 0.0]),
    2: np.array([0.05994, -0.001131, 0.003780]),
    3: np.array([-0.4734, 0.002369, 0.004915]),
}
# Velodyne-to-cam0 extrinsic in KITTI's layout (a plausible value; no method uses it).
TR_VELO_TO_CAM0 = np.array([
    [0.0, -1.0, 0.0, -0.01],
    [0.0, 0.0, -1.0, -0.06],
    [1.0, 0.0, 0.0, -0.27],
])


def cam2_from_cam0() -> np.ndarray:
    out = np.eye(4)
    out[:3, 3] = CAM_FROM_CAM0_M[2]
    return out


def _row(values: np.ndarray) -> str:
    """KITTI's exponent notation with 17 digits, so K (= P[:, :3]) reads back bit for bit."""
    return " ".join(f"{v:.16e}" for v in np.ravel(values))


class KittiWriter(LayoutWriter):
    key = "kitti"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        if not (len(self.name) == 2 and self.name.isdigit()):
            raise ValueError(f"KITTI sequence names are two digits, got {self.name!r}")

    @property
    def unit_dir(self) -> Path:
        return self.root / "dataset" / "sequences" / self.name

    def image_stamps_ns(self, video, n_frames, fps, rng) -> np.ndarray:
        """Seconds from 0 with ~0.5 ms jitter, rounded to times.txt's 7 significant digits."""
        jitter = np.concatenate([[0.0], rng.uniform(-5e-4, 5e-4, n_frames - 1)])
        nominal = np.arange(n_frames) / fps + jitter
        printed = np.array([float(f"{t:.6e}") for t in nominal])
        stamps = np.round(printed * 1e9).astype(np.int64)
        if np.any(np.diff(stamps) <= 0):
            raise ValueError("KITTI stamps must increase")
        return stamps

    def write_frame(self, video, index, stamp_ns, image, depth_m, exposure_ms) -> None:
        write_frame_with_sidecar_depth(self.unit_dir / "image_2" / f"{index:06d}.png", image, depth_m)

    def _calib_text(self) -> str:
        k = self.camera.K
        lines = []
        for i in range(4):
            p = k @ np.column_stack([np.eye(3), CAM_FROM_CAM0_M[i]])
            lines.append(f"P{i}: {_row(p)}")
        lines.append(f"Tr: {_row(TR_VELO_TO_CAM0)}")
        return "\n".join(lines) + "\n"

    def finish(self, videos: list[Video]) -> None:
        (video,) = videos
        times_s = video.stamps_ns / 1e9
        write_text(self.unit_dir / "times.txt", "".join(f"{t:.6e}\n" for t in times_s))
        write_text(self.unit_dir / "calib.txt", self._calib_text())
        world_from_cam0 = video.world_from_cam(video.stamps_ns) @ cam2_from_cam0()
        first_from_cam0 = invert_se3(world_from_cam0[0])[None] @ world_from_cam0
        parsed_times = np.array([float(f"{t:.6e}") for t in times_s])
        poses_path = self.root / "dataset" / "poses" / f"{self.name}.txt"
        write_kitti(poses_path, Trajectory(parsed_times, first_from_cam0))
