"""A scripted test method: sleeps, raises, loses track, hangs or dies on request."""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.sequence import Frame
from romeo_harness.methods.base import Estimate, RunStatus, SequenceInfo, VOMethod, hold_invalid
from tests.helpers_sequences import smooth_gt

SCRIPTED = "tests.runner.fault_methods:Scripted"


class Scripted(VOMethod):
    """Returns the tiny sequences' known GT (regenerated, no GT access) after optional
    per-frame sleeps; misbehaves at the configured frame."""

    @dataclass(frozen=True)
    class Config:
        sleep_s: float = 0.0  # per frame
        raise_at_frame: int | None = None
        lose_at_frame: int | None = None
        exit_at_frame: int | None = None  # os._exit: the worker process dies
        block_alarm: bool = False  # ignore SIGALRM: only a kill stops a hang
        hang_at_frame: int | None = None
        nan_at_frame: int | None = None  # return a NaN pose there (a diverged method)

    def start(self, camera: Camera, info: SequenceInfo) -> None:
        if self.conf.block_alarm:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
        self._stamps: list[float] = []

    def track(self, frame: Frame) -> None:
        i = frame.index
        if self.conf.raise_at_frame == i:
            raise RuntimeError(f"scripted failure at frame {i}")
        if self.conf.exit_at_frame == i:
            os._exit(3)
        if self.conf.hang_at_frame == i:
            time.sleep(3600)
        if self.conf.sleep_s:
            time.sleep(self.conf.sleep_s)
        self._stamps.append(frame.timestamp_s)

    def finish(self) -> Estimate:
        stamps = np.asarray(self._stamps)
        poses = smooth_gt(len(stamps)).world_from_cam.copy()
        if self.conf.nan_at_frame is not None:
            poses[self.conf.nan_at_frame, :3, 3] = np.nan
        valid = np.ones(len(stamps), bool)
        status = RunStatus()
        if self.conf.lose_at_frame is not None:
            valid[self.conf.lose_at_frame :] = False
            status = RunStatus.lost(self.conf.lose_at_frame, "scripted loss")
        return Estimate(hold_invalid(stamps, poses, valid), status)
