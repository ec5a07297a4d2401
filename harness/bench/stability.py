"""``make bench-stability``: does the bench VO table depend on the machine's floating point?

Runs the bench VO experiment (configs/experiments/vo_synthetic_bench.yaml, the table of
``make table-vo-bench``) once per setting, each in its own store under outputs/stability/,
and compares every cell of that table (a dataset's mean RTE and mean ATE per method) and
every sequence against the first setting. Goal: every cell within 5 %.

Settings (each a fresh ``run-experiment`` process with its own environment):

- ``threads-1``: two jobs at a time, one torch / BLAS thread each, in the table's own store
  (outputs/vo_synthetic_bench: after ``make table-vo-bench`` at the same commit it is
  already complete, and the reference is the committed table itself);
- ``threads-2``: one job at a time, two threads each (torch's reductions split differently);
- ``blas-sandybridge``: as ``threads-1`` with OPENBLAS_CORETYPE=Sandybridge, numpy's and
  scipy's OpenBLAS running its AVX kernels without FMA. Unset, OpenBLAS picks its kernel
  from the CPU (``Haswell`` on the machines of this kind, which is why setting
  OPENBLAS_CORETYPE=Haswell there changes nothing); the kernel each setting ran with is
  read back from OpenBLAS and printed in the table.

Writes reports/bench/stability.md.
"""

from __future__ import annotations

import argparse
import ctypes
import glob
import os
import platform
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from romeo_harness.core.files import atomic_write_text

EXPERIMENT = Path("configs/experiments/vo_synthetic_bench.yaml")
TOLERANCE = 0.05  # relative


@dataclass(frozen=True)
class Setting:
    name: str
    jobs: int  # the runner gives each of `jobs` workers cpu_count // jobs threads
    env: dict[str, str] = field(default_factory=dict)
    what: str = ""
    store: Path | None = None  # None: outputs/stability/<name>


SETTINGS = (
    Setting("threads-1", 2, {}, "2 jobs, 1 thread each (the table's store)", Path("outputs/vo_synthetic_bench")),
    Setting("threads-2", 1, {}, "1 job, 2 threads"),
    Setting("blas-sandybridge", 2, {"OPENBLAS_CORETYPE": "Sandybridge"},
            "2 jobs, 1 thread each, OPENBLAS_CORETYPE=Sandybridge"),
)


def openblas_cores() -> str:
    """The kernel names numpy's (and scipy's) bundled OpenBLAS report in this process."""
    import numpy
    import scipy

    names = []
    for package in (numpy, scipy):
        libs = Path(package.__file__).parent.parent / f"{package.__name__}.libs"
        for path in sorted(glob.glob(str(libs / "*openblas*"))):
            lib = ctypes.CDLL(path)
            for symbol in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename",
                           "openblas_get_corename64_", "openblas_get_corename"):
                getter = getattr(lib, symbol, None)
                if getter is not None:
                    getter.restype = ctypes.c_char_p
                    names.append(f"{package.__name__}: {getter().decode()}")
                    break
    return ", ".join(names) or "no bundled OpenBLAS found"


def setting_env(setting: Setting) -> dict[str, str]:
    """The parent's environment with the setting applied; OPENBLAS_CORETYPE is removed
    unless the setting names it, so ``threads-*`` mean 'unset' even where the shell sets it."""
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_CORETYPE"}
    env.update(setting.env)
    return env


def run_setting(setting: Setting, out_root: Path) -> tuple[Path, str]:
    """Run (or resume) the experiment under ``setting``: (its store, its OpenBLAS kernels)."""
    store = setting.store or out_root / setting.name
    env = setting_env(setting)
    subprocess.run([sys.executable, "-m", "romeo_harness", "run-experiment", str(EXPERIMENT),
                    "--set", f"out={store}", "--jobs", str(setting.jobs), "--no-progress"],
                   env=env, check=True)
    cores = subprocess.run([sys.executable, "-c",
                            "from romeo_harness.bench.stability import openblas_cores; print(openblas_cores())"],
                           env=env, check=True, capture_output=True, text=True).stdout.strip()
    return store, cores


def sequence_table(store: Path):
    """(method, dataset, sequence) -> RTE and ATE (m) of the store's ok records, NaN otherwise."""
    from romeo_harness.run.store import ResultsStore

    table = ResultsStore(store).table()
    table.loc[table["status"] != "ok", ["rte_rmse_m", "ate_rmse_m"]] = np.nan
    return table.set_index(["method", "dataset", "sequence"])[["rte_rmse_m", "ate_rmse_m"]].sort_index()


def relative_change(base: float, other: float) -> float:
    """|other - base| / |base|; 0 when both are equal (also both NaN: both lost), inf when
    only one of them is NaN (a run lost under one setting only)."""
    if np.isnan(base) and np.isnan(other):
        return 0.0
    if np.isnan(base) or np.isnan(other):
        return float("inf")
    if base == other:
        return 0.0
    return abs(other - base) / abs(base) if base else float("inf")


def render(tables: dict, stores: dict[str, tuple[Path, str]]) -> str:
    """The report: ``tables`` maps a setting to its :func:`sequence_table` (the first is
    the reference), ``stores`` to (its store, its OpenBLAS kernels)."""
    names = list(tables)
    base_name = names[0]
    base = tables[base_name]
    # a cell is `--` (NaN) when any of its sequences was lost, as in the table
    cells = {name: t.groupby(level=["method", "dataset"]).agg(lambda s: s.mean(skipna=False))
             for name, t in tables.items()}
    worst_cell = max((relative_change(cells[base_name].loc[idx, col], cells[n].loc[idx, col]), n, idx, col)
                     for n in names[1:] for idx in cells[base_name].index for col in ("rte_rmse_m", "ate_rmse_m"))
    lines = ["# Stability of the bench VO table across threads and BLAS kernels", "",
             "Generated by `make bench-stability`; never edited by hand. The bench VO experiment",
             f"({EXPERIMENT}) run once per setting, each in its own store; every cell of its table",
             "(a dataset's mean RTE / mean ATE per method) and every sequence compared with the first",
             f"setting. Goal: every cell within {TOLERANCE:.0%}.",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}.", "",
             "| setting | runs | store | OpenBLAS kernel |", "|---|---|---|---|"]
    what = {setting.name: setting.what for setting in SETTINGS}
    for name in names:
        path, cores = stores[name]
        lines.append(f"| {name} | {what.get(name, '')} | {path} | {cores} |")
    verdict = "met" if worst_cell[0] <= TOLERANCE else "NOT met"
    lines += ["", f"Largest change of a table cell against {base_name}: {_pct(worst_cell[0])} "
              f"({worst_cell[1]}, {worst_cell[2][0]} on {worst_cell[2][1]}, "
              f"{'RTE' if worst_cell[3] == 'rte_rmse_m' else 'ATE'}); goal {verdict}.", "",
              "## Table cells (dataset means, m)", "",
              "| method | dataset | " + " | ".join(f"RTE {n}" for n in names) + " | "
              + " | ".join(f"ATE {n}" for n in names) + " | largest change |",
              "|---|---|" + "---:|" * (2 * len(names) + 1)]
    for method, dataset in cells[base_name].index:
        rte = [cells[n].loc[(method, dataset), "rte_rmse_m"] for n in names]
        ate = [cells[n].loc[(method, dataset), "ate_rmse_m"] for n in names]
        change = _largest_change(rte, ate)
        lines.append(f"| {method} | {dataset} | " + " | ".join(_m(x) for x in rte + ate) + f" | {_pct(change)} |")
    lines += ["", "## Per sequence (RTE m; the largest change of RTE or ATE)", "",
              "| method | dataset | sequence | " + " | ".join(names) + " | largest change |",
              "|---|---|---|" + "---:|" * (len(names) + 1)]
    for idx in base.index:
        rte = [tables[n].loc[idx, "rte_rmse_m"] if idx in tables[n].index else np.nan for n in names]
        ate = [tables[n].loc[idx, "ate_rmse_m"] if idx in tables[n].index else np.nan for n in names]
        change = _largest_change(rte, ate)
        lines.append(f"| {idx[0]} | {idx[1]} | {idx[2]} | " + " | ".join(_m(x) for x in rte) + f" | {_pct(change)} |")
    return "\n".join(lines) + "\n"


def _largest_change(*per_setting: list[float]) -> float:
    """The largest :func:`relative_change` of any setting against the first, over the
    given metrics (each a list of values, one per setting)."""
    return max(relative_change(values[0], x) for values in per_setting for x in values[1:])


def _m(x: float) -> str:
    return "--" if np.isnan(x) else f"{x:.5f}"


def _pct(x: float) -> str:
    return "lost under one setting only" if np.isinf(x) else f"{100 * x:.3f} %"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("reports/bench/stability.md"))
    parser.add_argument("--stores", type=Path, default=Path("outputs/stability"))
    parser.add_argument("--settings", nargs="+", default=[s.name for s in SETTINGS],
                        choices=[s.name for s in SETTINGS])
    args = parser.parse_args()
    stores = {}
    for setting in SETTINGS:
        if setting.name in args.settings:
            print(f"== {setting.name}: {setting.what}", flush=True)
            stores[setting.name] = run_setting(setting, args.stores)
    text = render({name: sequence_table(path) for name, (path, _) in stores.items()}, stores)
    print(text)
    atomic_write_text(args.out, text)


if __name__ == "__main__":
    main()
