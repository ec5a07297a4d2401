"""4Seasons layout: <root>/calibration/undistorted_calib_0.txt and
<root>/recording_<date>/{undistorted_images/cam0/<ns>.png, times.txt, GNSSPoses.txt,
Transformations.txt}.

Ground truth (GNSSPoses.txt) is world_from_cam0 at keyframes only, in a SLAM world frame
that is *not metric*: positions are ``metric / scale``. ``scale`` is written, as in the
real files, in GNSSPoses.txt's ``scale`` column and as the last entry ``# GNSS scale`` of
Transformations.txt (transform_S_AS is the identity here), so metres are recovered by
``p_m = scale * p_file``; rotations are unscaled. Real scales are ~0.96; the synthetic
ones are far from 1 so that a forgotten conversion shows in metric ATE.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np

from romeo_harness.core.geometry import quat_xyzw_from_matrix
from romeo_harness.datasets.synthetic.layouts.base import (
    LayoutWriter,
    Video,
    fmt,
    write_frame_with_sidecar_depth,
    write_text,
)

GNSS_HEADER = ("# timestamp_ns, tran_x, tran_y, tran_z, quat_x, quat_y, quat_z, quat_w, scale, "
               "fusion_quality, v3")
# TS_cam_imu and transform_e_gpsw of recording_2020-10-07_14-47-51 (not used for metres).
TS_CAM_IMU = "0.175412,0.003689,-0.058106,-0.007202,0.708623,-0.705546,-0.002350"
TRANSFORM_E_GPSW = "4172528.917122,858048.306559,4731850.199771,0.225439,0.276516,0.724053,0.590308"
IDENTITY = "0.000000,0.000000,0.000000,0.000000,0.000000,0.000000,1.000000"


def recording_start_ns(name: str) -> int:
    """Unix ns of 'recording_YYYY-MM-DD_HH-MM-SS' (UTC)."""
    stamp = dt.datetime.strptime(name, "recording_%Y-%m-%d_%H-%M-%S")
    stamp = stamp.replace(tzinfo=dt.timezone.utc)
    return int(stamp.timestamp()) * 10**9


class FourSeasonsWriter(LayoutWriter):
    key = "four_seasons"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.scale = float(self.options.get("gnss_scale", 1.0))
        if round(self.scale, 6) != self.scale or self.scale <= 0:
            raise ValueError(f"gnss_scale must be positive with <= 6 decimals, got {self.scale}")
        recording_start_ns(self.name)  # validates the name
        self._times: list[str] = []
        self._keyframe_every = (1, 4)

    def allowed_options(self) -> tuple[str, ...]:
        return ("gnss_scale",)

    @property
    def unit_dir(self) -> Path:
        return self.root / self.name

    def image_stamps_ns(self, video, n_frames, fps, rng) -> np.ndarray:
        start = recording_start_ns(self.name) + int(rng.integers(0, 10**9))
        stamps = start + np.arange(n_frames, dtype=np.int64) * int(round(1e9 / fps))
        steps = rng.integers(self._keyframe_every[0], self._keyframe_every[1], size=n_frames)
        keyframes = np.cumsum(np.concatenate([[0], steps]))
        self._keyframes = keyframes[keyframes < n_frames]
        return stamps

    def write_frame(self, video, index, stamp_ns, image, depth_m, exposure_ms) -> None:
        if image.ndim != 2:
            raise ValueError("4Seasons images are grey")
        write_frame_with_sidecar_depth(self.unit_dir / "undistorted_images" / "cam0" / f"{stamp_ns}.png", image, depth_m)
        seconds = f"{stamp_ns // 10**9}.{stamp_ns % 10**9:09d}0"  # 10 decimals, as the real file
        self._times.append(f"{stamp_ns} {seconds} {exposure_ms:.10f}")

    def _calibration(self) -> str:
        cam = self.camera
        size = f"{cam.width} {cam.height}"
        pinhole = " ".join(fmt(v) for v in (cam.fx, cam.fy, cam.cx, cam.cy))
        return f"Pinhole {pinhole} 0.0 0.0 0.0 0.0\n{size}\ncrop\n{size}\n"

    def _transformations(self) -> str:
        blocks = [("transform_S_AS", IDENTITY), ("TS_cam_imu", TS_CAM_IMU),
                  ("transform_w_gpsw", IDENTITY), ("transform_gps_imu", IDENTITY),
                  ("transform_e_gpsw", TRANSFORM_E_GPSW)]
        text = "".join(f"# {name}: translation vector, rotation quaternion\n{value}\n\n"
                       for name, value in blocks)
        return text + f"# GNSS scale\n{self.scale:.6f}\n\n"

    def finish(self, videos: list[Video]) -> None:
        (video,) = videos
        write_text(self.unit_dir / "times.txt", "\n".join(self._times) + "\n")
        stamps = video.stamps_ns[self._keyframes]
        poses = video.world_from_cam(stamps)
        position_slam = poses[:, :3, 3] / self.scale
        quat = quat_xyzw_from_matrix(poses[:, :3, :3])
        rows = [GNSS_HEADER]
        for ns, p, q in zip(stamps, position_slam, quat):
            rows.append(f"{ns}," + ",".join(f"{v:.12f}" for v in (*p, *q)) + f",{self.scale:.6f},2")
        write_text(self.unit_dir / "GNSSPoses.txt", "\n".join(rows) + "\n")
        write_text(self.unit_dir / "Transformations.txt", self._transformations())
        write_text(self.root / "calibration" / "undistorted_calib_0.txt", self._calibration())
