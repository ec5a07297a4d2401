"""The RoMeO paper's published tables, read from configs/paper/*.yaml and validated.

Two kinds of table file:

- dataset tables (``vo_main``, ``slam_main``, ``ablation``, ``efficiency``,
  ``depth_compare``): ``columns`` (a dataset key, or a mean column with ``mean_of``) and
  ``rows`` of printed cells;
- per-sequence tables (``per_sequence_<dataset>``): ``sequences`` (the printed header
  mapped to the project's sequence names) and ``parts`` (``vo`` and ``slam``), each with
  rows of per-sequence cells and the paper's ``average``. Each part is one table,
  named ``per_sequence_<dataset>.<part>``.

A printed cell is ``"a/b"`` (one number per metric of its column, e.g. RTE/ATE) or
``"--"`` (the paper's mark for a method that lost track). Cells stay strings in the
files so the printed precision is kept: it bounds the rounding when the paper's numbers
are recomputed from each other (``harness.tables.consistency``).

Every error names the file, the line and the key path, and says what was expected.
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from romeo_harness.core.config import REPO_ROOT
from romeo_harness.core.errors import HarnessError

if TYPE_CHECKING:
    import pandas as pd

logger = logging.getLogger(__name__)

PAPER_DIR = REPO_ROOT / "configs" / "paper"
METHODS_FILE = "methods.yaml"
DISCREPANCIES_FILE = "discrepancies.yaml"
# The paper's six benchmarks, in its column order; the same keys as configs/datasets/.
DATASET_KEYS = ("kitti", "four_seasons", "cambridge", "euroc", "eth3d", "tum_rgbd")
METRICS = ("rte", "ate", "fps")
LOST = "--"
PART_NAMES = ("vo", "slam")
# The columns of a per-sequence record, as harness.store.summarize gives them.
RECORD_METRIC_COLUMNS = {"rte": "rte_rmse_m", "ate": "ate_rmse_m", "fps": "fps"}
RECORD_COLUMNS = ("method", "dataset", "sequence", "n_trials", "n_ok", "status",
                  *RECORD_METRIC_COLUMNS.values())
FRAME_COLUMNS = ("table", "label", "method", "display", "dataset", "sequence",
                 "paper_sequence", "level", "metric", "value", "lost", "decimals", "unit",
                 "file", "line")

_NUMBER = re.compile(r"\d+(?:\.\d+)?")
_KEY = re.compile(r"[a-z0-9][a-z0-9_]*")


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


# --------------------------------------------------------------------------- YAML with lines


class YamlDocument:
    """A YAML file with the line of every key path, for errors that point at the line."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise PaperTableError(f"{path}: missing") from None
        try:
            node = yaml.compose(text, Loader=yaml.SafeLoader)
            self.data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"{path}:{mark.line + 1}" if mark is not None else f"{path}"
            raise PaperTableError(f"{where}: not valid YAML ({exc})") from None
        self.lines: dict[tuple, int] = {}
        if node is not None:
            self._index(node, ())

    def _index(self, node: yaml.Node, path: tuple) -> None:
        self.lines[path] = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            seen: set[str] = set()
            for key_node, value_node in node.value:
                key = str(key_node.value)
                if key in seen:
                    raise PaperTableError(
                        f"{self.path}:{key_node.start_mark.line + 1}: {_dotted((*path, key))}: "
                        "duplicate key; each key may appear once"
                    )
                seen.add(key)
                self._index(value_node, (*path, key))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                self._index(item, (*path, i))

    def line(self, path: tuple) -> int | None:
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path)

    def error(self, path: tuple, message: str) -> PaperTableError:
        line = self.line(path)
        where = f"{self.path}:{line}" if line is not None else str(self.path)
        return PaperTableError(f"{where}: {_dotted(path) or '<top level>'}: {message}")


def _dotted(path: Iterable) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def expect_mapping(doc: YamlDocument, value: Any, path: tuple, required: Sequence[str],
                   optional: Sequence[str] = ()) -> Mapping[str, Any]:
    """``value`` if it is a mapping with all ``required`` keys and no others than
    ``optional``; else an error naming the file, line and key path."""
    if not isinstance(value, Mapping):
        raise doc.error(path, f"expected a mapping with keys {list(required)}, got {value!r}")
    missing = [k for k in required if k not in value]
    if missing:
        raise doc.error(path, f"missing key(s) {missing}; expected {list(required)}"
                        + (f" and optionally {list(optional)}" if optional else ""))
    unknown = [k for k in value if k not in (*required, *optional)]
    if unknown:
        raise doc.error((*path, unknown[0]), f"unknown key {unknown[0]!r}; expected only "
                        f"{list(required) + list(optional)}")
    return value


def _text(doc: YamlDocument, value: Any, path: tuple, nullable: bool = False) -> str | None:
    if value is None and nullable:
        return None
    if not isinstance(value, str) or not value.strip():
        raise doc.error(path, f"expected a non-empty string{' or null' if nullable else ''}, "
                        f"got {value!r}")
    return value


def _key(doc: YamlDocument, value: Any, path: tuple) -> str:
    if not isinstance(value, str) or not _KEY.fullmatch(value):
        raise doc.error(path, f"expected a lowercase snake_case key, got {value!r}")
    return value


def _list(doc: YamlDocument, value: Any, path: tuple, what: str) -> list:
    if not isinstance(value, list) or not value:
        raise doc.error(path, f"expected a non-empty list of {what}, got {value!r}")
    return value


def _metric_list(doc: YamlDocument, value: Any, path: tuple) -> tuple[str, ...]:
    items = _list(doc, value, path, f"metrics from {list(METRICS)}")
    for i, m in enumerate(items):
        if m not in METRICS:
            raise doc.error((*path, i), f"expected a metric from {list(METRICS)}, got {m!r}")
    if len(set(items)) != len(items):
        raise doc.error(path, f"metrics repeat in {items}")
    return tuple(items)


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


# --------------------------------------------------------------------------- methods


def load_methods(directory: Path | str = PAPER_DIR) -> dict[str, MethodInfo]:
    """Method key -> display name and system, from ``methods.yaml``."""
    doc = YamlDocument(Path(directory) / METHODS_FILE)
    top = expect_mapping(doc, doc.data, (), ["methods"])
    if not isinstance(top["methods"], Mapping) or not top["methods"]:
        raise doc.error(("methods",), "expected a mapping of method key -> {display, system}")
    out = {}
    for key, entry in top["methods"].items():
        path = ("methods", key)
        _key(doc, key, path)
        entry = expect_mapping(doc, entry, path, ["display", "system"], ["note", "same_as"])
        system = entry["system"]
        if system not in PART_NAMES:
            raise doc.error((*path, "system"),
                            f"expected one of {list(PART_NAMES)}, got {system!r}")
        same_as = entry.get("same_as")
        if same_as is not None and (same_as not in top["methods"] or same_as == key):
            raise doc.error((*path, "same_as"), f"expected another method key of this file, "
                            f"got {same_as!r}")
        out[key] = MethodInfo(key, _text(doc, entry["display"], (*path, "display")), system,
                              entry.get("note") or "", same_as)
    return out


# --------------------------------------------------------------------------- table files


def _source(doc: YamlDocument, value: Any, path: tuple, label_required: bool) -> Mapping[str, Any]:
    keys = ["label", "title", "caption"] if label_required else ["title", "caption"]
    src = expect_mapping(doc, value, path, keys)
    for k in keys:
        _text(doc, src[k], (*path, k))
    return src


def _units(doc: YamlDocument, value: Any, path: tuple, metrics: Iterable[str]) -> dict[str, str]:
    if not isinstance(value, Mapping):
        raise doc.error(path, f"expected a mapping metric -> unit, got {value!r}")
    for m in metrics:
        if m not in value:
            raise doc.error(path, f"no unit for metric {m!r}")
    for m, unit in value.items():
        if m not in METRICS:
            raise doc.error((*path, m), f"expected a metric from {list(METRICS)}, got {m!r}")
        _text(doc, unit, (*path, m))
    return dict(value)


def _row(doc: YamlDocument, value: Any, path: tuple, columns: Sequence[PaperColumn],
         methods: Mapping[str, MethodInfo], attribute_keys: Sequence[str] | None,
         extra_cell: str | None = None) -> PaperRow:
    required = ["method", "display", "cells"] + ([extra_cell] if extra_cell else [])
    row = expect_mapping(doc, value, path, required, ["attributes"])
    method = _key(doc, row["method"], (*path, "method"))
    if method not in methods:
        raise doc.error((*path, "method"), f"unknown method {method!r}; expected a key of "
                        f"{METHODS_FILE} ({', '.join(sorted(methods))})")
    display = _text(doc, row["display"], (*path, "display"))
    texts = row["cells"]
    n_cells = len(columns) - (1 if extra_cell else 0)
    if not isinstance(texts, list) or len(texts) != n_cells:
        got = len(texts) if isinstance(texts, list) else repr(texts)
        raise doc.error((*path, "cells"), f"expected a list of {n_cells} cells (one per column: "
                        f"{', '.join(c.label for c in columns[:n_cells])}), got {got}")
    texts = [*texts, row[extra_cell]] if extra_cell else texts
    cells = []
    for i, (text, column) in enumerate(zip(texts, columns)):
        cell_path = (*path, "cells", i) if i < n_cells else (*path, extra_cell)
        try:
            cells.append(parse_cell(text, len(column.metrics),
                                    where=f"column {column.label!r} ({'/'.join(column.metrics)})"))
        except PaperTableError as exc:
            raise doc.error(cell_path, str(exc)) from None
    attributes = row.get("attributes") or {}
    if not isinstance(attributes, Mapping):
        raise doc.error((*path, "attributes"), f"expected a mapping, got {attributes!r}")
    if attribute_keys is not None and sorted(attributes) != sorted(attribute_keys):
        raise doc.error((*path, "attributes"), f"expected exactly the keys {list(attribute_keys)} "
                        f"(the table's attribute_columns), got {list(attributes)}")
    for k, v in attributes.items():
        if not (v is None or isinstance(v, (str, bool, int, float))):
            raise doc.error((*path, "attributes", k), f"expected a scalar, got {v!r}")
    return PaperRow(method, display, tuple(cells), dict(attributes), doc.line(path) or 0)


def _rows(doc: YamlDocument, value: Any, path: tuple, columns: Sequence[PaperColumn],
          methods: Mapping[str, MethodInfo], attribute_keys: Sequence[str] | None,
          extra_cell: str | None = None) -> tuple[PaperRow, ...]:
    rows = []
    for i, item in enumerate(_list(doc, value, path, "rows")):
        row = _row(doc, item, (*path, i), columns, methods, attribute_keys, extra_cell)
        if any(r.method == row.method for r in rows):
            raise doc.error((*path, i, "method"), f"method {row.method!r} has two rows")
        rows.append(row)
    return tuple(rows)


def _columns(doc: YamlDocument, value: Any, path: tuple) -> tuple[PaperColumn, ...]:
    columns: list[PaperColumn] = []
    seen: set[tuple[str, str]] = set()
    for i, item in enumerate(_list(doc, value, path, "columns")):
        cpath = (*path, i)
        col = expect_mapping(doc, item, cpath, ["key", "label", "metrics"], ["group", "mean_of"])
        key = _key(doc, col["key"], (*cpath, "key"))
        metrics = _metric_list(doc, col["metrics"], (*cpath, "metrics"))
        mean_of: tuple[str, ...] = ()
        if "mean_of" in col:
            mean_of = tuple(_list(doc, col["mean_of"], (*cpath, "mean_of"), "column keys"))
            if key in DATASET_KEYS:
                raise doc.error((*cpath, "key"), f"a mean column needs its own key, not the "
                                f"dataset key {key!r}")
            for j, member in enumerate(mean_of):
                known = {(c.key, m) for c in columns if not c.mean_of for m in c.metrics}
                missing = [m for m in metrics if (member, m) not in known]
                if missing:
                    raise doc.error((*cpath, "mean_of", j), f"expected a dataset column listed "
                                    f"before this one with metrics {list(metrics)}, got {member!r}")
        elif key not in DATASET_KEYS:
            raise doc.error((*cpath, "key"), f"expected a dataset key {list(DATASET_KEYS)} "
                            f"(or mean_of for an average column), got {key!r}")
        for m in metrics:
            if (key, m) in seen:
                raise doc.error(cpath, f"column {key!r} metric {m!r} appears twice")
            seen.add((key, m))
        group = _text(doc, col.get("group"), (*cpath, "group"), nullable=True)
        columns.append(PaperColumn(key, _text(doc, col["label"], (*cpath, "label")), metrics,
                                   group, mean_of))
    return tuple(columns)


def _dataset_table(doc: YamlDocument, methods: Mapping[str, MethodInfo]) -> PaperTable:
    top = expect_mapping(doc, doc.data, (), ["name", "source", "units", "columns", "rows"],
                         ["attribute_columns"])
    name = _check_name(doc, top["name"])
    src = _source(doc, top["source"], ("source",), label_required=True)
    columns = _columns(doc, top["columns"], ("columns",))
    units = _units(doc, top["units"], ("units",), {m for c in columns for m in c.metrics})
    attribute_columns: tuple[tuple[str, str], ...] = ()
    attribute_keys = None
    if "attribute_columns" in top:
        items = _list(doc, top["attribute_columns"], ("attribute_columns",), "{key, label}")
        pairs = []
        for i, item in enumerate(items):
            entry = expect_mapping(doc, item, ("attribute_columns", i), ["key", "label"])
            pairs.append((_key(doc, entry["key"], ("attribute_columns", i, "key")),
                          _text(doc, entry["label"], ("attribute_columns", i, "label"))))
        attribute_columns = tuple(pairs)
        attribute_keys = [k for k, _ in pairs]
    rows = _rows(doc, top["rows"], ("rows",), columns, methods, attribute_keys)
    return PaperTable(name, doc.path, src["label"], src["title"], src["caption"], units,
                      columns, rows, attribute_columns)


def _sequence_tables(doc: YamlDocument, methods: Mapping[str, MethodInfo]) -> list[PaperTable]:
    top = expect_mapping(doc, doc.data, (),
                         ["name", "dataset", "source", "units", "metrics", "sequences", "parts"],
                         ["notes"])
    name = _check_name(doc, top["name"])
    dataset = top["dataset"]
    if dataset not in DATASET_KEYS:
        raise doc.error(("dataset",), f"expected one of {list(DATASET_KEYS)}, got {dataset!r}")
    if name != f"per_sequence_{dataset}":
        raise doc.error(("name",), f"expected per_sequence_{dataset} for dataset {dataset!r}")
    src = _source(doc, top["source"], ("source",), label_required=False)
    metrics = _metric_list(doc, top["metrics"], ("metrics",))
    units = _units(doc, top["units"], ("units",), metrics)
    columns = []
    for i, item in enumerate(_list(doc, top["sequences"], ("sequences",), "{paper, sequence}")):
        entry = expect_mapping(doc, item, ("sequences", i), ["paper", "sequence"])
        paper = _text(doc, entry["paper"], ("sequences", i, "paper"))
        sequence = _text(doc, entry["sequence"], ("sequences", i, "sequence"))
        if sequence == "average" or any(c.key == sequence for c in columns):
            raise doc.error(("sequences", i, "sequence"), f"sequence {sequence!r} appears twice "
                            "(\"average\" is the average column's name)")
        columns.append(PaperColumn(sequence, paper, metrics, paper=paper))
    average = PaperColumn("average", "average", metrics, mean_of=tuple(c.key for c in columns))
    notes = ()
    if "notes" in top:
        items = _list(doc, top["notes"], ("notes",), "strings")
        notes = tuple(_text(doc, n, ("notes", i)) for i, n in enumerate(items))
    tables = []
    for i, item in enumerate(_list(doc, top["parts"], ("parts",), "parts (vo, slam)")):
        ppath = ("parts", i)
        part = expect_mapping(doc, item, ppath, ["name", "label", "header", "rows"],
                              ["printed_sequences"])
        if part["name"] not in PART_NAMES or any(t.name.endswith(f".{part['name']}")
                                                 for t in tables):
            raise doc.error((*ppath, "name"), f"expected one of {list(PART_NAMES)}, each once, "
                            f"got {part['name']!r}")
        label = _text(doc, part["label"], (*ppath, "label"), nullable=True)
        header = _text(doc, part["header"], (*ppath, "header"))
        printed = part.get("printed_sequences")
        if printed is not None and (not isinstance(printed, list) or len(printed) != len(columns)):
            raise doc.error((*ppath, "printed_sequences"), f"expected {len(columns)} headers")
        rows = _rows(doc, part["rows"], (*ppath, "rows"), [*columns, average], methods, None,
                     extra_cell="average")
        for j, row in enumerate(rows):
            if methods[row.method].system != part["name"]:
                raise doc.error((*ppath, "rows", j, "method"),
                                f"{row.method!r} is a {methods[row.method].system} method in "
                                f"{METHODS_FILE}; expected a {part['name']} method here")
        tables.append(PaperTable(
            f"{name}.{part['name']}", doc.path, label, src["title"], src["caption"], units,
            (*columns, average), rows, dataset=dataset, notes=notes,
            metadata={"header": header, "printed_sequences": printed},
        ))
    return tables


def _check_name(doc: YamlDocument, name: Any) -> str:
    if name != doc.path.stem:
        raise doc.error(("name",), f"expected the file's stem {doc.path.stem!r}, got {name!r}")
    return name


def _table_files(directory: Path) -> list[Path]:
    files = sorted(p for p in directory.glob("*.yaml")
                   if p.name not in (METHODS_FILE, DISCREPANCIES_FILE))
    if not files:
        raise PaperTableError(f"{directory}: no table files (*.yaml besides {METHODS_FILE})")
    return files


def _load_file(path: Path, methods: Mapping[str, MethodInfo]) -> list[PaperTable]:
    doc = YamlDocument(path)
    if isinstance(doc.data, Mapping) and "parts" in doc.data:
        return _sequence_tables(doc, methods)
    if isinstance(doc.data, Mapping) and "columns" in doc.data:
        return [_dataset_table(doc, methods)]
    raise doc.error((), "expected a table file: a mapping with `columns` and `rows` "
                    "(dataset table) or `sequences` and `parts` (per-sequence table)")


def load_paper_tables(directory: Path | str = PAPER_DIR) -> dict[str, PaperTable]:
    """Every table of ``directory`` by name (per-sequence files give ``<name>.vo``/``.slam``)."""
    directory = Path(directory)
    methods = load_methods(directory)
    return {t.name: t for path in _table_files(directory) for t in _load_file(path, methods)}


def load_paper_table(name: str, directory: Path | str = PAPER_DIR) -> PaperTable:
    """One table by name, e.g. ``vo_main`` or ``per_sequence_kitti.vo`` (reads its file only)."""
    directory = Path(directory)
    path = directory / f"{name.split('.')[0]}.yaml"
    if path.name in (METHODS_FILE, DISCREPANCIES_FILE) or not path.is_file():
        have = sorted(t.name for p in _table_files(directory)
                      for t in _load_file(p, load_methods(directory)))
        raise PaperTableError(f"{directory}: no table {name!r}; have {have}")
    tables = {t.name: t for t in _load_file(path, load_methods(directory))}
    if name not in tables:
        raise PaperTableError(f"{path}: no table {name!r}; have {sorted(tables)}")
    return tables[name]


# --------------------------------------------------------------------------- tidy frame


def published_frame(tables: Mapping[str, PaperTable] | None = None) -> "pd.DataFrame":
    """Every published number, one row per (table, method, column, metric).

    Columns: ``table``, ``label`` (the .tex label), ``method``, ``display``, ``dataset``
    (a dataset key, or a mean column's key such as ``outdoor``), ``sequence`` (per-sequence
    cells only, else None), ``paper_sequence`` (its printed header), ``level``
    (``sequence`` | ``dataset`` | ``group``), ``metric`` (rte/ate/fps), ``value`` (float,
    NaN where lost), ``lost`` (bool), ``decimals`` (printed), ``unit``, ``file``, ``line``.
    """
    import pandas as pd

    tables = load_paper_tables() if tables is None else tables
    rows = []
    for table in tables.values():
        for row in table.rows:
            for column, cell in zip(table.columns, row.cells):
                if table.per_sequence:
                    dataset = table.dataset
                    sequence = None if column.mean_of else column.key
                    level = "dataset" if column.mean_of else "sequence"
                else:
                    dataset, sequence = column.key, None
                    level = "group" if column.mean_of else "dataset"
                for metric, value, decimals in zip(column.metrics, cell.values, cell.decimals):
                    rows.append({
                        "table": table.name, "label": table.label, "method": row.method,
                        "display": row.display, "dataset": dataset, "sequence": sequence,
                        "paper_sequence": column.paper if sequence is not None else None,
                        "level": level, "metric": metric, "value": value, "lost": cell.lost,
                        "decimals": decimals, "unit": table.units[metric],
                        "file": table.path.name, "line": row.line,
                    })
    return pd.DataFrame(rows, columns=list(FRAME_COLUMNS))


def records_from_frame(frame: "pd.DataFrame") -> "pd.DataFrame":
    """Per-sequence records (the shape of ``harness.store.summarize``) from the frame's
    sequence-level rows: status ``lost`` where the paper prints ``--``, else ``ok``."""
    import numpy as np
    import pandas as pd

    seq = frame[frame["level"] == "sequence"]
    out = []
    for (method, dataset, sequence), group in seq.groupby(["method", "dataset", "sequence"],
                                                          sort=False):
        tables = group["table"].unique()
        if len(tables) > 1:
            raise PaperTableError(f"{method} on {dataset}/{sequence} is published in several "
                                  f"tables ({', '.join(tables)}); expected one")
        lost = bool(group["lost"].any())
        record = {"method": method, "dataset": dataset, "sequence": sequence, "n_trials": 1,
                  "n_ok": 0 if lost else 1, "status": "lost" if lost else "ok"}
        values = dict(zip(group["metric"], group["value"]))
        for metric, column in RECORD_METRIC_COLUMNS.items():
            record[column] = float(values.get(metric, np.nan))
        out.append(record)
    return pd.DataFrame(out, columns=list(RECORD_COLUMNS))


def paper_records(directory: Path | str = PAPER_DIR) -> "pd.DataFrame":
    """The paper's per-sequence numbers (appendix tables) as per-sequence records.

    The same columns as :func:`harness.store.summarize` gives for the harness's own
    results (``method, dataset, sequence, n_trials, n_ok, status, rte_rmse_m,
    ate_rmse_m, fps``), so every table builder takes either. FPS is not published per
    sequence (NaN).
    """
    return records_from_frame(published_frame(load_paper_tables(directory)))
