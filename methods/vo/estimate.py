"""The Estimate of a finished engine run, shared by every method built on the engine.

After the last frame (and the global BA, when enabled) a method returns every frame's pose,
its status, the keyframe depths, the residual flow per keyframe and round (the paper's
Fig. 3) and what its flow model must say about itself (ORACLE, random learned weights).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import Estimate, RunStatus
from romeo_harness.methods.vo.engine import VOEngine
from romeo_harness.methods.vo.flow_factory import flow_diagnostics
from romeo_harness.methods.vo.global_ba import GlobalBAConfig, global_bundle_adjust


def with_keyframe_archive(conf):
    """The method config (with ``engine`` and ``global_ba`` fields) with the engine
    archiving keyframes when a global BA needs them."""
    if conf.global_ba.enabled and not conf.engine.keep_keyframes:
        return dataclasses.replace(conf, engine=dataclasses.replace(conf.engine, keep_keyframes=True))
    return conf


def engine_estimate(engine: VOEngine, frame_stamps_s: list[float], global_ba: GlobalBAConfig,
                    diagnostics: dict[str, np.ndarray] | None = None,
                    logs: dict[str, str] | None = None) -> Estimate:
    """The Estimate of a finished engine run (after the global BA, if enabled): every
    frame's pose, status, keyframe depths, per-keyframe residual flow per round (NaN-padded)
    and what the flow model must say about itself; ``diagnostics`` and ``logs`` are the
    method's own additions."""
    engine.finish()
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
