"""Lay per-dataset cells out as one of the paper's tables, with its published rows beside.

The layout (printed columns, their labels and groups, which columns are means of which,
the decimals) comes from the paper's own table file (``romeo_harness.report.tables.published``), so
a table built from our results lines up with the published one cell for cell.

Mean columns follow the paper: the mean of the row's *dataset cells* (not of all its
sequences), ``--`` as soon as one of them is ``--`` (checked against every average
the paper prints: ``romeo_harness.report.tables.consistency``).

Training overlap (``romeo_harness.report.tables.overlap``): a record row's dataset cell
is marked † where its model saw that dataset in training, ? where that is unknown. With
``exclude_overlap`` a mean is that of its unmarked member cells only, by the same rule,
marked ‡ and never ranked (it averages other datasets than the rows around it).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from romeo_harness.report.tables.extra_datasets import extra_dataset_columns, extra_dataset_note
from romeo_harness.report.tables.model import (
    METRIC_INFO,
    Cell,
    Table,
    TableColumn,
    TableRow,
    rank_rows,
)
from romeo_harness.report.tables.overlap import MARKS, OVERLAP_ATTRIBUTE
from romeo_harness.report.tables.paper_model import PaperTable
from romeo_harness.report.tables.published import load_methods
from romeo_harness.report.tables.records import CELL_COLUMNS, check_cells

PAPER_SUFFIX = " (paper)"


@dataclass(frozen=True)
class TableOptions:
    """How to build a table.

    Attributes:
        methods: record rows to show, in order (default: every method of the cells, in
            the paper's row order first, then the rest sorted).
        with_paper: add the published rows of the paper's table (display + " (paper)").
        display: method key -> row name (default: configs/paper/methods.yaml, else the key).
        rank_sources: which rows compete for bold/underline ("records", "paper"); all
            rows when None.
        records_label: what the record rows are, for the notes.
        provenance: the provenance block every rendering carries.
        overlap: method -> dataset -> ``yes`` / ``unknown``: cells whose model saw the
            dataset in training (``romeo_harness.report.tables.overlap``), marked † / ?.
        overlap_notes: method -> the evidence lines (model, card, source) for the notes.
        exclude_overlap: mean columns average only their unmarked dataset cells (‡).
    """

    methods: Sequence[str] | None = None
    with_paper: bool = False
    display: Mapping[str, str] | None = None
    rank_sources: Sequence[str] | None = None
    records_label: str = "results of this harness"
    provenance: Mapping[str, Any] = field(default_factory=dict)
    oracles: Mapping[str, str] = field(default_factory=dict)  # method -> which ORACLE it used
    sensor_depth: frozenset[str] = frozenset()  # methods whose prior was the sensor's depth
    attributes: Mapping[str, Mapping[str, Any]] | None = None  # record rows' own attributes
    overlap: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    overlap_notes: Mapping[str, Sequence[str]] = field(default_factory=dict)
    exclude_overlap: bool = False


ORACLE_MARK = " [ORACLE]"
SENSOR_MARK = " [SENSOR DEPTH]"
RGBD_MARK = " [RGB-D]"


def table_columns(spec: PaperTable) -> tuple[TableColumn, ...]:
    """The spec's printed columns; decimals per metric are the most the paper prints in
    that column (2 for a column it prints only as ``--``)."""
    columns = []
    for i, column in enumerate(spec.columns):
        decimals = {}
        for j, metric in enumerate(column.metrics):
            printed = [r.cells[i].decimals[j] for r in spec.rows if not r.cells[i].lost]
            decimals[metric] = max(printed, default=2)
        columns.append(TableColumn(column.key, column.label, column.metrics, decimals,
                                   column.group, column.mean_of))
    return tuple(columns)


def published_cells(spec: PaperTable) -> pd.DataFrame:
    """The spec's dataset cells (mean columns left out) as a cell frame, for building a
    table from the paper's own numbers where no per-sequence numbers are published."""
    out = []
    for row in spec.rows:
        for column, cell in zip(spec.columns, row.cells):
            if column.mean_of:
                continue
            for metric, value in zip(column.metrics, cell.values):
                out.append({"method": row.method, "dataset": column.key, "metric": metric,
                            "value": value, "state": "lost" if cell.lost else "value",
                            "n_sequences": np.nan})
    return pd.DataFrame(out, columns=list(CELL_COLUMNS))


def mean_cell(cells: Sequence[Cell]) -> Cell:
    """The paper's average: ``lost`` if any member is lost, ``missing`` if any is missing,
    else the mean of the members."""
    if any(c.state == "lost" for c in cells):
        return Cell(math.nan, "lost")
    if not cells or any(c.state not in ("value", "partial") for c in cells):
        return Cell(math.nan, "missing")
    state = "partial" if any(c.state == "partial" for c in cells) else "value"
    return Cell(float(np.mean([c.value for c in cells])), state)


def _record_row(method: str, display: str, columns: Sequence[TableColumn],
                lookup: Mapping[tuple[str, str, str], Cell],
                attributes: Mapping[str, Any], overlap: Mapping[str, str] | None = None,
                exclude: bool = False) -> TableRow:
    """A record row; with ``exclude``, a mean column averages only the member cells
    ``overlap`` does not mark (all marked: ``missing``)."""
    overlap = overlap or {}
    cells: dict[tuple[str, str], Cell] = {}
    reduced: dict[str, list[str]] = {}
    for column in columns:
        kept = column.mean_of
        if column.mean_of and exclude:
            kept = tuple(k for k in column.mean_of if k not in overlap)
            if kept != column.mean_of:
                reduced[column.key] = [k for k in column.mean_of if k in overlap]
        for metric in column.metrics:
            if column.mean_of:
                members = [lookup.get((method, k, metric), Cell()) for k in kept]
                cells[(column.key, metric)] = mean_cell(members)
            else:
                cells[(column.key, metric)] = lookup.get((method, column.key, metric), Cell())
    attributes = dict(attributes)
    marked = {c.key: overlap[c.key] for c in columns if not c.mean_of and c.key in overlap}
    if marked or reduced:
        attributes[OVERLAP_ATTRIBUTE] = {"cells": marked, "means": reduced}
    return TableRow(method, display, "records", cells, attributes)


def _unrank_reduced(rows: Sequence[TableRow]) -> tuple[TableRow, ...]:
    """A mean over fewer datasets than its neighbours' competes with none of them."""
    out = []
    for row in rows:
        means = (row.attributes.get(OVERLAP_ATTRIBUTE) or {}).get("means", {})
        cells = {k: replace(c, rank=None) if k[0] in means else c for k, c in row.cells.items()}
        out.append(replace(row, cells=cells))
    return tuple(out)


def _overlap_notes(rows: Sequence[TableRow], columns: Sequence[TableColumn],
                   options: TableOptions) -> list[str]:
    """What the †, ? and ‡ marks mean, and per marked row which model card says so."""
    marked = [r for r in rows if r.source == "records" and r.attributes.get(OVERLAP_ATTRIBUTE)]
    notes = []
    if marked:
        notes.append(f"{MARKS['yes']}: the method's model saw this dataset in training (its model "
                     f"card in configs/models/ says yes); {MARKS['unknown']}: the card cannot say, "
                     "or no card describes the weights used.")
    means = [c for c in columns if c.mean_of]
    if options.exclude_overlap and means:
        notes.append(f"{MARKS['reduced']} (--exclude-overlap): a mean of only the dataset cells "
                     f"not marked {MARKS['yes']} or {MARKS['unknown']}: not the paper's rule (the "
                     "mean of all its dataset cells), so never ranked; n/a when every member is "
                     "marked. Unmarked means are the paper's.")
    elif marked and means:
        notes.append("Means include the marked cells, as in the paper; table --exclude-overlap "
                     "leaves them out.")
    for row in marked:
        for line in options.overlap_notes.get(row.method, ()):
            notes.append(f"{row.display} {line}")
    return notes


def _paper_row(spec: PaperTable, index: int, display: str) -> TableRow:
    row = spec.rows[index]
    cells = {}
    for column, cell in zip(spec.columns, row.cells):
        for metric, value in zip(column.metrics, cell.values):
            lost = Cell(math.nan, "lost")
            cells[(column.key, metric)] = lost if cell.lost else Cell(value, "value")
    return TableRow(row.method, display + PAPER_SUFFIX, "paper", cells, dict(row.attributes))


def _default_methods(spec: PaperTable, cells: pd.DataFrame) -> list[str]:
    present = list(dict.fromkeys(cells["method"]))
    ordered = [m for m in spec.methods() if m in present]
    return ordered + sorted(m for m in present if m not in ordered)


def _notes(spec: PaperTable, columns: Sequence[TableColumn], options: TableOptions) -> list[str]:
    metrics = list(dict.fromkeys(m for c in columns for m in c.metrics))
    def describe(m: str) -> str:
        info = METRIC_INFO[m]
        what = {"rte": "Sim(3)-aligned RMSE, trajectory shape",
                "ate": "SE(3)-aligned RMSE, metric scale counts",
                "fps": "frames per second"}[m]
        return f"{info.label} ({spec.units.get(m, info.unit)}; {what})"

    notes = ["Cells: " + "; ".join(describe(m) for m in metrics) + "."]
    combined = next((c.metrics for c in columns if len(c.metrics) > 1), None)
    if combined:
        labels = "/".join(METRIC_INFO[m].label for m in combined)
        notes[0] += f" A cell \"a/b\" gives {labels}."
    notes += [
        "A dataset's cell is the mean over its sequences; `--` when the method lost track "
        "or failed on any of them (the paper's rule); `n/a` when it has no record there.",
    ]
    for column in columns:
        if column.mean_of:
            name = f"{column.group} {column.label}" if column.group else column.label
            labels = [c.label for c in columns if c.key in column.mean_of and not c.mean_of]
            notes.append(f"{name}: the mean of the {len(column.mean_of)} dataset cells "
                         f"({', '.join(dict.fromkeys(labels))}), as in the paper (a mean over "
                         "datasets, not over sequences); `--` if any of them is `--`.")
    direction = ", ".join(
        f"{METRIC_INFO[m].label} {'higher' if METRIC_INFO[m].higher_is_better else 'lower'} "
        "is better" for m in metrics)
    among = ("" if options.rank_sources is None
             else f"; ranked among {', '.join(options.rank_sources)} rows only")
    notes.append(f"Bold: best, underlined: second per column and metric ({direction}), "
                 f"compared as printed, so ties share the mark{among}.")
    notes.append(f"Rows without a suffix: {options.records_label}.")
    if options.with_paper:
        notes.append(f"Rows marked{PAPER_SUFFIX}: the numbers published in the paper, "
                     f"{spec.label} (\"{spec.title}\"), transcribed in configs/paper/"
                     f"{spec.path.name}; their averages are the printed ones.")
    return notes


def build_table(spec: PaperTable, cells: pd.DataFrame, options: TableOptions = TableOptions(),
                *, name: str, caption: str, extra_datasets: bool = False) -> Table:
    """Lay ``cells`` (per-dataset, see ``romeo_harness.report.tables.records``) out as ``spec``.

    Record rows come first (``options.methods`` or every method in the cells), then,
    with ``options.with_paper``, the published rows of ``spec`` (their averages as
    printed). Attributes (e.g. the ablation's NAT/MVS marks) of a record row are those
    of the spec's row for the same method. With ``extra_datasets``, a registered
    dataset of the cells that ``spec`` does not print gets columns after the paper's
    (``extra_datasets.py``); else it is only named in the notes.
    """
    cells = check_cells(cells)
    columns = table_columns(spec)
    extra: tuple[TableColumn, ...] = ()
    if extra_datasets:
        extra = extra_dataset_columns(columns, cells["dataset"])
        columns += extra
    lookup = {(r.method, r.dataset, r.metric): Cell(float(r.value), r.state)
              for r in cells.itertuples(index=False)}
    known = load_methods(spec.path.parent)
    def display_of(method: str) -> str:
        if options.display and method in options.display:
            return options.display[method]
        return known[method].display if method in known else method

    methods = (list(options.methods) if options.methods is not None
               else _default_methods(spec, cells))
    rows = []
    for method in methods:
        spec_row = spec.row(method)
        display = (display_of(method) + (ORACLE_MARK if method in options.oracles else "")
                   + (SENSOR_MARK if method in options.sensor_depth else ""))
        if options.attributes is not None:
            attributes = options.attributes.get(method, {})
        else:
            attributes = spec_row.attributes if spec_row else {}
        rows.append(_record_row(method, display, columns, lookup, attributes,
                                options.overlap.get(method), options.exclude_overlap))
    if options.with_paper:
        rows += [_paper_row(spec, i, display_of(r.method)) for i, r in enumerate(spec.rows)]
    ranked = _unrank_reduced(rank_rows(rows, columns, options.rank_sources))
    notes = _notes(spec, columns, options) + _overlap_notes(ranked, columns, options)
    notes += [f"{display_of(m)}{ORACLE_MARK}: uses an {what}, not a model: it bounds what the "
              "method can do with such a prior." for m, what in options.oracles.items() if m in methods]
    notes += [f"{display_of(m)}{SENSOR_MARK}: its depth prior is the dataset's own depth images "
              "(an RGB-D sensor), unchanged: a real measurement with real noise, privileged input "
              "that a monocular method does not have; not an ORACLE." for m in sorted(options.sensor_depth)
              if m in methods]
    extra_note = extra_dataset_note(extra)
    if extra_note:
        notes.append(extra_note)
    shown = {c.key for c in columns} | {k for c in columns for k in c.mean_of}
    hidden = sorted(set(cells.loc[cells["method"].isin(methods), "dataset"]) - shown)
    if hidden:
        notes.append(f"Not in this layout, so not shown: datasets {', '.join(hidden)}.")
    return Table(name, spec.title, caption, columns, ranked, spec.attribute_columns,
                 tuple(notes), dict(options.provenance))
