"""EuRoC MAV layout: <seq>/mav0/{cam0/data/<ns>.png, cam0/data.csv, cam0/sensor.yaml,
state_groundtruth_estimate0/data.csv (17 columns, 200 Hz), ...}.

Ground truth is the *body* (IMU) frame, as in EuRoC: ``world_from_body = world_from_cam @
inv(T_BS)`` with EuRoC's own cam0 extrinsic (re-orthonormalised, printed to full
precision), so an adapter must apply ``world_from_cam = world_from_body @ T_BS``.
"""

from __future__ import annotations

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

EUROC_START_NS = 1_403_715_273_262_142_976  # V1_01_easy's first cam0 stamp
GT_RATE_HZ = 200.0
GT_MARGIN_S = 0.25

# EuRoC V1_01 cam0 sensor.yaml T_BS (body_from_cam), row-major.
EUROC_T_BS = np.array([
    [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975],
    [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768],
    [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949],
    [0.0, 0.0, 0.0, 1.0],
])

GT_HEADER = (
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
    "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
    "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
    "b_a_RS_S_z [m s^-2]"
)


def body_from_cam() -> np.ndarray:
    """EuRoC's T_BS with its rotation projected onto SO(3) (the file's 12 digits are not)."""
    u, _, vt = np.linalg.svd(EUROC_T_BS[:3, :3])
    out = EUROC_T_BS.copy()
    out[:3, :3] = u @ vt
    return out


def _yaml_matrix(matrix: np.ndarray) -> str:
    rows = [", ".join(fmt(v) for v in row) for row in matrix]
    return "  data: [" + ",\n         ".join(rows) + "]"


class EurocWriter(LayoutWriter):
    key = "euroc"

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._rows: list[str] = []
        self._rate_hz = 20.0

    @property
    def unit_dir(self) -> Path:
        return self.root / self.name

    @property
    def mav0(self) -> Path:
        return self.unit_dir / "mav0"

    def image_stamps_ns(self, video, n_frames, fps, rng) -> np.ndarray:
        self._rate_hz = fps
        start = EUROC_START_NS + int(rng.integers(0, 1000)) * 1_000_000_000
        return start + np.arange(n_frames, dtype=np.int64) * int(round(1e9 / fps))

    def write_frame(self, video, index, stamp_ns, image, depth_m, exposure_ms) -> None:
        write_frame_with_sidecar_depth(self.mav0 / "cam0" / "data" / f"{stamp_ns}.png", image, depth_m)
        self._rows.append(f"{stamp_ns},{stamp_ns}.png")

    def _sensor_yaml(self) -> str:
        cam = self.camera
        return "\n".join([
            "%YAML:1.0",
            "# General sensor definitions.",
            "sensor_type: camera",
            "comment: VI-Sensor cam0 (MT9M034)",
            "",
            "# Sensor extrinsics wrt. the body-frame.",
            "T_BS:",
            "  cols: 4",
            "  rows: 4",
            _yaml_matrix(body_from_cam()),
            "",
            "# Camera specific definitions.",
            f"rate_hz: {self._rate_hz:g}",
            f"resolution: [{cam.width}, {cam.height}]",
            "camera_model: pinhole",
            f"intrinsics: [{fmt(cam.fx)}, {fmt(cam.fy)}, {fmt(cam.cx)}, {fmt(cam.cy)}]"
            " #fu, fv, cu, cv",
            "distortion_model: radial-tangential",
            "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]",
            "",
        ])

    def _groundtruth_csv(self, video: Video, rng_seed: int) -> str:
        image_period = int(video.stamps_ns[1] - video.stamps_ns[0])
        step = image_period // max(round(image_period * GT_RATE_HZ / 1e9), 1)  # divides the period
        margin = int(GT_MARGIN_S * 1e9) // step * step
        first, last = int(video.stamps_ns[0]) - margin, int(video.stamps_ns[-1]) + margin
        stamps = np.arange(first, last + 1, step, dtype=np.int64)
        world_from_body = video.world_from_cam(stamps) @ np.linalg.inv(body_from_cam())
        position = world_from_body[:, :3, 3]
        quat_xyzw = quat_xyzw_from_matrix(world_from_body[:, :3, :3])
        velocity = np.gradient(position, step * 1e-9, axis=0)
        rng = np.random.default_rng(rng_seed)
        biases = np.concatenate([rng.normal(0, 0.002, 3), rng.normal(0, 0.05, 3)])  # gyro, accel
        lines = [GT_HEADER]
        for ns, p, q, v in zip(stamps, position, quat_xyzw, velocity):
            values = [*p, q[3], q[0], q[1], q[2], *v, *biases]
            lines.append(f"{ns}," + ",".join(f"{x:.12f}" for x in values))
        return "\n".join(lines) + "\n"

    def finish(self, videos: list[Video]) -> None:
        (video,) = videos
        index = "\n".join(["#timestamp [ns],filename", *self._rows]) + "\n"
        write_text(self.mav0 / "cam0" / "data.csv", index)
        write_text(self.mav0 / "cam0" / "sensor.yaml", self._sensor_yaml())
        write_text(self.mav0 / "body.yaml", "%YAML:1.0\ncomment: Asctec Firefly MAV\n")
        gt_dir = self.mav0 / "state_groundtruth_estimate0"
        bias_seed = int(video.stamps_ns[0] % 2**32)
        write_text(gt_dir / "data.csv", self._groundtruth_csv(video, bias_seed))
        write_text(gt_dir / "sensor.yaml", "\n".join([
            "%YAML:1.0",
            "# General sensor definitions.",
            "sensor_type: visual-inertial",
            "comment: Synthetic ground truth: exact body poses of the generator.",
            "",
            "# Sensor extrinsics wrt. the body-frame.",
            "T_BS:",
            "  cols: 4",
            "  rows: 4",
            _yaml_matrix(np.eye(4)),
            "",
        ]))
