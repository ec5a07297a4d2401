"""Per-sequence records from a results store, and the paper's rule for per-dataset cells.

A *record* is one row per (method, dataset, sequence) with ``status`` and the metric
columns ``rte_rmse_m``, ``ate_rmse_m``, ``fps``: what :func:`romeo_harness.run.store.summarize`
gives for the harness's own results (medians over ok trials) and what
:func:`romeo_harness.report.tables.paper_records.paper_records` gives for the paper's appendix.

A *cell* is one (method, dataset, metric) value with a state: ``value``, ``lost`` (the
paper's ``--``: the method lost track or failed on at least one sequence of the dataset)
or ``missing`` (no record: not run, printed ``n/a``).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from romeo_harness.core.errors import HarnessError
from romeo_harness.report.tables.paper_records import RECORD_COLUMNS, RECORD_METRIC_COLUMNS
from romeo_harness.run.store import ResultsStore, summarize

CELL_COLUMNS = ("method", "dataset", "metric", "value", "state", "n_sequences")
STATES = ("value", "partial", "lost", "missing")
# Per-sequence statuses that give a cell a number: a partial one (a lost run's tracked
# part, with --partial) makes the cell partial.
SCORED = ("ok", "partial")


class RecordsError(HarnessError):
    """Records or cells are malformed, or a results folder holds no records."""


def store_records(root: Path | str, failures: str = "paper") -> pd.DataFrame:
    """Per-sequence records of an experiment's results folder (``<root>/runs/...``).

    ``failures`` (see :data:`romeo_harness.report.tables.protocol.FAILURES`): ``paper``,
    a lost run has no number; ``partial``, a lost run scores the part it tracked (status
    ``partial``); ``penalised``, every run with a trajectory scores with its missing
    poses filled (``*_penalised_m``).

    Raises:
        RecordsError: ``root`` has no ``runs/`` folder or no complete record.
    """
    root = Path(root)
    if not (root / "runs").is_dir():
        raise RecordsError(f"{root}: no runs/ folder; expected an experiment's out folder "
                           "holding runs/<dataset>/<sequence>/<method_tag>/trial_<k>/run.json")
    table = ResultsStore(root).table()
    if table.empty:
        raise RecordsError(f"{root / 'runs'}: no complete record (run.json) found")
    partial_keys: set[tuple[str, str, str]] = set()
    if failures == "partial":
        table, partial_keys = _tracked_part(table)
    elif failures == "penalised":
        table = _penalised(table)
    elif failures != "paper":
        raise RecordsError(f"failures {failures!r}: expected paper, partial or penalised")
    summary = summarize(table, list(RECORD_METRIC_COLUMNS.values()))
    if partial_keys:
        is_partial = [(m, d, s) in partial_keys and st == "ok" for m, d, s, st in
                      zip(summary["method"], summary["dataset"], summary["sequence"],
                          summary["status"])]
        summary.loc[is_partial, "status"] = "partial"
    return summary[list(RECORD_COLUMNS)]


def _tracked_part(table: pd.DataFrame) -> tuple[pd.DataFrame, set[tuple[str, str, str]]]:
    """Lost runs' rows with the numbers of what they tracked (``metrics.partial``)."""
    from romeo_harness.run.store import read_run

    table = table.copy()
    keys = set()
    for i in table.index[table["status"] == "lost"]:
        partial = read_run(table.at[i, "record"]).metrics.get("partial") or {}
        for column in ("rte_rmse_m", "ate_rmse_m"):
            table.at[i, column] = np.nan if partial.get(column) is None else partial[column]
        table.at[i, "status"] = "ok"
        keys.add((table.at[i, "method"], table.at[i, "dataset"], table.at[i, "sequence"]))
    return table, keys


def _penalised(table: pd.DataFrame) -> pd.DataFrame:
    """Every run's numbers with its missing poses filled; a lost run counts as scored."""
    table = table.copy()
    for column in ("rte_rmse_m", "ate_rmse_m"):
        penalised = column.replace("_rmse_m", "_rmse_penalised_m")
        table[column] = table[penalised] if penalised in table else np.nan
    table.loc[table["status"] == "lost", "status"] = "ok"
    return table


def store_provenance(root: Path | str) -> dict[str, Any]:
    """What the records of a results folder were made with: git commits, config hashes
    per method, alignment modes and association settings, read from the records."""
    root = Path(root)
    commits, hashes, alignment, max_dt = set(), {}, set(), set()
    records = list(ResultsStore(root).records())
    for record in records:
        commit = record.provenance.get("git_commit")
        if commit:
            commits.add(f"{commit}{' (dirty)' if record.provenance.get('git_dirty') else ''}")
        hashes.setdefault(record.key.tag, set()).add(record.config_hash)
        alignment.update(record.metrics.get("alignment") or [])
        dt = (record.metrics.get("settings") or {}).get("max_dt_s")
        if dt is not None:
            max_dt.add(dt)
    return {
        "records": str(root),
        "n_records": len(records),
        "record_git_commits": sorted(commits),
        "config_hashes": {m: sorted(h) for m, h in sorted(hashes.items())},
        "record_alignment_modes": sorted(alignment),
        "association_max_dt_s": sorted(max_dt),
    }


# How a table names each ORACLE input a record declares (``RunRecord.oracle``).
ORACLE_LABELS = {"gt_poses": "poses", "gt_depth_prior": "mono prior", "gt_mvs": "mvs prior",
                 "gt_flow": "flow"}


def read_records(source: Path | str | Iterable[Any]) -> list[Any]:
    """A store's records: read from disk once when ``source`` is its root, as given when
    it is records already (a caller asking several questions of one store reads it once)."""
    if isinstance(source, (str, Path)):
        return list(ResultsStore(source).records())
    return list(source)


def store_oracles(source: Path | str | Iterable[Any]) -> dict[str, str]:
    """Methods whose records used ground truth (an ORACLE prior, flow or poses), with what
    it was, from what each record declares: such rows are marked in every table, never
    passed off as a model's result. ``source``: a store root or its records."""
    found: dict[str, set[str]] = {}
    for record in read_records(source):
        for name in record.oracle:
            found.setdefault(record.key.tag, set()).add(ORACLE_LABELS[name])
    return {m: "ORACLE " + ", ".join(sorted(w)) + " (ground truth + noise)" for m, w in sorted(found.items())}


def store_sensor_depth(source: Path | str | Iterable[Any]) -> frozenset[str]:
    """Methods whose records used the ``sensor`` depth prior (the dataset's depth images):
    real measurements, not an ORACLE, but privileged input; tables mark them. ``source``:
    a store root or its records."""
    return frozenset(record.key.tag for record in read_records(source)
                     if record.depth_prior is not None and record.depth_prior.name == "sensor")


def store_rgbd_input(source: Path | str | Iterable[Any]) -> frozenset[str]:
    """Methods whose records declare RGB-D input (``sensor: rgbd``, e.g. a published
    RGB-D odometry read as a precomputed trajectory): not monocular; tables mark them."""
    return frozenset(record.key.tag for record in read_records(source) if record.sensor == "rgbd")


def store_attributes(source: Path | str | Iterable[Any], oracles: Mapping[str, str]) -> dict[str, dict[str, Any]]:
    """The ablation's attribute columns (mono depth, NAT, MVS) of each method, read from
    its first record (its declared depth prior and resolved config): what this harness
    ran, not the paper's row. ``oracles`` (from :func:`store_oracles`) marks the mono
    depth ORACLE where any record of the method used the ORACLE prior. ``source``: a
    store root or its records."""
    attributes: dict[str, dict[str, Any]] = {}
    for record in read_records(source):
        tag = record.key.tag
        if tag in attributes:
            continue
        if record.depth_prior is None:
            attributes[tag] = {"mono_depth": None, "nat": False, "mvs": False}
            continue
        conf = record.config.get("conf") or {}
        mvs_on = bool((conf.get("guidance") or {}).get("use_mvs")) and (conf.get("mvs") or {}).get("model") != "none"
        flow = (conf.get("flow") or {}).get("model")
        mono_label = "ORACLE" if ORACLE_LABELS["gt_depth_prior"] in oracles.get(tag, "") else record.depth_prior.name
        attributes[tag] = {"mono_depth": mono_label, "nat": False if flow != "learned" else None,
                           "mvs": mvs_on}
    return attributes


def check_records(records: pd.DataFrame, where: str = "records") -> pd.DataFrame:
    """A copy with every metric column present (NaN where absent), after checking the
    key columns and that each (method, dataset, sequence) appears once."""
    missing = [c for c in ("method", "dataset", "sequence", "status") if c not in records]
    if missing:
        raise RecordsError(f"{where}: missing column(s) {missing}; expected per-sequence "
                           f"records with columns {list(RECORD_COLUMNS)}")
    out = records.copy()
    for column in RECORD_METRIC_COLUMNS.values():
        if column not in out:
            out[column] = np.nan
        try:
            out[column] = pd.to_numeric(out[column], errors="raise").astype(float)
        except (TypeError, ValueError) as exc:
            raise RecordsError(f"{where}: column {column!r} holds a non-number ({exc}); "
                               "expected floats, NaN where there is no value") from None
    dup = out.duplicated(["method", "dataset", "sequence"], keep=False)
    if dup.any():
        first = out[dup].iloc[0]
        raise RecordsError(
            f"{where}: {first['method']} on {first['dataset']}/{first['sequence']} has "
            f"{int(dup.sum())} rows; expected one record per (method, dataset, sequence) "
            "(summarize trials first: romeo_harness.run.store.summarize)"
        )
    return out


def dataset_cells(
    records: pd.DataFrame,
    metrics: Sequence[str] = ("rte", "ate"),
    sequences: Mapping[str, Sequence[str]] | None = None,
) -> pd.DataFrame:
    """Per-dataset cells by the paper's rule: the mean over the dataset's sequences, and
    ``lost`` (printed ``--``) as soon as one sequence is not ok or has no number.

    Args:
        records: per-sequence records (see the module docstring).
        metrics: table metric names (``rte``, ``ate``, ``fps``).
        sequences: dataset -> the sequences a complete cell needs (e.g. the paper's lists
            in configs/datasets/<key>.yaml). When given, only those sequences count, and a
            dataset with one of them absent is ``missing`` (unless another is ``lost``).

    Returns:
        One row per (method, dataset, metric): ``value`` (NaN unless state is
        ``value``), ``state``, ``n_sequences`` (records that went into the cell).
    """
    records = check_records(records)
    out = []
    for (method, dataset), group in records.groupby(["method", "dataset"], sort=True):
        expected = None if sequences is None else sequences.get(dataset)
        if expected is not None:
            group = group[group["sequence"].isin(list(expected))]
            absent = set(expected) - set(group["sequence"])
        else:
            absent = set()
        for metric in metrics:
            column = RECORD_METRIC_COLUMNS[metric]
            values = group[column].to_numpy(dtype=float)
            lost = ~group["status"].isin(SCORED).to_numpy() | ~np.isfinite(values)
            if len(group) and lost.any():
                state, value = "lost", np.nan
            elif absent or not len(group):
                state, value = "missing", np.nan
            else:
                partial = (group["status"] == "partial").any()
                state, value = "partial" if partial else "value", float(np.mean(values))
            out.append({"method": method, "dataset": dataset, "metric": metric,
                        "value": value, "state": state, "n_sequences": len(group)})
    return pd.DataFrame(out, columns=list(CELL_COLUMNS))


def check_cells(cells: pd.DataFrame, where: str = "cells") -> pd.DataFrame:
    """Check a per-dataset cell frame (columns method, dataset, metric, value, state)."""
    missing = [c for c in CELL_COLUMNS[:5] if c not in cells]
    if missing:
        raise RecordsError(f"{where}: missing column(s) {missing}; expected {list(CELL_COLUMNS)}")
    bad = cells[~cells["state"].isin(STATES)]
    if len(bad):
        raise RecordsError(f"{where}: state {bad['state'].iloc[0]!r}; "
                           f"expected one of {list(STATES)}")
    dup = cells.duplicated(["method", "dataset", "metric"], keep=False)
    if dup.any():
        first = cells[dup].iloc[0]
        raise RecordsError(f"{where}: {first['method']} / {first['dataset']} / {first['metric']} "
                           "appears more than once; expected one cell each")
    return cells


# ETH3D's ranking over sequences, on a scale-free error: the Sim(3)-aligned ATE (our RTE)
# with missing poses filled, as a percentage of the path; a failed run counts as never
# under any threshold.
AUC_METRIC = "rte_penalised_pct"
DEFAULT_AUC_THRESHOLD_PCT = 5.0


def store_sequence_errors(root: Path | str, metric: str = AUC_METRIC) -> dict[str, list[float | None]]:
    """Per method, one error per sequence (the median over trials; None where no trial
    has a number, e.g. a failed run), for the cumulative-error curve."""
    table = ResultsStore(root).table()
    out: dict[str, list[float | None]] = {}
    if table.empty:
        return out
    if metric not in table:
        table[metric] = np.nan
    unknown = set()
    for (method, _, _), group in table.groupby(["method", "dataset", "sequence"], sort=True):
        values = group[metric].dropna()
        if ((group["status"] == "ok") & group[metric].isna()).any():
            unknown.add(method)  # an ok run without the number: scored before it existed
        out.setdefault(method, []).append(float(np.median(values)) if len(values) else None)
    return {m: errors for m, errors in out.items() if m not in unknown}


def store_auc(root: Path | str, threshold_pct: float = DEFAULT_AUC_THRESHOLD_PCT) -> dict[str, float]:
    """Per method, the area under the cumulative curve of :data:`AUC_METRIC` over all its
    sequences up to ``threshold_pct`` (normalised: 1 means every sequence exact). A method
    with an ok record that lacks the number (re-score it) has no entry."""
    from romeo_harness.core.completion import cumulative_ate

    return {m: cumulative_ate(errors, threshold_pct).auc
            for m, errors in store_sequence_errors(root).items()}


def store_kitti_pooled(root: Path | str, dataset: str = "kitti",
                       data_root: Path | str | None = None) -> dict[str, tuple[float, float] | None]:
    """Per method, KITTI's official t_rel (%) and r_rel (deg/100 m): the devkit's errors
    pooled over every segment of every sequence of ``dataset`` in the store (all ok
    trials), not the mean of per-sequence means. None for a method that lost track or
    failed on one of them (the paper's rule), or whose paths are all under 100 m.

    Ground truth is read again with each record's adapter and options
    (``load_record_sequence``; ``data_root`` replaces the recorded root).
    """
    from romeo_harness.core.association import associate
    from romeo_harness.core.errors import MetricError
    from romeo_harness.core.kitti_official import kitti_pooled
    from romeo_harness.report.export.record import (
        load_record_sequence,
        sequence_records,
        store_sequences,
    )

    pairs: dict[str, list] = {}
    failed: set[str] = set()
    for ds, sequence in store_sequences(root):
        if ds != dataset:
            continue
        gt = None
        for record in sequence_records(root, ds, sequence):
            if record.state != "ok" or record.trajectory is None:
                failed.add(record.tag)
                continue
            if gt is None:
                gt = load_record_sequence(record, data_root).gt
            settings = record.run.metrics.get("settings") or {}
            est = record.trajectory.subset(record.trajectory.valid)
            pairs.setdefault(record.tag, []).append(associate(
                ref=gt, est=est, max_dt_s=settings.get("max_dt_s", 0.01),
                offset_s=settings.get("offset_s", 0.0),
                interpolate=bool(settings.get("interpolate", False))))
    out: dict[str, tuple[float, float] | None] = {}
    for tag in sorted(set(pairs) | failed):
        if tag in failed or tag not in pairs:
            out[tag] = None
            continue
        try:
            pooled = kitti_pooled(pairs[tag])
        except MetricError:
            out[tag] = None
            continue
        out[tag] = (pooled.t_rel_pct, pooled.r_rel_deg_per_100m)
    return out
