"""Trajectories computed elsewhere (a GPU cluster, another lab's release), read from disk.

Layout (the ``path`` template, relative to ``root``; placeholders ``{dataset}``,
``{sequence}``, ``{trial}``)::

    <root>/<dataset>/<sequence>/trajectory.txt   # TUM by default: t tx ty tz qx qy qz qw
    <root>/<dataset>/<sequence>/status.json      # optional, see below

``status.json`` (optional): ``{"status": "ok" | "lost" | "failed", "lost_at_frame": k,
"message": "..."}``. Without it, a file that stops before the last frame means tracking
was lost at the first frame after its last pose.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import HarnessError
from romeo_harness.core.formats import read_kitti, read_trajectory
from romeo_harness.core.sequence import Frame
from romeo_harness.methods.base import (
    Estimate,
    RunStatus,
    SequenceInfo,
    VOMethod,
    coverage_status,
    poses_at_frames,
    read_status_file,
)


class Precomputed(VOMethod):
    """Reads ``<root>/<path>`` and maps its poses onto the frame timestamps.

    Frames without a file pose within ``max_dt_s`` are marked invalid. KITTI files have
    no timestamps: row i is frame i. A missing or unreadable file gives a failed result
    naming the path (never an exception).
    """

    version = 1
    needs_images = False

    @dataclass(frozen=True)
    class Config:
        root: Path = Path("outputs/precomputed")
        path: str = "{dataset}/{sequence}/trajectory.txt"
        format: Literal["tum", "kitti", "euroc"] = "tum"
        max_dt_s: float = 0.01
        status_file: str = "status.json"  # beside the trajectory file

    def start(self, camera: Camera, info: SequenceInfo) -> None:
        self._info = info
        self._stamps: list[float] = []

    def track(self, frame: Frame) -> None:
        self._stamps.append(frame.timestamp_s)

    def trajectory_path(self) -> Path:
        rel = self.conf.path.format(
            dataset=self._info.dataset, sequence=self._info.name, trial=self._info.trial
        )
        return self.conf.root / rel

    def finish(self) -> Estimate:
        path = self.trajectory_path()
        stamps = np.asarray(self._stamps, np.float64)
        if not path.is_file():
            return Estimate(None, RunStatus.failed(f"no precomputed trajectory at {path}"))
        try:
            if self.conf.format == "kitti":
                source = read_kitti(path, times=stamps)
            else:
                source = read_trajectory(path, self.conf.format)
            status = read_status_file(path.parent / self.conf.status_file)
        except HarnessError as exc:
            return Estimate(None, RunStatus.failed(str(exc)))
        traj = poses_at_frames(source, stamps, self.conf.max_dt_s)
        if status is None:
            status = coverage_status(traj, source, path, self.conf.max_dt_s)
        return Estimate(traj, status)
