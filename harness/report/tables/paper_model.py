"""What a published table is: its columns, rows and printed cells (configs/paper).

A printed cell is ``"a/b"`` (one number per metric of its column, e.g. RTE/ATE) or
``"--"`` (the paper's mark for a method that lost track). Cells stay strings in the
files so the printed precision is kept: it bounds the rounding when the paper's numbers
are recomputed from each other (``consistency``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from romeo_harness.core.errors import HarnessError

METRICS = ("rte", "ate", "fps")
LOST = "--"
PART_NAMES = ("vo", "slam")

_NUMBER = re.compile(r"\d+(?:\.\d+)?")


class PaperTableError(HarnessError):
    """A configs/paper file is unreadable or does not follow its schema."""


# --------------------------------------------------------------------------- data classes


@dataclass(frozen=True)
class MethodInfo:
    """One method key of configs/paper/methods.yaml."""

    key: str
    display: str
    system: str  # "vo" or "slam"
    note: str = ""
    same_as: str | None = None  # a method whose published numbers these are


@dataclass(frozen=True)
class PrintedCell:
    """One printed cell: its text, the numbers (NaN where lost) and their decimals."""

    text: str
    values: tuple[float, ...]
    decimals: tuple[int, ...]
    lost: bool


@dataclass(frozen=True)
class PaperColumn:
    """A printed column: a dataset (or sequence) key, or a mean over other columns."""

    key: str
    label: str
    metrics: tuple[str, ...]
    group: str | None = None
    mean_of: tuple[str, ...] = ()
    paper: str | None = None  # the header as printed, where it differs from ``label``


@dataclass(frozen=True)
class PaperRow:
    method: str
    display: str  # the row label exactly as the .tex prints it
    cells: tuple[PrintedCell, ...]  # one per column of the table
    attributes: Mapping[str, Any]
    line: int


@dataclass(frozen=True)
class PaperTable:
    """One published table (a per-sequence file gives two: its vo and slam parts)."""

    name: str
    path: Path
    label: str | None
    title: str
    caption: str
    units: Mapping[str, str]
    columns: tuple[PaperColumn, ...]
    rows: tuple[PaperRow, ...]
    attribute_columns: tuple[tuple[str, str], ...] = ()
    dataset: str | None = None  # per-sequence tables: the dataset; else None
    notes: tuple[str, ...] = ()
    metadata: Mapping[str, Any] = field(default_factory=dict)

    @property
    def per_sequence(self) -> bool:
        return self.dataset is not None

    def row(self, method: str) -> PaperRow | None:
        return next((r for r in self.rows if r.method == method), None)

    def methods(self) -> list[str]:
        return [r.method for r in self.rows]

    def metrics(self) -> list[str]:
        return list(dict.fromkeys(m for c in self.columns for m in c.metrics))


def parse_cell(text: Any, n_values: int, where: str = "cell") -> PrintedCell:
    """Parse one printed cell: ``"--"`` or ``n_values`` numbers joined by ``/``.

    >>> parse_cell("2.71/3.81", 2).values
    (2.71, 3.81)
    >>> parse_cell("--", 2).lost
    True
    """
    if not isinstance(text, str):
        raise PaperTableError(f"{where}: expected a quoted string such as \"2.71/3.81\" or "
                              f"\"--\", got {text!r}")
    if text == LOST:
        return PrintedCell(text, (math.nan,) * n_values, (0,) * n_values, True)
    parts = text.split("/")
    if len(parts) != n_values or not all(_NUMBER.fullmatch(p) for p in parts):
        shape = "/".join(["<number>"] * n_values)
        raise PaperTableError(f"{where}: expected \"{shape}\" (digits and one decimal point "
                              f"per number) or \"{LOST}\", got {text!r}")
    decimals = tuple(len(p.split(".")[1]) if "." in p else 0 for p in parts)
    return PrintedCell(text, tuple(float(p) for p in parts), decimals, False)

