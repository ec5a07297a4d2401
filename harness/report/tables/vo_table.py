"""The paper's main VO and SLAM tables (tab:result_VO_main, tab:result_SLAM_main) from
per-sequence records: RTE/ATE per dataset (KITTI, 4Seasons, Cambridge | EuRoC, ETH3D,
TUM-RGBD), then the outdoor and indoor averages; a registered dataset the paper does not
evaluate gets a column after them (``extra_datasets``), in no average.

A dataset's cell is the mean over its sequences, ``--`` when the method lost track or
failed on any of them; an average is the mean of its three dataset cells, ``--`` when
any of them is ``--`` (the paper's rule, checked against its appendix in
``romeo_harness.report.tables.consistency``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import pandas as pd

from romeo_harness.report.tables.layout import TableOptions, build_table
from romeo_harness.report.tables.model import Table
from romeo_harness.report.tables.published import PAPER_DIR, load_paper_table
from romeo_harness.report.tables.records import dataset_cells

VO_SPEC = "vo_main"
SLAM_SPEC = "slam_main"


def build_vo_table(
    records: pd.DataFrame,
    options: TableOptions = TableOptions(),
    sequences: Mapping[str, Sequence[str]] | None = None,
    paper_dir: str | None = None,
) -> Table:
    """The main VO table from per-sequence records (``method, dataset, sequence, status,
    rte_rmse_m, ate_rmse_m``), e.g. :func:`romeo_harness.report.tables.records.store_records` or
    :func:`romeo_harness.report.tables.paper_records.paper_records`.

    Args:
        records: per-sequence records.
        options: rows, published rows beside ours, display names, provenance.
        sequences: dataset -> the sequences a complete dataset cell needs (else the
            cell is ``n/a``); None uses whatever sequences the records have.
        paper_dir: where the paper's table files are (default configs/paper).
    """
    return _build(VO_SPEC, "vo", records, options, sequences, paper_dir,
                  "Visual odometry: RTE (m, Sim(3)-aligned) / ATE (m, SE(3)-aligned) per "
                  "dataset and outdoor / indoor averages, in the layout of the paper's "
                  "tab:result_VO_main.")


def build_slam_table(
    records: pd.DataFrame,
    options: TableOptions = TableOptions(),
    sequences: Mapping[str, Sequence[str]] | None = None,
    paper_dir: str | None = None,
) -> Table:
    """The main SLAM table, built exactly like :func:`build_vo_table`."""
    return _build(SLAM_SPEC, "slam", records, options, sequences, paper_dir,
                  "SLAM: RTE (m, Sim(3)-aligned) / ATE (m, SE(3)-aligned) per dataset and "
                  "outdoor / indoor averages, in the layout of the paper's "
                  "tab:result_SLAM_main.")


def _build(spec_name: str, name: str, records: pd.DataFrame, options: TableOptions,
           sequences: Mapping[str, Sequence[str]] | None, paper_dir: str | None,
           caption: str) -> Table:
    spec = load_paper_table(spec_name, paper_dir or PAPER_DIR)
    cells = dataset_cells(records, ("rte", "ate"), sequences)
    return build_table(spec, cells, options, name=name, caption=caption, extra_datasets=True)
