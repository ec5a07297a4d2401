"""Figures of one sequence across methods, from the results store, as PNG and PDF.

    <out>/fig_trajectories.{png,pdf}            top-down, Sim(3) and SE(3) panels
    <out>/fig_residual_flow.{png,pdf}           the paper's Fig. 3 (runs that record it)
    <out>/fig_error_along_trajectory.{png,pdf}  per-frame error vs distance travelled

The ground truth comes from the sequence itself (rebuilt from a record when not given).
A figure whose data no run has (no ground truth; no ``residual_flow_px``) is skipped
and the reason returned, never drawn empty.
"""

from __future__ import annotations

import logging
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from romeo_harness.core.errors import HarnessError
from romeo_harness.core.files import atomic_write
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.report.export.record import (
    ExportError,
    LoadedRecord,
    engine_setting,
    load_record_sequence,
    sequence_records,
    store_sequences,
)
from romeo_harness.report.figures.plane import world_up
from romeo_harness.report.figures.plots import (
    plot_error_along_trajectory,
    plot_residual_flow,
    plot_trajectories_top_down,
)

if TYPE_CHECKING:
    from romeo_harness.core.sequence import Sequence

logger = logging.getLogger(__name__)

PNG_DPI = 150


@dataclass(frozen=True)
class SequenceFigures:
    """Files written per figure name, and figures skipped with the reason."""

    out_dir: Path
    written: dict[str, list[Path]] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)


def save_figure(fig: Figure, stem: Path | str, dpi: int = PNG_DPI) -> list[Path]:
    """Write ``stem.png`` and ``stem.pdf`` (folder created); returns both paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = [stem.with_name(stem.name + ".png"), stem.with_name(stem.name + ".pdf")]
    for path in paths:
        atomic_write(path, lambda fh, fmt=path.suffix[1:]: fig.savefig(fh, dpi=dpi, format=fmt))
    return paths


def estimates_of(records: list[LoadedRecord]) -> dict[str, Trajectory]:
    """Legend label -> trajectory of each record with at least one valid pose."""
    out = {}
    for record in records:
        if record.trajectory is None or not record.trajectory.valid.any():
            logger.info("%s: %s, no poses to plot", record.record_dir, record.state)
            continue
        out[record.label] = record.trajectory
    return out


def residuals_of(records: list[LoadedRecord]) -> tuple[dict[str, np.ndarray], dict[str, int | None]]:
    """Per method tag: the keyframes of all its trials stacked (rounds NaN-padded), and
    the BA iterations per flow round from its config."""
    stacks: dict[str, list[np.ndarray]] = {}
    per_round: dict[str, int | None] = {}
    for record in records:
        values = record.diagnostics.get("residual_flow_px")
        if values is None or np.asarray(values).ndim != 2 or not np.isfinite(values).any():
            continue
        stacks.setdefault(record.tag, []).append(np.asarray(values, np.float64))
        per_round[record.tag] = engine_setting(record, "ba_iterations")
    out = {}
    for tag, arrays in stacks.items():
        rounds = max(a.shape[1] for a in arrays)
        padded = [np.pad(a, ((0, 0), (0, rounds - a.shape[1])), constant_values=np.nan)
                  for a in arrays]
        out[tag] = np.concatenate(padded, axis=0)
    return out, per_round


def _ground_truth(records: list[LoadedRecord], seq: "Sequence | None",
                  data_root: Path | str | None) -> tuple[Trajectory | None, str]:
    if seq is not None:
        return seq.gt, "" if seq.gt is not None else f"{seq.dataset}/{seq.name} has no ground truth"
    errors = []
    for record in records:
        try:
            loaded = load_record_sequence(record, data_root)
        except HarnessError as exc:
            errors.append(str(exc))
            continue
        return loaded.gt, "" if loaded.gt is not None else f"{record.sequence} has no ground truth"
    return None, "could not load the sequence: " + (errors[0] if errors else "no record")


def write_sequence_figures(
    store_root: Path | str,
    dataset: str,
    sequence: str,
    out_dir: Path | str,
    *,
    trial: int | None = 0,
    seq: "Sequence | None" = None,
    data_root: Path | str | None = None,
    up: np.ndarray | None = None,
) -> SequenceFigures:
    """Draw and save the figures of one sequence for every method in the store.

    Args:
        store_root: an experiment's ``out`` folder (holding ``runs/``).
        dataset, sequence: the store's dataset key and sequence name.
        out_dir: where the figures go.
        trial: the trial to draw trajectories of (None: every trial); the residual
            figure pools the keyframes of the chosen trials per method.
        seq: the sequence (for its ground truth); None rebuilds it from a record.
        data_root: the dataset root, when it moved since the runs.
        up: world up vector; None uses the dataset's documented one, if any.

    Raises:
        ExportError: no complete record of the sequence in the store.
    """
    records = sequence_records(store_root, dataset, sequence, trial)
    out = Path(out_dir)
    result = SequenceFigures(out)
    title = f"{dataset}/{records[0].sequence}"
    gt, why = _ground_truth(records, seq, data_root)
    estimates = estimates_of(records)
    up = world_up(dataset) if up is None else up
    if gt is None or not estimates:
        reason = why or "no run has a valid pose"
        result.skipped["trajectories"] = result.skipped["error_along_trajectory"] = reason
    else:
        fig = plot_trajectories_top_down(gt, estimates, up=up, title=title)
        result.written["trajectories"] = save_figure(fig, out / "fig_trajectories")
        fig = plot_error_along_trajectory(gt, estimates, title=title)
        result.written["error_along_trajectory"] = save_figure(
            fig, out / "fig_error_along_trajectory")
    residuals, per_round = residuals_of(records)
    if residuals:
        fig = plot_residual_flow(residuals, ba_iterations_per_round=per_round, title=title)
        result.written["residual_flow"] = save_figure(fig, out / "fig_residual_flow")
    else:
        result.skipped["residual_flow"] = "no run records diagnostics residual_flow_px"
    for name, reason in result.skipped.items():
        logger.warning("%s: %s figure skipped: %s", title, name, reason)
    return result


def write_store_figures(
    store_root: Path | str,
    out_dir: Path | str,
    *,
    trial: int | None = 0,
    data_roots: Mapping[str, Path | str] | None = None,
    datasets: Collection[str] | None = None,
) -> dict[tuple[str, str], SequenceFigures]:
    """:func:`write_sequence_figures` for every sequence in a store, into
    ``out_dir/<dataset>/<sequence>/``.

    Args:
        data_roots: dataset key -> dataset root, for data that moved since the runs.
        datasets: only these dataset keys (None: all).

    Raises:
        ExportError: the store holds no complete record (of the chosen datasets).
    """
    pairs = [p for p in store_sequences(store_root) if datasets is None or p[0] in datasets]
    if not pairs:
        raise ExportError(f"{Path(store_root) / 'runs'}: no complete results record; expected "
                          "<dataset>/<sequence>/<method_tag>/trial_<k>/run.json under it")
    roots = dict(data_roots or {})
    return {
        (dataset, name): write_sequence_figures(
            store_root, dataset, name, Path(out_dir) / dataset / name, trial=trial,
            data_root=roots.get(dataset))
        for dataset, name in pairs
    }
