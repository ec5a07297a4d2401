"""The sequences under a dataset root that can be scored: an experiment's ``present:`` entries.

A shared data folder holds partial copies: ground truth without images, calibration
alone, the first hundred frames of a recording. An experiment meant to run "every real
sequence with ground truth" names patterns instead of sequences, and the adapter says which
sequence folders match and load with images and ground truth; the others are logged with
the reason and not run, so the same experiment serves any copy of the data.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from fnmatch import fnmatch
from pathlib import Path
from typing import Any

from romeo_harness.core.errors import HarnessError
from romeo_harness.run.config_files import deep_merge

logger = logging.getLogger(__name__)

MIN_FRAMES = 2  # fewer frames give no motion to score


def present_sequences(
    adapter_class: type,
    root: Path,
    options: Mapping[str, Any],
    patterns: Sequence[str],
    sequence_options: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[str]:
    """The sequence names under ``root`` that match one of ``patterns`` (shell globs) and
    load with at least two images and ground truth, each with its ``sequence_options``
    over ``options``. A missing root holds none."""
    root = Path(root)
    if not root.is_dir():
        logger.info("%s: no such folder, no sequences to run", root)
        return []
    names = adapter_class(root, **options).sequence_names()
    kept = []
    for name in names:
        if not any(fnmatch(name, pattern) for pattern in patterns):
            continue
        merged = deep_merge(dict(options), dict((sequence_options or {}).get(name) or {}))
        reason = why_not_scorable(adapter_class(root, **merged), name)
        if reason is None:
            kept.append(name)
        else:
            logger.warning("%s/%s: not run (%s)", root, name, reason)
    return kept


def why_not_scorable(adapter: Any, name: str) -> str | None:
    """None when the sequence loads with images and ground truth, else why not (one line).
    Reads the listings and the ground truth, not the images."""
    try:
        sequence = adapter.load(name)
    except (HarnessError, OSError) as exc:
        return str(exc).splitlines()[0]
    if sequence.gt is None:
        return "no ground truth"
    if len(sequence) < MIN_FRAMES:
        return f"{len(sequence)} frame(s) with an image, {MIN_FRAMES} needed"
    return None
