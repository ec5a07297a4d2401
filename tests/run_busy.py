"""Run a command while CPU-burning processes compete with it: ``make test-busy``.

The suite must not depend on how fast the machine is (timeouts, deadlines and FPS are
tested with injected clocks or events). This proves it the blunt way: ``--burners`` busy
loops (default: one per CPU) run beside the command for its whole life, and the command's
exit status is returned. The burners are killed however the command ends.

    python tests/run_busy.py [--burners N] -- COMMAND ...
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

BURN = "while True: pass"


def run_busy(command: list[str], burners: int) -> int:
    """Exit status of ``command`` run beside ``burners`` busy-looping processes."""
    loops = [subprocess.Popen([sys.executable, "-c", BURN]) for _ in range(burners)]
    started = time.monotonic()
    try:
        return subprocess.call(command)
    finally:
        for loop in loops:
            loop.kill()
        for loop in loops:
            loop.wait()
        print(f"run_busy: {' '.join(command)} ran {time.monotonic() - started:.0f} s beside "
              f"{burners} CPU burners", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--burners", type=int, default=os.cpu_count() or 2)
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- COMMAND ...")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("give the command to run after --")
    return run_busy(command, args.burners)


if __name__ == "__main__":
    sys.exit(main())
