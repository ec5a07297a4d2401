"""The paper's analysis tables in their own layouts: the ablation (tab:ablation), the
efficiency table (tab:efficiency) and the depth-model comparison (tab:depth_compare).

Each builder takes per-sequence ``records`` (reduced to dataset cells by the paper's
rule) or ready per-dataset ``cells``: the paper publishes no per-sequence numbers for
most rows of these tables, so their own cells (``layout.published_cells``) are how the
mean columns are recomputed from the paper. A dataset's FPS is the mean of its
sequences' FPS (the paper does not say how it aggregates), ``--`` when a run is not ok.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import pandas as pd

from romeo_harness.report.tables.layout import TableOptions, build_table
from romeo_harness.report.tables.model import Table
from romeo_harness.report.tables.paper_model import PaperTable
from romeo_harness.report.tables.published import PAPER_DIR, load_paper_table
from romeo_harness.report.tables.records import RecordsError, dataset_cells

ABLATION_SPEC = "ablation"
EFFICIENCY_SPEC = "efficiency"
DEPTH_SPEC = "depth_compare"


def _cells(spec: PaperTable, records: pd.DataFrame | None, cells: pd.DataFrame | None,
           sequences: Mapping[str, Sequence[str]] | None) -> pd.DataFrame:
    if (records is None) == (cells is None):
        raise RecordsError(f"{spec.name}: give either per-sequence records or per-dataset "
                           "cells, exactly one of them")
    return dataset_cells(records, spec.metrics(), sequences) if cells is None else cells


def build_ablation_table(
    records: pd.DataFrame | None = None,
    *,
    cells: pd.DataFrame | None = None,
    options: TableOptions = TableOptions(),
    sequences: Mapping[str, Sequence[str]] | None = None,
    paper_dir: str | None = None,
) -> Table:
    """Ablation: mono depth / NAT / MVS marks, RTE/ATE on KITTI, 4Seasons and TUM-RGBD,
    and their mean (the mean of the three dataset cells). A record row takes its marks
    from the paper's row for the same method key (blank for other methods)."""
    spec = load_paper_table(ABLATION_SPEC, paper_dir or PAPER_DIR)
    return build_table(spec, _cells(spec, records, cells, sequences), options, name="ablation",
                       caption="Ablation: RTE (m) / ATE (m) per dataset and their mean over "
                       "the three datasets, in the layout of the paper's tab:ablation "
                       "(NAT: noise augmented training).")


def build_efficiency_table(
    records: pd.DataFrame | None = None,
    *,
    cells: pd.DataFrame | None = None,
    options: TableOptions = TableOptions(),
    sequences: Mapping[str, Sequence[str]] | None = None,
    paper_dir: str | None = None,
) -> Table:
    """Efficiency: RTE/ATE and FPS on KITTI and TUM-RGBD (FPS: higher is better)."""
    spec = load_paper_table(EFFICIENCY_SPEC, paper_dir or PAPER_DIR)
    return build_table(spec, _cells(spec, records, cells, sequences), options,
                       name="efficiency",
                       caption="Efficiency: RTE (m) / ATE (m) and FPS on KITTI Odometry and "
                       "TUM-RGBD, in the layout of the paper's tab:efficiency (whose FPS was "
                       "measured on one RTX-3090 GPU).")


def build_depth_table(
    records: pd.DataFrame | None = None,
    *,
    cells: pd.DataFrame | None = None,
    options: TableOptions = TableOptions(),
    sequences: Mapping[str, Sequence[str]] | None = None,
    paper_dir: str | None = None,
) -> Table:
    """Monocular depth models: RTE/ATE and FPS on KITTI and TUM-RGBD; rows of the paper's
    methods are named by their depth model, as the paper prints them."""
    spec = load_paper_table(DEPTH_SPEC, paper_dir or PAPER_DIR)
    display = {r.method: r.display for r in spec.rows}
    display.update(options.display or {})
    return build_table(spec, _cells(spec, records, cells, sequences),
                       replace(options, display=display), name="depth",
                       caption="Monocular depth priors (RoMeO-VO without NAT and MVS): RTE (m) / "
                       "ATE (m) and FPS on KITTI Odometry and TUM-RGBD, in the layout of the "
                       "paper's tab:depth_compare.")
