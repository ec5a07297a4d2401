"""The method plugin contract: a streaming, causal VO method and the Estimate it returns.

The runner owns the frame loop: it calls ``start`` once, ``track`` for each frame in
order, then ``finish``, and it measures time and memory itself. Because frames arrive
one at a time, a method cannot look at future images (fair for *odometry*).
"""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np

from romeo_harness.core.camera import Camera
from romeo_harness.core.errors import HarnessError
from romeo_harness.core.sequence import Frame
from romeo_harness.core.trajectory import Trajectory

State = Literal["ok", "lost", "failed", "timeout"]
STATES: tuple[str, ...] = ("ok", "lost", "failed", "timeout")


class MethodError(HarnessError):
    """A method plugin is malformed or returned an estimate that breaks the contract."""


class MethodUnavailable(MethodError):
    """Raised by a plugin's ``__init__`` when what it needs is absent here (weights, a
    GPU, an external program). The contract test skips such a method with the message."""


@dataclass(frozen=True)
class RunStatus:
    """How a run ended. ``lost``: tracking lost from ``lost_at_frame`` (0-based) on."""

    state: State = "ok"
    lost_at_frame: int | None = None
    message: str = ""

    def __post_init__(self) -> None:
        if self.state not in STATES:
            raise MethodError(f"status must be one of {STATES}, got {self.state!r}")

    @staticmethod
    def lost(frame: int, message: str = "") -> "RunStatus":
        return RunStatus("lost", int(frame), message)

    @staticmethod
    def failed(message: str) -> "RunStatus":
        return RunStatus("failed", None, message)

    def to_dict(self) -> dict[str, Any]:
        return {"state": self.state, "lost_at_frame": self.lost_at_frame, "message": self.message}

    @staticmethod
    def from_dict(data: Mapping[str, Any]) -> "RunStatus":
        return RunStatus(
            data.get("state", "ok"), data.get("lost_at_frame"), str(data.get("message", ""))
        )


@dataclass(frozen=True)
class SequenceInfo:
    """What a method may know about a sequence before its first frame.

    ``gt`` is set only for methods that declare ``uses_ground_truth`` (oracle
    baselines); every other method gets None. ``frame_paths`` are the source image
    files, for wrappers of external programs (``external`` with ``images: link``);
    a streaming method must not read ahead through them.
    """

    dataset: str
    name: str
    n_frames: int
    environment: str = "unknown"
    trial: int = 0
    work_dir: Path | None = None  # scratch folder owned by this run
    frame_paths: tuple[Path, ...] = ()
    gt: Trajectory | None = None


@dataclass(frozen=True)
class Estimate:
    """A method's output for one sequence.

    Attributes:
        trajectory: one pose per frame, at the frame timestamps; ``valid`` False where
            tracking was lost. None only when the run failed before producing poses.
        status: ok, lost (at frame k) or failed (with message).
        keyframe_depths: frame index -> (H, W) float32 depth in metres (optional).
        points_m: (P, 3) float world points (optional).
        diagnostics: name -> array, e.g. per-iteration residuals (optional).
        logs: name -> text kept with the result (e.g. an external program's stderr).
    """

    trajectory: Trajectory | None
    status: RunStatus = field(default_factory=RunStatus)
    keyframe_depths: Mapping[int, np.ndarray] | None = None
    points_m: np.ndarray | None = None
    diagnostics: Mapping[str, np.ndarray] = field(default_factory=dict)
    logs: Mapping[str, str] = field(default_factory=dict)


# What an ORACLE input reads from the ground truth. A record names each one its run used,
# and every table marks such a row: it bounds what a method can do, it is no model's result.
ORACLE_INPUTS: tuple[str, ...] = (
    "gt_poses",  # the output poses are ground truth plus noise (gt_noisy)
    "gt_depth_prior",  # the monocular depth prior is ground-truth depth plus noise
    "gt_flow",  # the correspondences come from ground-truth depth and poses
    "gt_mvs",  # the multi-view depth prior is ground-truth depth plus noise
)


@dataclass(frozen=True)
class DepthPrior:
    """The monocular depth prior a run used: the configured model, and whether ground
    truth stood in for it (configured as the ORACLE, or its fallback when the model's
    weights were absent)."""

    name: str
    oracle: bool = False
    fell_back: bool = False  # the configured model could not run: the ORACLE replaced it


@dataclass(frozen=True)
class MethodFacts:
    """What a method declares about its inputs, stored in every record it writes, so a
    table knows which rows used ground truth without reading a log or importing methods."""

    uses_ground_truth_poses: bool = False
    oracle: tuple[str, ...] = ()  # names from ORACLE_INPUTS, in that order
    sensor: str = "mono"
    depth_prior: DepthPrior | None = None

    def __post_init__(self) -> None:
        unknown = [name for name in self.oracle if name not in ORACLE_INPUTS]
        if unknown:
            raise MethodError(f"unknown ORACLE input(s) {unknown}; expected some of {ORACLE_INPUTS}")
        if self.uses_ground_truth_poses != ("gt_poses" in self.oracle):
            raise MethodError("uses_ground_truth_poses must be True exactly when oracle holds "
                              f"'gt_poses'; got {self.uses_ground_truth_poses} with {self.oracle}")
        object.__setattr__(self, "oracle", tuple(n for n in ORACLE_INPUTS if n in self.oracle))


def oracle_facts(gt_poses: bool = False, depth_prior: DepthPrior | None = None,
                 gt_flow: bool = False, gt_mvs: bool = False, sensor: str = "mono") -> MethodFacts:
    """MethodFacts from which inputs were ground truth (the ORACLE names follow)."""
    used = {"gt_poses": gt_poses, "gt_depth_prior": depth_prior is not None and depth_prior.oracle,
            "gt_flow": gt_flow, "gt_mvs": gt_mvs}
    return MethodFacts(uses_ground_truth_poses=gt_poses, sensor=sensor, depth_prior=depth_prior,
                       oracle=tuple(name for name, on in used.items() if on))


class VOMethod(ABC):
    """Monocular VO fed one frame at a time (DPVO/DROID ``__call__`` + ``terminate``).

    Subclasses define a frozen dataclass ``Config`` (its defaults are the method's
    defaults; unknown config keys are errors) and the three hooks below. They never
    time themselves and never print.
    """

    Config: ClassVar[type]
    version: ClassVar[int] = 1  # bump when a change alters the trajectories it produces
    is_metric: ClassVar[bool] = False  # claims metric scale (RoMeO: True)
    uses_ground_truth: ClassVar[bool] = False  # oracle baseline: receives SequenceInfo.gt
    needs_images: ClassVar[bool] = True  # False: frames carry an empty (0, 0, 3) image
    sensor: ClassVar[str] = "mono"  # the camera input it reads (a record's ``sensor``)

    def __init__(self, conf: Any, device: str = "cpu") -> None:
        self.conf = conf
        self.device = device

    @classmethod
    def class_facts(cls) -> MethodFacts:
        """What the class alone declares: a method that ``uses_ground_truth`` builds its
        poses from it. Records written without an instance (the worker died) carry this."""
        return oracle_facts(gt_poses=bool(cls.uses_ground_truth), sensor=cls.sensor)

    def declared_facts(self) -> MethodFacts:
        """What this run's record says about its inputs, asked once the run is over.

        The safe default marks a method that receives ground truth (``uses_ground_truth``,
        also when set per instance) as using ground-truth poses. A plugin whose ground
        truth feeds something else, or whose inputs depend on its config (an ORACLE flow or
        prior), overrides this and must not fail when the run stopped early.
        """
        return oracle_facts(gt_poses=bool(self.uses_ground_truth), sensor=self.sensor)

    @abstractmethod
    def start(self, camera: Camera, info: SequenceInfo) -> None:
        """A new sequence begins: reset all state."""

    @abstractmethod
    def track(self, frame: Frame) -> None:
        """Process one frame; sees only frames with index <= frame.index."""

    @abstractmethod
    def finish(self) -> Estimate:
        """End of sequence: return the estimate (one pose per tracked frame)."""


def hold_invalid(stamps_s: np.ndarray, world_from_cam: np.ndarray, valid: np.ndarray) -> Trajectory:
    """A trajectory where invalid frames repeat the last valid pose (identity before any).

    Args:
        stamps_s: (N,) frame timestamps; world_from_cam: (N, 4, 4); valid: (N,) bool.
    """
    poses = np.array(world_from_cam, dtype=np.float64, copy=True)
    last = np.eye(4)
    for i in range(poses.shape[0]):
        if valid[i]:
            last = poses[i]
        else:
            poses[i] = last
    return Trajectory(np.asarray(stamps_s, np.float64), poses, np.asarray(valid, bool))


def poses_at_frames(source: Trajectory, stamps_s: np.ndarray, max_dt_s: float) -> Trajectory:
    """Map poses produced elsewhere (a file) onto the frame timestamps.

    Each frame takes the source pose nearest in time if it is within ``max_dt_s`` (and
    valid); other frames are marked invalid. The returned trajectory carries the frame
    timestamps, so it has exactly one pose per frame.
    """
    stamps_s = np.asarray(stamps_s, np.float64)
    src_t = source.timestamps_s
    right = np.clip(np.searchsorted(src_t, stamps_s), 0, len(src_t) - 1)
    left = np.clip(right - 1, 0, len(src_t) - 1)
    pick = np.where(np.abs(src_t[left] - stamps_s) <= np.abs(src_t[right] - stamps_s), left, right)
    valid = (np.abs(src_t[pick] - stamps_s) <= max_dt_s) & source.valid[pick]
    return hold_invalid(stamps_s, source.world_from_cam[pick], valid)


def read_status_file(path: Path) -> RunStatus | None:
    """``{"status": "ok"|"lost"|"failed", "lost_at_frame": k, "message": "..."}``, if present.

    Raises:
        MethodError: the file exists but is not such an object.
    """
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
        state, frame = data.get("status", "ok"), data.get("lost_at_frame")
        return RunStatus(state, frame, str(data.get("message", "")))
    except (ValueError, AttributeError, TypeError, MethodError) as exc:
        raise MethodError(f"{path}: not a valid status file ({exc})") from None


def coverage_status(traj: Trajectory, source: Trajectory, path: Path, max_dt_s: float) -> RunStatus:
    """Status of poses read from ``path``: failed if none matched a frame; lost at the
    first frame after the file's last pose when it stops early; ok otherwise."""
    matched = np.flatnonzero(traj.valid)
    if matched.size == 0:
        return RunStatus.failed(f"{path}: no pose within {max_dt_s} s of any frame")
    if matched[-1] < len(traj) - 1:
        return RunStatus.lost(
            int(matched[-1]) + 1,
            f"{path} ends at t={source.timestamps_s[-1]:.6f} s, before the last frame",
        )
    return RunStatus()
