"""ORACLE baseline: ground truth plus seeded drift and noise (for tests, never a result).

It reads the ground-truth trajectory, so its numbers say nothing about any VO method;
it exists to exercise the runner, the metrics and the reports with a known error level.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from romeo_harness.core.association import interpolate_poses
from romeo_harness.core.camera import Camera
from romeo_harness.core.geometry import relative_se3, se3_from_rt
from romeo_harness.core.sequence import Frame
from romeo_harness.methods.base import (
    Estimate,
    MethodError,
    RunStatus,
    SequenceInfo,
    VOMethod,
    hold_invalid,
)


def _random_se3(rng: np.random.Generator, sigma_m: float, sigma_deg: float) -> np.ndarray:
    rot = Rotation.from_rotvec(rng.normal(size=3) * np.deg2rad(sigma_deg)).as_matrix()
    return se3_from_rt(rot[None], (rng.normal(size=3) * sigma_m)[None])[0]


def _reorthonormalised(pose: np.ndarray) -> np.ndarray:
    """Project the rotation block back onto SO(3): long products drift from orthonormal."""
    out = pose.copy()
    out[:3, :3] = Rotation.from_matrix(pose[:3, :3]).as_matrix()
    return out


class GtNoisy(VOMethod):
    """ORACLE (uses ground truth): GT with random-walk drift, per-pose noise and a scale.

    Clean pose C_0 = G_0 and C_i = C_{i-1} (G_{i-1}^-1 G_i) E_i: the GT relative motion
    times a random drift step E_i, a random walk in the camera frame (error grows along
    the path, like VO drift). The output is C_i W_i with white per-pose noise W_i, then
    positions scaled by ``scale`` about the first one (``scale != 1`` mimics a monocular
    scale error). G is GT interpolated at the frame time; frames outside the GT time
    range are marked invalid. The noise stream is seeded by ``(seed, trial)``.
    """

    version = 1
    is_metric = True
    uses_ground_truth = True
    needs_images = False

    @dataclass(frozen=True)
    class Config:
        drift_sigma_m: float = 0.002  # per-frame random-walk step, translation
        drift_sigma_deg: float = 0.05  # per-frame random-walk step, rotation
        pose_sigma_m: float = 0.002  # white noise on each pose, translation
        pose_sigma_deg: float = 0.05  # white noise on each pose, rotation
        scale: float = 1.0  # multiply positions (about the first pose)
        seed: int = 0

    def start(self, camera: Camera, info: SequenceInfo) -> None:
        if info.gt is None:
            raise MethodError(f"gt_noisy needs ground truth; {info.dataset}/{info.name} has none")
        self._gt = info.gt
        self._rng = np.random.default_rng([self.conf.seed, info.trial])
        self._clean = np.eye(4)
        self._prev_gt: np.ndarray | None = None
        self._stamps: list[float] = []
        self._poses: list[np.ndarray] = []
        self._valid: list[bool] = []

    def track(self, frame: Frame) -> None:
        t = frame.timestamp_s
        inside = self._gt.timestamps_s[0] <= t <= self._gt.timestamps_s[-1]
        gt = interpolate_poses(self._gt, np.array([t])).world_from_cam[0]
        if self._prev_gt is None:
            self._clean = gt
        else:
            # Random walk on the relative motion, in the camera frame, as VO drifts.
            step = _random_se3(self._rng, self.conf.drift_sigma_m, self.conf.drift_sigma_deg)
            self._clean = _reorthonormalised(self._clean @ relative_se3(self._prev_gt, gt) @ step)
        self._prev_gt = gt
        noise = _random_se3(self._rng, self.conf.pose_sigma_m, self.conf.pose_sigma_deg)
        self._stamps.append(t)
        self._poses.append(self._clean @ noise)
        self._valid.append(bool(inside))

    def finish(self) -> Estimate:
        poses = np.array(self._poses).reshape(-1, 4, 4)
        if poses.shape[0]:
            origin = poses[0, :3, 3].copy()
            poses[:, :3, 3] = origin + self.conf.scale * (poses[:, :3, 3] - origin)
        traj = hold_invalid(np.array(self._stamps), poses, np.array(self._valid, bool))
        return Estimate(traj, RunStatus())
