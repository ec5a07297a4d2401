"""``report-index``: write reports/README.md linking every table and figure."""

from __future__ import annotations

import argparse

from romeo_harness.report.index import write_index


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("report-index", help="write reports/README.md linking every table and figure")
    parser.add_argument("--reports", default="reports")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    print(write_index(args.reports))
    return 0
