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

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from romeo_harness.core.errors import HarnessError
from romeo_harness.report.tables.paper_records import RECORD_COLUMNS, RECORD_METRIC_COLUMNS
from romeo_harness.run.store import ResultsStore, summarize

CELL_COLUMNS = ("method", "dataset", "metric", "value", "state", "n_sequences")
STATES = ("value", "lost", "missing")


class RecordsError(HarnessError):
    """Records or cells are malformed, or a results folder holds no records."""


def store_records(root: Path | str) -> pd.DataFrame:
    """Per-sequence records of an experiment's results folder (``<root>/runs/...``).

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
    summary = summarize(table, list(RECORD_METRIC_COLUMNS.values()))
    return summary[list(RECORD_COLUMNS)]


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


def store_oracles(root: Path | str) -> dict[str, str]:
    """Methods whose records used ground truth (an ORACLE prior, flow or poses), with what
    it was, from what each record declares: such rows are marked in every table, never
    passed off as a model's result."""
    found: dict[str, set[str]] = {}
    for record in ResultsStore(root).records():
        for name in record.oracle:
            found.setdefault(record.key.tag, set()).add(ORACLE_LABELS[name])
    return {m: "ORACLE " + ", ".join(sorted(w)) + " (ground truth + noise)" for m, w in sorted(found.items())}


def store_attributes(root: Path | str, oracles: Mapping[str, str]) -> dict[str, dict[str, Any]]:
    """The ablation's attribute columns (mono depth, NAT, MVS) of each method, read from
    its first record (its declared depth prior and resolved config): what this harness
    ran, not the paper's row. ``oracles`` (from :func:`store_oracles`) marks the mono
    depth ORACLE where any record of the method used the ORACLE prior."""
    attributes: dict[str, dict[str, Any]] = {}
    for record in ResultsStore(root).records():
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
            lost = (group["status"] != "ok").to_numpy() | ~np.isfinite(values)
            if len(group) and lost.any():
                state, value = "lost", np.nan
            elif absent or not len(group):
                state, value = "missing", np.nan
            else:
                state, value = "value", float(np.mean(values))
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
