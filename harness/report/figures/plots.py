"""The paper's figures as matplotlib Figures (Agg canvas; nothing is shown or saved here).

- :func:`plot_trajectories_top_down`: every method against the ground truth, seen from
  above, once Sim(3)-aligned (shape: RTE) and once SE(3)-aligned (metric scale: ATE).
- :func:`plot_residual_flow`: the paper's Fig. 3, residual flow over BA iterations.
- :func:`plot_error_along_trajectory`: per-frame position error after alignment against
  the distance travelled (or time).

Functions take trajectories and arrays, never paths, and return a new Figure built
without pyplot (no global state, no display needed).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from romeo_harness.core.association import DEFAULT_MAX_DT_S, associate
from romeo_harness.core.errors import AlignmentError, AssociationError, HarnessError
from romeo_harness.core.metrics import absolute_error
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.report.figures.plane import top_down_plane

GT_STYLE = {"color": "black", "linewidth": 1.6, "linestyle": "--"}
MODE_TITLES = {
    "sim3": "Sim(3) aligned: shape (RTE)",
    "se3": "SE(3) aligned: metric scale (ATE)",
}
MODE_METRIC = {"sim3": "RTE", "se3": "ATE"}


class FigureError(HarnessError):
    """A figure cannot be drawn from the given data; the message says what is missing."""


@dataclass(frozen=True)
class AlignedEstimate:
    """An estimate in the ground truth's frame after one alignment, with its errors."""

    positions_m: np.ndarray  # (V, 3) every valid pose, aligned
    errors_m: np.ndarray  # (M,) per matched pose
    ref_index: np.ndarray  # (M,) into the ground truth
    est_index: np.ndarray  # (M,) into the estimate
    rmse_m: float
    scale: float
    mode: str


def align_to_gt(gt: Trajectory, est: Trajectory, mode: str,
                max_dt_s: float = DEFAULT_MAX_DT_S) -> AlignedEstimate:
    """Associate ``est`` with ``gt`` and align it (``mode``: "sim3" or "se3").

    Raises:
        AssociationError, AlignmentError: no overlap in time, or degenerate positions.
    """
    assoc = associate(ref=gt, est=est, max_dt_s=max_dt_s)
    result = absolute_error(assoc, mode)
    transform = result.ref_world_from_est_world
    positions = transform.apply_to_points(est.positions_m[est.valid])
    return AlignedEstimate(positions, result.errors_m, assoc.ref_index, assoc.est_index,
                           result.stats.rmse, transform.scale, mode)


def new_figure(width_in: float, height_in: float) -> Figure:
    """A Figure on an Agg canvas (PNG and, through savefig, PDF)."""
    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def method_colors(labels: list[str]) -> dict[str, tuple[float, ...]]:
    """A stable colour per label from matplotlib's tab10 (cycled)."""
    cmap = colormaps["tab10"]
    return {label: cmap(i % 10) for i, label in enumerate(labels)}


def _aligned_all(gt: Trajectory, estimates: Mapping[str, Trajectory], mode: str,
                 max_dt_s: float) -> dict[str, AlignedEstimate | str]:
    """Per label: the aligned estimate, or the reason it could not be aligned."""
    out: dict[str, AlignedEstimate | str] = {}
    for label, est in estimates.items():
        if not est.valid.any():
            out[label] = "no valid pose"
            continue
        try:
            out[label] = align_to_gt(gt, est, mode, max_dt_s)
        except (AssociationError, AlignmentError) as exc:
            out[label] = _short_reason(str(exc))
    return out


def _short_reason(message: str, limit: int = 48) -> str:
    """The head of an error message, short enough for a legend entry."""
    head = message.split(";")[0].split(" (")[0].split(":")[0].strip()
    return head if len(head) <= limit else head[: limit - 3].rstrip() + "..."


def _check_inputs(gt: Trajectory | None, estimates: Mapping[str, Trajectory], what: str) -> None:
    if gt is None or len(gt) < 2:
        raise FigureError(f"{what} needs a ground truth with at least 2 poses")
    if not estimates:
        raise FigureError(f"{what} needs at least one estimate")


def plot_trajectories_top_down(
    gt: Trajectory,
    estimates: Mapping[str, Trajectory],
    *,
    up: np.ndarray | None = None,
    max_dt_s: float = DEFAULT_MAX_DT_S,
    title: str | None = None,
) -> Figure:
    """Top-down view of every estimate against ``gt``: Sim(3) panel, SE(3) panel.

    The plane comes from ``up`` when the dataset defines gravity, else from the ground
    truth's principal axes (:func:`romeo_harness.report.figures.plane.top_down_plane`). The ground
    truth is drawn over the time span of the estimates. Circles mark starts, squares
    ends. An estimate that cannot be aligned is listed in the legend, not drawn.

    Args:
        gt: ground truth, ``world_from_cam``.
        estimates: legend label -> every frame's estimate (invalid poses are skipped).
        up: (3,) world up vector, if known.

    Raises:
        FigureError: no ground truth or no estimate.
    """
    _check_inputs(gt, estimates, "the trajectory figure")
    span = _gt_span(gt, estimates, max_dt_s)
    plane = top_down_plane(span, up)
    colors = method_colors(list(estimates))
    fig = new_figure(12.0, 5.6)
    axes = fig.subplots(1, 2)
    for ax, mode in zip(axes, ("sim3", "se3")):
        gt_xy = plane.project(span.positions_m)
        ax.plot(gt_xy[:, 0], gt_xy[:, 1], label="ground truth", **GT_STYLE)
        _ends(ax, gt_xy, "black")
        for label, aligned in _aligned_all(gt, estimates, mode, max_dt_s).items():
            if isinstance(aligned, str):
                ax.plot([], [], color=colors[label], label=f"{label}: not aligned ({aligned})")
                continue
            xy = plane.project(aligned.positions_m)
            text = f"{label}: {MODE_METRIC[mode]} {aligned.rmse_m:.3g} m"
            if mode == "sim3":
                text += f", scale {aligned.scale:.3g}"
            ax.plot(xy[:, 0], xy[:, 1], color=colors[label], linewidth=1.3, label=text)
            _ends(ax, xy, colors[label])
        ax.set_title(MODE_TITLES[mode])
        ax.set_xlabel(plane.labels[0])
        ax.set_ylabel(plane.labels[1])
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, linewidth=0.4, alpha=0.5)
        handles, labels = ax.get_legend_handles_labels()
        handles += [Line2D([], [], marker="o", color="grey", linestyle=""),
                    Line2D([], [], marker="s", color="grey", linestyle="")]
        labels += ["start", "end"]
        ax.legend(handles, labels, fontsize=7, loc="best", framealpha=0.85)
    view = "looking down the world's up axis" if plane.source == "gravity" else (
        "onto the ground truth's dominant plane (PCA)")
    fig.suptitle(f"{title + ': ' if title else ''}trajectories, top-down ({view})", fontsize=11)
    return fig


def _gt_span(gt: Trajectory, estimates: Mapping[str, Trajectory], margin_s: float) -> Trajectory:
    """The ground truth within the time span of the estimates' valid poses (all of it
    when that leaves fewer than 2 poses)."""
    stamps = [e.timestamps_s[e.valid] for e in estimates.values() if e.valid.any()]
    if not stamps:
        return gt
    lo = min(s[0] for s in stamps) - margin_s
    hi = max(s[-1] for s in stamps) + margin_s
    inside = (gt.timestamps_s >= lo) & (gt.timestamps_s <= hi)
    return gt.subset(inside) if inside.sum() >= 2 else gt


def _ends(ax, xy: np.ndarray, color) -> None:
    if xy.shape[0] == 0:
        return
    ax.plot(xy[0, 0], xy[0, 1], marker="o", color=color, markersize=6, linestyle="")
    ax.plot(xy[-1, 0], xy[-1, 1], marker="s", color=color, markersize=6, linestyle="")


def plot_residual_flow(
    residuals: Mapping[str, np.ndarray],
    *,
    ba_iterations_per_round: Mapping[str, int | None] | int | None = None,
    title: str | None = None,
) -> Figure:
    """The paper's Fig. 3: residual flow magnitude over the BA of each new keyframe.

    Each array is a run's ``residual_flow_px`` (keyframes, flow rounds): the
    confidence-weighted mean |flow target - induced flow| on the newest keyframe's
    edges, measured before each round's Gauss-Newton iterations (NaN where a keyframe
    had fewer rounds). The line is the mean over keyframes, the band +-1 standard
    deviation, clipped at 0.

    Args:
        residuals: legend label -> (K, R) array.
        ba_iterations_per_round: BA iterations between measurements (the engine's
            ``ba_iterations``), per label or for all; the x axis counts BA iterations
            when it is known for every label, flow rounds otherwise.

    Raises:
        FigureError: no array, or an array that is not (K, R) with a finite value.
    """
    if not residuals:
        raise FigureError("the residual-flow figure needs at least one run's residual_flow_px")
    per_round = _per_label(ba_iterations_per_round, list(residuals))
    by_iteration = all(v for v in per_round.values())
    colors = method_colors(list(residuals))
    fig = new_figure(6.4, 4.4)
    ax = fig.subplots()
    for label, values in residuals.items():
        values = np.asarray(values, np.float64)
        if values.ndim != 2 or not np.isfinite(values).any():
            raise FigureError(f"{label}: residual_flow_px must be a (keyframes, rounds) array "
                              f"with a finite value, got shape {values.shape}")
        counts = np.isfinite(values).sum(axis=0)
        cols = np.flatnonzero(counts > 0)
        mean = np.array([np.nanmean(values[:, c]) for c in cols])
        std = np.array([np.nanstd(values[:, c]) for c in cols])
        x = cols * per_round[label] if by_iteration else cols + 1
        color = colors[label]
        ax.plot(x, mean, marker="o", color=color, linewidth=1.5,
                label=f"{label} ({values.shape[0]} keyframe{'s' if values.shape[0] != 1 else ''})")
        ax.fill_between(x, np.clip(mean - std, 0, None), mean + std, color=color, alpha=0.18,
                        linewidth=0)
    ax.set_xlabel("BA iterations before the flow step" if by_iteration else "flow round")
    ax.set_ylabel("residual flow [px]")
    ax.set_ylim(bottom=0)
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.legend(fontsize=8)
    heading = "residual flow over BA (mean +- std over keyframes)"
    ax.set_title(f"{title}\n{heading}" if title else heading, fontsize=10)
    return fig


def _per_label(value: Mapping[str, int | None] | int | None,
               labels: list[str]) -> dict[str, int | None]:
    if isinstance(value, Mapping):
        return {label: value.get(label) for label in labels}
    return {label: value for label in labels}


def plot_error_along_trajectory(
    gt: Trajectory,
    estimates: Mapping[str, Trajectory],
    *,
    x_axis: Literal["distance", "time"] = "distance",
    max_dt_s: float = DEFAULT_MAX_DT_S,
    title: str | None = None,
) -> Figure:
    """Per-frame position error after Sim(3) (top) and SE(3) (bottom) alignment.

    The x axis is the distance travelled along the ground truth from the first matched
    pose of any method (metres), or the time since it (seconds).

    Raises:
        FigureError: no ground truth, no estimate, or an unknown ``x_axis``.
    """
    _check_inputs(gt, estimates, "the error figure")
    if x_axis not in ("distance", "time"):
        raise FigureError(f"x_axis must be 'distance' or 'time', got {x_axis!r}")
    aligned = {mode: _aligned_all(gt, estimates, mode, max_dt_s) for mode in ("sim3", "se3")}
    matched = [a for per_mode in aligned.values() for a in per_mode.values()
               if isinstance(a, AlignedEstimate)]
    start = min((int(a.ref_index[0]) for a in matched), default=0)
    steps = np.linalg.norm(np.diff(gt.positions_m, axis=0), axis=1)
    travelled = np.concatenate([[0.0], np.cumsum(steps)])
    colors = method_colors(list(estimates))
    fig = new_figure(8.0, 6.0)
    axes = fig.subplots(2, 1, sharex=True)
    for ax, mode in zip(axes, ("sim3", "se3")):
        for label, result in aligned[mode].items():
            if isinstance(result, str):
                ax.plot([], [], color=colors[label], label=f"{label}: not aligned ({result})")
                continue
            if x_axis == "distance":
                x = travelled[result.ref_index] - travelled[start]
            else:
                x = gt.timestamps_s[result.ref_index] - gt.timestamps_s[start]
            ax.plot(x, result.errors_m, color=colors[label], linewidth=1.3, marker=".",
                    markersize=3, label=f"{label}: {MODE_METRIC[mode]} {result.rmse_m:.3g} m")
        ax.set_title(MODE_TITLES[mode], fontsize=10)
        ax.set_ylabel("position error [m]")
        ax.set_ylim(bottom=0)
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1].set_xlabel("distance travelled along the ground truth [m]" if x_axis == "distance"
                        else "time [s]")
    fig.suptitle(f"{title + ': ' if title else ''}error along the trajectory", fontsize=11)
    return fig
