"""Example method plugin: assumes the camera never moves (a sanity floor for tables).

It is the worked example of README.md ("Add a method plugin"); tests/methods/test_example_plugin.py
runs exactly this file through the runner, so the example cannot rot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.sequence import Frame
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import Estimate, RunStatus, SequenceInfo, VOMethod


class StaticCamera(VOMethod):
    """Every pose is the identity; frames with too little contrast count as lost."""

    version = 1  # bump when a change alters the trajectories it produces

    @dataclass(frozen=True)
    class Config:  # the defaults; a YAML key not listed here is an error
        min_contrast: float = 1.0  # grey-level std below which a frame is "lost"

    def start(self, camera: Camera, info: SequenceInfo) -> None:
        self.stamps: list[float] = []  # reset ALL state: one instance may see many sequences
        self.contrast: list[float] = []

    def track(self, frame: Frame) -> None:
        self.stamps.append(frame.timestamp_s)  # causal: only this frame is available
        self.contrast.append(float(frame.image.std()))

    def finish(self) -> Estimate:
        n = len(self.stamps)
        valid = np.array(self.contrast) >= self.conf.min_contrast
        trajectory = Trajectory(np.array(self.stamps), np.tile(np.eye(4), (n, 1, 1)), valid)
        lost = np.flatnonzero(~valid)
        status = RunStatus.lost(int(lost[0]), "no contrast") if lost.size else RunStatus()
        return Estimate(trajectory, status, diagnostics={"contrast": np.array(self.contrast)})
