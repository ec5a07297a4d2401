"""One evaluation: associate once, then every metric from that association.

The flat dictionary returned by :func:`evaluate` is the project's metrics record: the
``evaluate --json`` CLI prints it and the runner stores it, so its key names are an
interface (scripts and CI depend on them). Units are in the key names.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Literal

from romeo_harness.core.association import DEFAULT_MAX_DT_S, associate
from romeo_harness.core.errors import MetricError
from romeo_harness.core.metrics import ate, kitti_devkit_error, relative_error, rte
from romeo_harness.core.trajectory import Trajectory

METRICS_VERSION = 1


@dataclass(frozen=True)
class EvalSettings:
    """How to evaluate; stored beside every number it produced."""

    max_dt_s: float = DEFAULT_MAX_DT_S
    offset_s: float = 0.0
    interpolate: bool = False
    align_num_frames: int | None = None  # fit alignments on the first N matched poses
    rpe_delta: float = 1.0
    rpe_delta_unit: Literal["frames", "m"] = "frames"
    rpe_all_pairs: bool = False
    kitti_metrics: bool = True  # t_rel / r_rel; None values when the path is < 100 m


def _stats_keys(prefix: str, stats: Any, unit: str) -> dict[str, float]:
    return {
        f"{prefix}_{name}_{unit}": getattr(stats, name)
        for name in ("rmse", "mean", "median", "std", "min", "max")
    }


def evaluate(*, ref: Trajectory, est: Trajectory, settings: EvalSettings = EvalSettings()) -> dict[str, Any]:
    """All metrics of ``est`` against ``ref`` as one flat, JSON-ready dictionary.

    Keys always present: ate_rmse_m, rte_rmse_m, sim3_scale, n_matched,
    rpe_trans_rmse_m, rpe_rot_rmse_deg (and the other statistics of each). The KITTI
    keys are None when the reference path is shorter than one devkit segment.

    Raises:
        AssociationError, AlignmentError, MetricError: with a message saying why.
    """
    assoc = associate(
        ref=ref,
        est=est,
        max_dt_s=settings.max_dt_s,
        offset_s=settings.offset_s,
        interpolate=settings.interpolate,
    )
    ate_result = ate(assoc, settings.align_num_frames)
    rte_result = rte(assoc, settings.align_num_frames)
    rpe = relative_error(
        assoc, settings.rpe_delta, settings.rpe_delta_unit, settings.rpe_all_pairs
    )
    record: dict[str, Any] = {
        **_stats_keys("ate", ate_result.stats, "m"),
        **_stats_keys("rte", rte_result.stats, "m"),
        "sim3_scale": rte_result.ref_world_from_est_world.scale,
        **_stats_keys("rpe_trans", rpe.trans, "m"),
        **_stats_keys("rpe_rot", rpe.rot, "deg"),
        "rpe_n_pairs": rpe.trans.n,
        "n_matched": assoc.n_matched,
        "n_ref": assoc.n_ref,
        "n_est": assoc.n_est,
        "n_est_valid": int(est.valid.sum()),
        "ref_path_length_m": assoc.ref.path_length_m(),
        "kitti_t_rel_pct": None,
        "kitti_r_rel_deg_per_100m": None,
        "kitti_n_segments": 0,
    }
    if settings.kitti_metrics:
        try:
            kitti = kitti_devkit_error(assoc)
        except MetricError:
            pass  # path too short for 100 m segments: the keys stay None
        else:
            record["kitti_t_rel_pct"] = kitti.t_rel_pct
            record["kitti_r_rel_deg_per_100m"] = kitti.r_rel_deg_per_100m
            record["kitti_n_segments"] = kitti.n_segments
    record["settings"] = asdict(settings)
    record["metrics_version"] = METRICS_VERSION
    return record
