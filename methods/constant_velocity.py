"""Naive blind baseline: a constant camera twist that ignores the images entirely.

A floor for the tables and a harness test input: any VO method should beat it. It
uses no ground truth and no image, so it is causal and honest by construction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from romeo_harness.core.camera import Camera
from romeo_harness.core.geometry import se3_from_rt
from romeo_harness.core.sequence import Frame
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import Estimate, RunStatus, SequenceInfo, VOMethod


class ConstantVelocity(VOMethod):
    """Moves forward along the camera z axis at ``speed_mps`` while turning at
    ``yaw_rate_deg_s`` about the camera y axis (image-down, so this is a yaw for a
    forward-looking camera); the first frame is the world origin.

    The default includes a slow turn because a straight line leaves the rotation about
    it undetermined, and Umeyama alignment (hence ATE/RTE) then refuses to fit.
    """

    version = 1
    is_metric = True  # it claims its configured speed in metres per second
    needs_images = False

    @dataclass(frozen=True)
    class Config:
        speed_mps: float = 1.0
        yaw_rate_deg_s: float = 2.0

    def start(self, camera: Camera, info: SequenceInfo) -> None:
        self._stamps: list[float] = []

    def track(self, frame: Frame) -> None:
        self._stamps.append(frame.timestamp_s)

    def finish(self) -> Estimate:
        stamps = np.asarray(self._stamps, np.float64)
        dt = np.diff(stamps, prepend=stamps[:1])
        # Integrate the constant twist exactly per step: rotate, then move along the new z.
        step_rot = Rotation.from_rotvec(
            np.outer(dt * np.deg2rad(self.conf.yaw_rate_deg_s), [0.0, 1.0, 0.0])
        )
        rotations = np.empty((stamps.shape[0], 3, 3))
        positions = np.zeros((stamps.shape[0], 3))
        current = Rotation.identity()
        for i in range(stamps.shape[0]):
            current = current * step_rot[i]
            rotations[i] = current.as_matrix()
            if i:
                positions[i] = positions[i - 1] + rotations[i][:, 2] * self.conf.speed_mps * dt[i]
        return Estimate(
            trajectory=Trajectory(stamps, se3_from_rt(rotations, positions)),
            status=RunStatus(),
        )
