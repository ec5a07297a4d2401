"""The sequences under a dataset root that can be scored: an experiment's ``present:`` entries.

A shared data folder holds partial copies: ground truth without images, calibration
alone, the first hundred frames of a recording. An experiment meant to run "every real
sequence with ground truth" names patterns instead of sequences, and the adapter says which
sequence folders match and load with images and ground truth; the others are logged with
the reason and not run, so the same experiment serves any copy of the data.
"""

from __future__ import annotations

import logging
from fnmatch import fnmatch
from pathlib import Path
from typing import TYPE_CHECKING, Any

from romeo_harness.core.errors import HarnessError

if TYPE_CHECKING:
    from romeo_harness.run.experiment import DatasetEntry

logger = logging.getLogger(__name__)

MIN_FRAMES = 2  # fewer frames give no motion to score


def present_sequences(adapter_class: type, root: Path, entry: DatasetEntry) -> list[str]:
    """The sequence names under ``root`` that match one of the entry's ``present`` patterns
    (shell globs) and load with at least two images and ground truth, each with its own
    options (:meth:`DatasetEntry.options_for`). A missing root holds none."""
    root = Path(root)
    if not root.is_dir():
        logger.info("%s: no such folder, no sequences to run", root)
        return []
    kept = []
    for name in adapter_class(root, **entry.options).sequence_names():
        if not any(fnmatch(name, pattern) for pattern in entry.present or ()):
            continue
        reason = why_not_scorable(adapter_class(root, **entry.options_for(name)), name)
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
