"""Global bundle adjustment over every keyframe of a run (the SLAM back end, RoMeO-SLAM).

After the last frame, all keyframes (the engine's archive plus its window) form one graph:
temporal edges as in the front end, plus proximity edges between keyframes far apart in
time whose current poses and depths say they see the same scene (mean induced flow small
and most pixels in view), which is what closes loops and removes drift. Each round
re-measures every edge with the flow model and runs Gauss-Newton iterations of the same
dense BA as the front end; the two first keyframes are held (SE(3) and scale gauge).
Non-keyframes follow through their stored relative poses.

Memory grows with the number of keyframes (their images and depths are kept): this is the
SLAM variant, not the streaming VO.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from romeo_harness.methods.vo.ba import bundle_adjust
from romeo_harness.methods.vo.engine import VOEngine
from romeo_harness.methods.vo.projective import reproject
from romeo_harness.methods.vo.window import KeyframeView


@dataclass(frozen=True)
class GlobalBAConfig:
    enabled: bool = False
    rounds: int = 2  # re-measure all edges, then ...
    iterations: int = 4  # ... this many Gauss-Newton iterations
    temporal_radius: int = 2
    proximity_max_flow_px: float = 24.0  # mean induced flow (working resolution) of a proximity edge
    proximity_min_in_view: float = 0.6  # fraction of pixels that land inside the other image
    max_proximity_edges_per_keyframe: int = 3


def proximity_pairs(engine: VOEngine, keyframes: tuple[KeyframeView, ...],
                    config: GlobalBAConfig) -> list[tuple[int, int]]:
    """Index pairs (a, b), a < b, beyond the temporal radius that overlap strongly."""
    poses = torch.from_numpy(np.stack([kf.cam_from_world for kf in keyframes]))
    rho = torch.from_numpy(np.stack([kf.inv_depth for kf in keyframes]))
    h, w = engine.grid_shape
    candidates = []
    for a in range(len(keyframes)):
        for b in range(a + config.temporal_radius + 1, len(keyframes)):
            rep = reproject(poses, rho, engine.intrinsics, torch.tensor([a]), torch.tensor([b]))
            coords = rep.coords[0]
            inside = (rep.valid[0] & (coords[:, 0] >= 0) & (coords[:, 0] <= w - 1)
                      & (coords[:, 1] >= 0) & (coords[:, 1] <= h - 1))
            if float(inside.double().mean()) < config.proximity_min_in_view:
                continue
            grid = torch.stack(torch.meshgrid(torch.arange(h), torch.arange(w), indexing="ij")[::-1], -1)
            flow = torch.linalg.norm(coords - grid.reshape(-1, 2).double(), dim=-1)[inside].mean()
            flow_px = float(flow) * engine.config.grid_factor
            if flow_px <= config.proximity_max_flow_px:
                candidates.append((flow_px, a, b))
    chosen, per_keyframe = [], {}
    for _, a, b in sorted(candidates):
        if max(per_keyframe.get(a, 0), per_keyframe.get(b, 0)) >= config.max_proximity_edges_per_keyframe:
            continue
        chosen.append((a, b))
        per_keyframe[a] = per_keyframe.get(a, 0) + 1
        per_keyframe[b] = per_keyframe.get(b, 0) + 1
    return chosen


def global_bundle_adjust(engine: VOEngine, config: GlobalBAConfig) -> dict[str, int]:
    """Refine all keyframes of ``engine`` (through ``set_keyframe_estimates``); returns
    edge counts for diagnostics."""
    keyframes = engine.keyframes()
    if len(keyframes) < 3 or engine.lost_at is not None:
        return {"keyframes": len(keyframes), "temporal_edges": 0, "proximity_edges": 0}
    r = config.temporal_radius
    temporal = [(a, b) for a in range(len(keyframes)) for b in range(len(keyframes))
                if a != b and abs(a - b) <= r]
    close = proximity_pairs(engine, keyframes, config)
    pairs = temporal + close + [(b, a) for a, b in close]
    ii = torch.tensor([a for a, _ in pairs])
    jj = torch.tensor([b for _, b in pairs])
    fixed = torch.zeros(len(keyframes), dtype=torch.bool)
    fixed[:2] = True
    poses = torch.from_numpy(np.stack([kf.cam_from_world for kf in keyframes]))
    rho = torch.from_numpy(np.stack([kf.inv_depth for kf in keyframes]))
    keep = torch.stack([torch.ones(rho[0].numel(), dtype=torch.float64) if kf.keep is None
                        else torch.from_numpy(kf.keep.reshape(-1).astype(np.float64))
                        for kf in keyframes])[..., None]
    refined = False
    for _ in range(config.rounds):
        edges = [engine.measure_edge(keyframes[a].grey, keyframes[b].grey, poses, rho,
                                     torch.tensor([a]), torch.tensor([b]),
                                     (keyframes[a].frame_index, keyframes[b].frame_index))
                 for a, b in pairs]
        target = torch.stack([e.target for e in edges])
        weight = torch.stack([e.weight for e in edges]) * keep[ii]
        result = bundle_adjust(poses, rho, engine.intrinsics, ii, jj, target, weight, fixed,
                               config.iterations, engine.config.ba)
        if not torch.isfinite(result.cam_from_world).all():
            break  # keep the last finite answer rather than a diverged one
        poses, rho, refined = result.cam_from_world, result.inv_depth, True
    if refined:
        engine.set_keyframe_estimates([kf.frame_index for kf in keyframes], poses, rho)
    return {"keyframes": len(keyframes), "temporal_edges": len(temporal), "proximity_edges": len(close)}
