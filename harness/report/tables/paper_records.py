"""The published numbers as one tidy frame, and the paper's appendix as per-sequence records.

The records have the shape of the harness's own results (``harness.run.store.summarize``),
so every table builder takes either.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from romeo_harness.report.tables.paper_model import PaperTable, PaperTableError
from romeo_harness.report.tables.published import PAPER_DIR, load_paper_tables

if TYPE_CHECKING:
    import pandas as pd

# The columns of a per-sequence record, as romeo_harness.run.store.summarize gives them.
RECORD_METRIC_COLUMNS = {"rte": "rte_rmse_m", "ate": "ate_rmse_m", "fps": "fps"}
RECORD_COLUMNS = ("method", "dataset", "sequence", "n_trials", "n_ok", "status",
                  *RECORD_METRIC_COLUMNS.values())
FRAME_COLUMNS = ("table", "label", "method", "display", "dataset", "sequence",
                 "paper_sequence", "level", "metric", "value", "lost", "decimals", "unit",
                 "file", "line")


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
    """Per-sequence records (the shape of ``romeo_harness.run.store.summarize``) from the frame's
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

    The same columns as :func:`romeo_harness.run.store.summarize` gives for the harness's own
    results (``method, dataset, sequence, n_trials, n_ok, status, rte_rmse_m,
    ate_rmse_m, fps``), so every table builder takes either. FPS is not published per
    sequence (NaN).
    """
    return records_from_frame(published_frame(load_paper_tables(directory)))
