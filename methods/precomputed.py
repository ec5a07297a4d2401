"""Trajectories computed elsewhere (a GPU cluster, another lab's release), read from disk.

Layout (the ``path`` template, relative to ``root``; placeholders ``{dataset}``,
``{sequence}``, ``{trial}``)::

    <root>/<dataset>/<sequence>/trajectory.txt   # TUM by default: t tx ty tz qx qy qz qw
    <root>/<dataset>/<sequence>/status.json      # optional, see below

``status.json`` (optional): ``{"status": "ok" | "lost" | "failed", "lost_at_frame": k,
"message": "..."}``. Without it, a file that stops before the last frame means tracking
was lost at the first frame after its last pose.

``root`` may name environment variables (``${DATA_ROOT}/estimates``), as dataset roots do,
so one config serves every machine. ``sensor`` says what the method that made the file
read ("mono", "stereo", "rgbd"): records carry it, so a table can tell a published RGB-D
result from a monocular one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.config import ConfigError, expand_env_path
from romeo_harness.core.errors import HarnessError
from romeo_harness.core.formats import read_kitti, read_trajectory
from romeo_harness.core.sequence import Frame
from romeo_harness.methods.base import (
    Estimate,
    MethodFacts,
    RunStatus,
    SequenceInfo,
    VOMethod,
    coverage_status,
    oracle_facts,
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
        sensor: Literal["mono", "stereo", "rgbd"] = "mono"  # what the producing method read

    def start(self, camera: Camera, info: SequenceInfo) -> None:
        self._info = info
        self._stamps: list[float] = []

    def track(self, frame: Frame) -> None:
        self._stamps.append(frame.timestamp_s)

    def declared_facts(self) -> MethodFacts:
        return oracle_facts(sensor=self.conf.sensor)

    def trajectory_path(self) -> Path:
        """``root`` (environment variables expanded) / ``path`` (placeholders filled).

        Raises:
            ConfigError: ``root`` uses an environment variable that is not set.
        """
        rel = self.conf.path.format(
            dataset=self._info.dataset, sequence=self._info.name, trial=self._info.trial
        )
        return expand_env_path(self.conf.root, "precomputed root", "DATA_ROOT=/path/to/estimates") / rel

    def finish(self) -> Estimate:
        stamps = np.asarray(self._stamps, np.float64)
        try:
            path = self.trajectory_path()
        except ConfigError as exc:
            return Estimate(None, RunStatus.failed(str(exc)))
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
