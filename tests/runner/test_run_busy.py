"""`make test-busy`'s runner: the burners run for the command's whole life and die after."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from run_busy import BURN, run_busy  # noqa: E402

ARGUMENT = b"\0" + BURN.encode() + b"\0"  # a burner's last argument, whole (cmdline is NUL-separated)
COUNT_BURNERS = f"""
import pathlib, sys
n = 0
for path in pathlib.Path("/proc").glob("[0-9]*/cmdline"):
    try:
        n += {ARGUMENT!r} in path.read_bytes()
    except OSError:  # the process ended meanwhile
        pass
sys.exit(10 + n)
"""


def _burners_alive() -> int:
    count = 0
    for path in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            count += ARGUMENT in path.read_bytes()
        except OSError:
            continue
    return count


@pytest.mark.skipif(not Path("/proc/self/cmdline").exists(), reason="needs /proc")
def test_burners_run_beside_the_command_and_its_exit_status_comes_back():
    before = _burners_alive()
    status = run_busy([sys.executable, "-c", COUNT_BURNERS], burners=2)
    assert status == 10 + before + 2
    assert _burners_alive() == before
