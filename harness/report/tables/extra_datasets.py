"""Columns for the registered datasets a paper layout does not print (a seventh dataset).

The paper's tables keep their columns (they are data in configs/paper). A dataset the
paper does not evaluate gets a column of its own after them, labelled with the name its
adapter gives (through the run layer's registry): its published rows read ``n/a`` there,
and it joins no average, so the averages stay comparable with the published ones.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from romeo_harness.report.tables.model import TableColumn
from romeo_harness.run.plugins import DATASETS


def extra_dataset_columns(columns: Sequence[TableColumn],
                          datasets: Iterable[str]) -> tuple[TableColumn, ...]:
    """For each registered dataset of ``datasets`` that ``columns`` do not print, in
    registry order, one column per metric group of the layout (efficiency prints
    RTE/ATE and FPS apart), at the layout's decimals for each metric."""
    printed = {c.key for c in columns} | {k for c in columns for k in c.mean_of}
    wanted = set(datasets) - printed
    shapes = list(dict.fromkeys(c.metrics for c in columns if not c.mean_of))
    decimals = {m: max(c.decimals[m] for c in columns if m in c.metrics)
                for shape in shapes for m in shape}
    out = []
    for key in DATASETS.names():
        if key in wanted:
            label = DATASETS.info(key).display_name
            out += [TableColumn(key, label, shape, {m: decimals[m] for m in shape})
                    for shape in shapes]
    return tuple(out)


def extra_dataset_note(extra: Sequence[TableColumn]) -> str | None:
    """The note that says what the extra columns are, or None without any."""
    labels = list(dict.fromkeys(f"{c.label} ({c.key})" for c in extra))
    if not labels:
        return None
    return (f"Not evaluated in the paper: {', '.join(labels)}; no published numbers "
            "(n/a in published rows), and in no average.")
