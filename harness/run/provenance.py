"""What every record says about where it came from: git commit, packages, machine, time."""

from __future__ import annotations

import logging
import os
import platform
import subprocess
import sys
from datetime import datetime, timezone
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from romeo_harness.core.resources import checkout_root

logger = logging.getLogger(__name__)

PROVENANCE_PACKAGES = (
    "romeo-harness", "numpy", "scipy", "pyyaml", "pandas", "torch", "opencv-python-headless",
    "ray",
)



# --- provenance


def _git(*args: str) -> str | None:
    """git's answer about the checkout the code runs from; None for an installed wheel
    (its version is under packages) or when git fails."""
    root = checkout_root()
    if root is None:
        return None
    try:
        out = subprocess.run(
            ["git", "--no-optional-locks", "-C", str(root), *args],
            capture_output=True, text=True, timeout=10, check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


# Tracked but generated: make's report targets rewrite them, so a table made after another
# in the same run would otherwise always read as made from a dirty checkout.
GENERATED_PATHS = ("reports",)


def collect_provenance() -> dict[str, Any]:
    """Git commit and dirty flag (tracked files outside the generated ``GENERATED_PATHS``
    differ from the commit), package versions, machine, time."""
    packages = {}
    for name in PROVENANCE_PACKAGES:
        try:
            packages[name] = version(name)
        except PackageNotFoundError:
            continue
    status = _git("status", "--porcelain", "--untracked-files=no", "--", ".",
                  *(f":(exclude){path}" for path in GENERATED_PATHS))
    return {
        "git_commit": _git("rev-parse", "HEAD"),
        "git_dirty": None if status is None else bool(status),
        "packages": packages,
        "python": platform.python_version(),
        "machine": {
            "hostname": platform.node(),
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(),
        },
        "argv": sys.argv,
    }


def now_utc() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")
