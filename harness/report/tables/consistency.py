"""Do the paper's numbers follow from each other? Four checks over configs/paper:

- ``appendix_average``: each appendix row's printed ``average`` against the mean of its
  printed sequences (and ``--`` exactly when a sequence is ``--``);
- ``main_from_appendix``: the main VO and SLAM tables against the same tables *built*
  by :mod:`romeo_harness.report.tables.vo_table` from the appendix's per-sequence numbers (dataset
  cells, outdoor and indoor averages, and the ``--`` cells);
- ``group_mean``: each printed mean column (Avg error, the ablation's Mean) against the
  mean of the same row's printed dataset cells;
- ``cross_table``: a method's number for a dataset printed in two tables (e.g. DROID-VO
  on KITTI in the VO, ablation, efficiency and depth tables) must be the same.

"Within rounding": a printed number p with d decimals stands for [p - h, p + h],
h = 0.5 * 10**-d, and a mean of printed numbers is off by at most the mean of their h.
So a published mean agrees with one recomputed from printed inputs when
``|published - recomputed| <= h(published) + mean(h(inputs))`` (0.01 for two-decimal
cells, 0.001 for three-decimal ones). Cells beyond that are *discrepancies*; the known
ones are listed in configs/paper/discrepancies.yaml, and the tests assert that list.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from romeo_harness.report.tables.layout import TableOptions
from romeo_harness.report.tables.model import Table
from romeo_harness.report.tables.paper_model import MethodInfo, PaperTable
from romeo_harness.report.tables.paper_records import published_frame, records_from_frame
from romeo_harness.report.tables.paper_yaml import YamlDocument, expect_mapping
from romeo_harness.report.tables.published import (
    DISCREPANCIES_FILE,
    PAPER_DIR,
    load_methods,
    load_paper_tables,
)
from romeo_harness.report.tables.vo_table import (
    SLAM_SPEC,
    VO_SPEC,
    build_slam_table,
    build_vo_table,
)

CHECKS = ("appendix_average", "main_from_appendix", "group_mean", "cross_table")
EPS = 1e-9  # float noise in sums of printed decimals
ROUND = 4  # decimals a discrepancy's values are compared and stored with


@dataclass(frozen=True, order=True)
class Discrepancy:
    """One cell where two of the paper's numbers disagree beyond rounding.

    ``published`` is the printed value, ``regenerated`` the value recomputed from the
    paper's other numbers (for ``cross_table``: the same cell in the second table); NaN
    stands for ``--``.
    """

    check: str
    table: str
    method: str
    column: str
    metric: str
    published: float
    regenerated: float

    def key(self) -> tuple[str, str, str, str, str]:
        return (self.check, self.table, self.method, self.column, self.metric)

    def rounded(self) -> tuple:
        def r(x: float) -> float | None:
            return None if math.isnan(x) else round(float(x), ROUND)

        return (*self.key(), r(self.published), r(self.regenerated))

    def describe(self) -> str:
        def fmt(x: float) -> str:
            return "--" if math.isnan(x) else f"{x:.{ROUND}f}".rstrip("0").rstrip(".")

        second = "other table" if self.check == "cross_table" else "recomputed"
        return (f"{self.check}: {self.table} {self.method} {self.column} {self.metric}: "
                f"published {fmt(self.published)}, {second} {fmt(self.regenerated)}")


def half_unit(decimals: int | float) -> float:
    """Half a unit in the last printed digit.

    >>> half_unit(2)
    0.005
    """
    return 0.5 * 10.0 ** -int(decimals)


def within_rounding(published: float, published_decimals: int, recomputed: float,
                    recomputed_bound: float) -> bool:
    """True when a printed value and a value recomputed from printed inputs agree.

    >>> within_rounding(7.45, 2, 7.4557, 0.0035)
    True
    >>> within_rounding(35.52, 2, 35.5053, 0.0035)
    False
    """
    return abs(published - recomputed) <= half_unit(published_decimals) + recomputed_bound + EPS


def _compare(check: str, table: str, method: str, column: str, metric: str,
             published: float, lost: bool, decimals: int, recomputed: float,
             recomputed_lost: bool, bound: float) -> Discrepancy | None:
    if lost or recomputed_lost:
        if lost == recomputed_lost:
            return None
        return Discrepancy(check, table, method, column, metric,
                           math.nan if lost else published,
                           math.nan if recomputed_lost else recomputed)
    if within_rounding(published, decimals, recomputed, bound):
        return None
    return Discrepancy(check, table, method, column, metric, published, recomputed)


# --------------------------------------------------------------------------- the checks


def appendix_average_discrepancies(tables: Mapping[str, PaperTable]) -> list[Discrepancy]:
    """Appendix rows whose printed average does not follow from their sequences."""
    out = []
    for table in tables.values():
        if not table.per_sequence:
            continue
        for row in table.rows:
            *sequences, average = row.cells
            for j, metric in enumerate(table.columns[-1].metrics):
                lost = any(c.lost for c in sequences)
                mean = math.nan if lost else float(np.mean([c.values[j] for c in sequences]))
                bounds = [half_unit(c.decimals[j]) for c in sequences]
                bound = 0.0 if lost else float(np.mean(bounds))
                found = _compare("appendix_average", table.name, row.method, "average", metric,
                                 average.values[j], average.lost, average.decimals[j], mean,
                                 lost, bound)
                if found:
                    out.append(found)
    return out


def group_mean_discrepancies(tables: Mapping[str, PaperTable]) -> list[Discrepancy]:
    """Printed mean columns that do not follow from the same row's printed cells."""
    out = []
    for table in tables.values():
        if table.per_sequence:
            continue
        index = {(c.key, m): (i, j) for i, c in enumerate(table.columns)
                 for j, m in enumerate(c.metrics)}
        for row in table.rows:
            for i, column in enumerate(table.columns):
                if not column.mean_of:
                    continue
                for j, metric in enumerate(column.metrics):
                    members = [row.cells[index[(k, metric)][0]] for k in column.mean_of]
                    slots = [index[(k, metric)][1] for k in column.mean_of]
                    lost = any(c.lost for c in members)
                    values = [c.values[s] for c, s in zip(members, slots)]
                    bounds = [half_unit(c.decimals[s]) for c, s in zip(members, slots)]
                    cell = row.cells[i]
                    found = _compare("group_mean", table.name, row.method, column.key, metric,
                                     cell.values[j], cell.lost, cell.decimals[j],
                                     math.nan if lost else float(np.mean(values)), lost,
                                     0.0 if lost else float(np.mean(bounds)))
                    if found:
                        out.append(found)
    return out


def _appendix_sequences(tables: Mapping[str, PaperTable]) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for table in tables.values():
        if table.per_sequence:
            out[table.dataset] = [c.key for c in table.columns if not c.mean_of]
    return out


def regenerate_main_tables(tables: Mapping[str, PaperTable],
                           directory: Path | str = PAPER_DIR) -> dict[str, tuple[Table, Table]]:
    """The main VO and SLAM tables built from the appendix's per-sequence numbers, each
    with its rounding bounds (the same builder run on the half-units of the inputs:
    a mean's bound is the mean of its inputs' bounds)."""
    frame = published_frame(tables)
    records = records_from_frame(frame)
    half = frame.assign(value=[math.nan if lost else half_unit(d)
                               for lost, d in zip(frame["lost"], frame["decimals"])])
    bounds = records_from_frame(half)
    sequences = _appendix_sequences(tables)
    out = {}
    for spec_name, build in ((VO_SPEC, build_vo_table), (SLAM_SPEC, build_slam_table)):
        options = TableOptions(methods=tables[spec_name].methods())
        out[spec_name] = (build(records, options, sequences, str(directory)),
                          build(bounds, options, sequences, str(directory)))
    return out


def main_from_appendix_discrepancies(tables: Mapping[str, PaperTable],
                                     directory: Path | str = PAPER_DIR) -> list[Discrepancy]:
    """Main-table cells (dataset cells and averages) that the builder does not reproduce
    from the appendix within rounding, or whose ``--`` differs."""
    out = []
    for spec_name, (built, bounds) in regenerate_main_tables(tables, directory).items():
        spec = tables[spec_name]
        for row in spec.rows:
            ours, bound_row = built.row(row.method), bounds.row(row.method)
            for column, cell in zip(spec.columns, row.cells):
                for j, metric in enumerate(column.metrics):
                    mine = ours.cell(column.key, metric)
                    found = _compare("main_from_appendix", spec_name, row.method, column.key,
                                     metric, cell.values[j], cell.lost, cell.decimals[j],
                                     mine.value, mine.state != "value",
                                     bound_row.cell(column.key, metric).value)
                    if found:
                        out.append(found)
    return out


def cross_table_discrepancies(frame: pd.DataFrame,
                              methods: Mapping[str, MethodInfo]) -> list[Discrepancy]:
    """The same (method, dataset, metric) printed differently in two tables; a method
    ``same_as`` another counts as that one."""
    out = []
    cells = frame[frame["level"] == "dataset"].sort_values(["table"])
    canonical = cells["method"].map(lambda m: methods[m].same_as or m)
    for (method, dataset, metric), group in cells.groupby([canonical, "dataset", "metric"]):
        first = group.iloc[0]
        for _, other in group.iloc[1:].iterrows():
            same = (first["lost"] and other["lost"]) or (
                not first["lost"] and not other["lost"] and first["value"] == other["value"])
            if not same:
                out.append(Discrepancy("cross_table", f"{first['table']} | {other['table']}",
                                       method, dataset, metric, float(first["value"]),
                                       float(other["value"])))
    return out


def paper_discrepancies(directory: Path | str = PAPER_DIR) -> dict[str, list[Discrepancy]]:
    """Every check's discrepancies, sorted."""
    tables = load_paper_tables(directory)
    found = {
        "appendix_average": appendix_average_discrepancies(tables),
        "main_from_appendix": main_from_appendix_discrepancies(tables, directory),
        "group_mean": group_mean_discrepancies(tables),
        "cross_table": cross_table_discrepancies(published_frame(tables),
                                                 load_methods(directory)),
    }
    return {check: sorted(found[check]) for check in CHECKS}


# --------------------------------------------------------------------------- the known list


def load_known_discrepancies(path: Path | str = PAPER_DIR / DISCREPANCIES_FILE
                             ) -> dict[str, list[Discrepancy]]:
    """The listed discrepancies, by check (``published`` / ``regenerated`` null = ``--``)."""
    doc = YamlDocument(Path(path))
    top = expect_mapping(doc, doc.data, (), ["rule", "checks"])
    checks = expect_mapping(doc, top["checks"], ("checks",), list(CHECKS))
    out: dict[str, list[Discrepancy]] = {}
    fields = ["table", "method", "column", "metric", "published", "regenerated"]
    for check in CHECKS:
        items = checks[check] or []
        if not isinstance(items, list):
            raise doc.error(("checks", check),
                            f"expected a list of {fields} entries, got {items!r}")
        entries = []
        for i, item in enumerate(items):
            path_i = ("checks", check, i)
            entry = expect_mapping(doc, item, path_i, fields, ["note"])
            values = []
            for name in ("published", "regenerated"):
                value = entry[name]
                if value is not None and not isinstance(value, (int, float)):
                    raise doc.error((*path_i, name),
                                    f"expected a number or null (--), got {value!r}")
                values.append(math.nan if value is None else float(value))
            for name in ("table", "method", "column", "metric"):
                if not isinstance(entry[name], str):
                    raise doc.error((*path_i, name), f"expected a string, got {entry[name]!r}")
            entries.append(Discrepancy(check, entry["table"], entry["method"], entry["column"],
                                       entry["metric"], *values))
        out[check] = sorted(entries)
    return out


def compare_with_known(found: Mapping[str, Sequence[Discrepancy]],
                       known: Mapping[str, Sequence[Discrepancy]]) -> list[str]:
    """What differs between found and known discrepancies (empty when they agree)."""
    problems = []
    for check in CHECKS:
        a = {d.rounded() for d in found.get(check, ())}
        b = {d.rounded() for d in known.get(check, ())}
        problems += [f"not listed in {DISCREPANCIES_FILE}: {_describe(check, t, found)}"
                     for t in sorted(a - b, key=str)]
        problems += [f"listed in {DISCREPANCIES_FILE} but not found: {_describe(check, t, known)}"
                     for t in sorted(b - a, key=str)]
    return problems


def _describe(check: str, rounded: tuple, pool: Mapping[str, Iterable[Discrepancy]]) -> str:
    match = next(d for d in pool.get(check, ()) if d.rounded() == rounded)
    return match.describe()


def check_paper(
    directory: Path | str = PAPER_DIR,
) -> tuple[dict[str, list[Discrepancy]], list[str]]:
    """The paper's discrepancies and how they differ from the known list.

    Raises:
        PaperTableError: a configs/paper file is invalid.
    """
    directory = Path(directory)
    found = paper_discrepancies(directory)
    known = load_known_discrepancies(directory / DISCREPANCIES_FILE)
    return found, compare_with_known(found, known)

