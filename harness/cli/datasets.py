"""``python -m harness datasets check``: validate a download, sequence by sequence.

Prints one line per problem, prefixed by the sequence (``V1_01_easy: mav0/cam0/data.csv
lists 95 frames but 45 images are missing (first: ...)``), then a summary. Exit status 0
when every checked sequence loads cleanly, 2 otherwise.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from romeo_harness.core.errors import HarnessError
from romeo_harness.datasets.base import NativeLayoutAdapter
from romeo_harness.run.dataset_config import load_dataset_config
from romeo_harness.run.plugins import DATASETS

EXIT_OK = 0
EXIT_PROBLEMS = 2


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("datasets", help="inspect dataset downloads")
    sub = parser.add_subparsers(dest="datasets_command", required=True)
    check = sub.add_parser(
        "check",
        help="validate a dataset download and say exactly what is missing or malformed",
        description=__doc__.splitlines()[0],
    )
    check.add_argument("--dataset", required=True, choices=DATASETS.names())
    check.add_argument("--root", help="dataset root (default: data_root of its config)")
    check.add_argument(
        "--sequence", action="append", default=None,
        help="sequence to check (repeatable; default: every sequence found under the root)",
    )
    check.add_argument(
        "--dataset-set", dest="dataset_set", action="append", default=[], metavar="KEY=VALUE",
        help="dataset adapter option, e.g. --dataset-set camera=image_0 (repeatable, as in "
        "`run`; the old --set still works but is deprecated)",
    )
    check.add_argument("--set", dest="dataset_set", action=DeprecatedAlias,
                       help=argparse.SUPPRESS)
    check.set_defaults(func=run_check)


class DeprecatedAlias(argparse._AppendAction):
    """``--set``, the old spelling of ``--dataset-set``: still works, with a warning."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        print(f"warning: {option_string} is deprecated here; use --dataset-set (as `run` does)",
              file=sys.stderr)
        super().__call__(parser, namespace, values, option_string)


def run_check(args: argparse.Namespace) -> int:
    config = load_dataset_config(args.dataset, args.dataset_set)
    root = Path(args.root) if args.root else config.data_root
    adapter = DATASETS.get(args.dataset)(root, **config.options)
    if not isinstance(adapter, NativeLayoutAdapter):
        print(f"{args.dataset}: this adapter has no download layout to check")
        return EXIT_OK
    names = args.sequence or adapter.sequence_names()
    if not root.is_dir():
        print(f"{root}: dataset root not found")
        return EXIT_PROBLEMS
    if not names:
        where = type(adapter).__module__
        print(f"{root}: no {args.dataset} sequence folders found (see {where} for the expected "
              "layout)")
        return EXIT_PROBLEMS
    bad = 0
    for name in names:
        problems = adapter.check(name)
        bad += bool(problems)
        if problems:
            for problem in problems:
                print(f"{name}: {problem}")
        else:
            print(f"{name}: ok")
    if not args.sequence:
        absent = [s for s in config.sequences if not _resolves(adapter, s)]
        if absent:
            print(f"note: paper sequences not found as folders here: {', '.join(absent)}")
    print(f"{len(names) - bad} of {len(names)} sequences ok under {root}")
    return EXIT_PROBLEMS if bad else EXIT_OK


def _resolves(adapter: NativeLayoutAdapter, name: str) -> bool:
    try:
        adapter.sequence_dir(name)
    except HarnessError:
        return False
    return True
