"""DROID-VO: the dense VO engine with constant depth initialisation and no priors.

This is the paper's "no depth prior" row: DROID-SLAM's front end (keyframe window,
6 flow steps x 2 Gauss-Newton iterations per new keyframe, pose-only BA for the other
frames) with a pluggable flow model. Without a prior its scale is arbitrary, so its ATE
(SE(3)-aligned) is dominated by scale while its RTE (Sim(3)) measures the shape.

Flow models: ``dis`` (classical, OpenCV DIS refining the induced flow), ``oracle``
(ground-truth correspondences plus noise: an ORACLE that reads GT depth and poses; a run
with it says so in its metadata and is never a result about a flow model) and ``learned``
(the DROID update operator, methods/vo/learned_flow.py; with random weights its results
say they are NOT DROID's).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from romeo_harness.core.association import interpolate_poses
from romeo_harness.core.camera import Camera
from romeo_harness.core.sequence import Frame
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import (
    Estimate,
    MethodError,
    MethodUnavailable,
    RunStatus,
    SequenceInfo,
    VOMethod,
)
from romeo_harness.methods.vo.droid_net import WeightsNotFound
from romeo_harness.methods.vo.engine import EngineConfig, VOEngine
from romeo_harness.methods.vo.flow import (
    DisFlow,
    DisFlowConfig,
    FlowModel,
    OracleFlow,
    OracleFlowConfig,
)
from romeo_harness.methods.vo.global_ba import GlobalBAConfig, global_bundle_adjust
from romeo_harness.methods.vo.learned_flow import LearnedFlow, LearnedFlowConfig


@dataclass(frozen=True)
class FlowConfig:
    model: str = "dis"  # dis | oracle (ORACLE: ground truth + noise) | learned (DROID network)
    dis: DisFlowConfig = field(default_factory=lambda: DisFlowConfig(preset="fast"))
    oracle: OracleFlowConfig = field(default_factory=OracleFlowConfig)
    learned: LearnedFlowConfig = field(default_factory=LearnedFlowConfig)


class GroundTruthCorrespondences:
    """ORACLE: where frame i's pixels land in frame j, from GT depth of i and GT poses.

    A pixel is visible when it projects in front of camera j, inside the image, and (when
    frame j's depth is known) not behind the surface j sees there (occlusion, 5 %).
    """

    def __init__(self, camera: Camera, gt: Trajectory, stamps_s: dict[int, float],
                 depth_m: dict[int, np.ndarray], height: int, width: int) -> None:
        self.camera, self.gt, self.stamps_s, self.depth_m = camera, gt, stamps_s, depth_m
        self.height, self.width = height, width
        v, u = np.mgrid[0:height, 0:width].astype(np.float64)
        self._rays = np.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, np.ones_like(u)], -1)

    def __call__(self, i: int, j: int) -> tuple[np.ndarray, np.ndarray]:
        depth_i = self.depth_m[i][: self.height, : self.width].astype(np.float64)
        stamps = np.array([self.stamps_s[i], self.stamps_s[j]])
        order = np.argsort(stamps)  # edges run both ways in time; interpolation wants order
        poses = interpolate_poses(self.gt, stamps[order]).world_from_cam[np.argsort(order)]
        cam_j_from_cam_i = np.linalg.inv(poses[1]) @ poses[0]
        points = self._rays * depth_i[..., None]
        in_j = points @ cam_j_from_cam_i[:3, :3].T + cam_j_from_cam_i[:3, 3]
        z = in_j[..., 2]
        z_safe = np.where(z > 1e-6, z, 1.0)
        u = self.camera.fx * in_j[..., 0] / z_safe + self.camera.cx
        v = self.camera.fy * in_j[..., 1] / z_safe + self.camera.cy
        visible = (depth_i > 0) & (z > 1e-6) & (u >= 0) & (u <= self.width - 1) & (v >= 0) & (v <= self.height - 1)
        depth_j = self.depth_m.get(j)
        if depth_j is not None:
            ui = np.clip(np.round(u).astype(int), 0, self.width - 1)
            vi = np.clip(np.round(v).astype(int), 0, self.height - 1)
            seen = depth_j[vi, ui]
            visible &= (seen <= 0) | (z <= seen * 1.05)
        return np.stack([u, v], -1).astype(np.float32), visible


def make_flow(conf: FlowConfig, camera: Camera, info: SequenceInfo, stamps_s: dict[int, float],
              depth_m: dict[int, np.ndarray], grid_factor: int) -> FlowModel:
    """The configured flow model; the oracle reads GT through the (live) ``stamps_s`` and
    ``depth_m`` dicts the method fills frame by frame."""
    if conf.model == "oracle":
        if info.gt is None:
            raise MethodError(f"the oracle flow needs ground truth; {info.dataset}/{info.name} has none")
        h, w = (camera.height // grid_factor) * grid_factor, (camera.width // grid_factor) * grid_factor
        truth = GroundTruthCorrespondences(camera, info.gt, stamps_s, depth_m, h, w)
        return OracleFlow(truth, conf.oracle)
    if conf.model == "dis":
        return DisFlow(conf.dis)
    if conf.model == "learned":
        try:
            return LearnedFlow(conf.learned)
        except WeightsNotFound as exc:
            raise MethodUnavailable(str(exc)) from None
    raise MethodError(f"flow.model must be 'dis', 'oracle' or 'learned', got {conf.model!r}")


def flow_diagnostics(flow: FlowModel) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """What a result must say about its flow model (ORACLE, random learned weights)."""
    diagnostics: dict[str, np.ndarray] = {}
    logs: dict[str, str] = {}
    if flow.is_oracle:
        diagnostics["oracle_flow"] = np.array([1])
    if isinstance(flow, LearnedFlow):
        diagnostics["learned_flow_trained"] = np.array([int(flow.trained)])
        logs["learned_flow"] = (f"weights: {flow.weights_source}\n" if flow.trained else
                                "RANDOM weights: these numbers are NOT DROID's (set flow.learned.weights)\n")
    return diagnostics, logs


def with_keyframe_archive(conf):
    """The method config with the engine archiving keyframes when a global BA needs them."""
    if conf.global_ba.enabled and not conf.engine.keep_keyframes:
        return dataclasses.replace(conf, engine=dataclasses.replace(conf.engine, keep_keyframes=True))
    return conf


def remember_for_oracle(engine: VOEngine, stamps_s: dict[int, float], depth_m: dict[int, np.ndarray],
                        frame_index: int, stamp_s: float, depth: np.ndarray | None) -> None:
    """Give the oracle flow this frame's GT, and keep GT only for frames the engine can
    still reference (bounded memory)."""
    if depth is None:
        raise MethodError(f"the oracle flow needs GT depth; frame {frame_index} has none")
    stamps_s[frame_index] = stamp_s
    depth_m[frame_index] = depth
    oldest = engine.window[0].frame_index if engine.window else 0
    for index in [k for k in depth_m if k < oldest]:
        del depth_m[index]


def engine_estimate(engine: VOEngine, frame_stamps_s: list[float], global_ba: GlobalBAConfig,
                    diagnostics: dict[str, np.ndarray] | None = None,
                    logs: dict[str, str] | None = None) -> Estimate:
    """The Estimate of a finished engine run (after the global BA, if enabled): every
    frame's pose, status, keyframe depths, per-keyframe residual flow per round (NaN-padded)
    and what the flow model must say about itself."""
    counts = global_bundle_adjust(engine, global_ba) if global_ba.enabled else {}
    poses, valid = engine.trajectory()
    traj = Trajectory(np.asarray(frame_stamps_s), poses, valid)
    status = RunStatus() if engine.lost_at is None else RunStatus.lost(engine.lost_at, engine.lost_reason)
    history = engine.residual_flow_px
    rounds = max((len(h) for h in history), default=0)
    residual = np.full((len(history), rounds), np.nan)
    for k, h in enumerate(history):
        residual[k, : len(h)] = h
    flow_diag, flow_logs = flow_diagnostics(engine.flow)
    all_diagnostics = {"residual_flow_px": residual, **flow_diag,
                       **{f"global_ba_{k}": np.array([v]) for k, v in counts.items()},
                       **(diagnostics or {})}
    return Estimate(traj, status, keyframe_depths=engine.keyframe_depths(),
                    diagnostics=all_diagnostics, logs={**flow_logs, **(logs or {})})


class DroidVO(VOMethod):
    """The engine with constant initial depth and no depth prior (DROID-VO)."""

    version = 1
    is_metric = False

    @dataclass(frozen=True)
    class Config:
        flow: FlowConfig = field(default_factory=FlowConfig)
        engine: EngineConfig = field(default_factory=EngineConfig)
        global_ba: GlobalBAConfig = field(default_factory=GlobalBAConfig)  # DROID-SLAM's back end

    def __init__(self, conf, device: str = "cpu") -> None:
        conf = with_keyframe_archive(conf)
        super().__init__(conf, device)
        if conf.flow.model not in ("dis", "oracle", "learned"):
            raise MethodError(f"flow.model must be 'dis', 'oracle' or 'learned', got {conf.flow.model!r}")
        self.uses_ground_truth = conf.flow.model == "oracle"

    def start(self, camera: Camera, info: SequenceInfo) -> None:
        self._stamps: dict[int, float] = {}
        self._depth: dict[int, np.ndarray] = {}
        self._info = info
        flow = make_flow(self.conf.flow, camera, info, self._stamps, self._depth, self.conf.engine.grid_factor)
        self._engine = VOEngine(camera, flow, self.conf.engine)
        self._frame_stamps: list[float] = []

    def track(self, frame: Frame) -> None:
        self._frame_stamps.append(frame.timestamp_s)
        if self.uses_ground_truth:
            remember_for_oracle(self._engine, self._stamps, self._depth, frame.index,
                                frame.timestamp_s, frame.depth_m)
        self._engine.track(frame.index, frame.image)

    def finish(self) -> Estimate:
        return engine_estimate(self._engine, self._frame_stamps, self.conf.global_ba)
