"""``make bench-ladder``: the VO engine's correctness ladder on the synthetic bench suite.

Each rung runs DROID-VO with one flow model on every bench sequence and scores what the
engine should achieve with it: RTE (Sim(3)-aligned ATE) as a percentage of the path length
and the scale drift (the Sim(3) scale fitted to the last third of the trajectory over the
one fitted to the first third). The rungs, bottom up:

- ORACLE, zero noise: exact correspondences; any error is the engine's.
- ORACLE, 1 px noise and 10 % outliers: the robust weighting must carry it.
- DIS: the classical flow refining the induced flow, beside the blind constant_velocity.

Rung 1 (bundle adjustment alone) is a unit test on generated problems
(tests/methods_vo/test_ba_convergence.py), not a run on sequences.
Writes reports/bench/ladder.md; every figure comes from this run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from romeo_harness.core.alignment import umeyama
from romeo_harness.core.association import associate
from romeo_harness.core.files import atomic_write_text
from romeo_harness.core.metrics import accumulated_distances_m, rte
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.methods.base import SequenceInfo
from romeo_harness.run.config_files import deep_merge
from romeo_harness.run.experiment import method_entry
from romeo_harness.run.frame_loop import FrameTimer, run_method
from romeo_harness.run.job import build_method, dataset_class, dataset_key, resolve_method_conf

RUNGS: dict[str, tuple[str, dict[str, Any] | None, float | None, float | None]] = {
    # name: (method, conf, RTE goal in % of path, scale drift goal in %)
    "oracle-exact": ("droid_vo", {"flow": {"model": "oracle", "oracle": {"noise_px": 0.0}}}, 0.1, 1.0),
    "oracle-noisy": ("droid_vo", {"flow": {"model": "oracle",
                                           "oracle": {"noise_px": 1.0, "outlier_fraction": 0.1}}}, 0.5, None),
    "dis": ("droid_vo", {"flow": {"model": "dis"}}, 1.0, None),
    # conf None: the project's configs/methods/constant_velocity.yaml with its per-dataset
    # speeds (a car on KITTI and 4Seasons), as the VO tables run it.
    "constant_velocity": ("constant_velocity", None, None, None),
}
METHOD_CONFIGS = Path("configs/methods")


def rung_conf(method: str, conf: dict | None, dataset: str, extra: dict) -> dict:
    """A rung's method config on ``dataset``: the rung's own (merged with ``--conf`` for
    DROID-VO) or, for None, the method's config file as experiments resolve it."""
    if conf is None:
        return method_entry(method, [METHOD_CONFIGS]).conf_for(dataset)
    return deep_merge(conf, extra) if method == "droid_vo" else conf


@dataclass(frozen=True)
class Score:
    dataset: str
    sequence: str
    status: str
    lost_at: int | None
    path_m: float
    rte_m: float
    rte_pct: float
    scale_drift_pct: float
    seconds: float


def scale_drift(ref: np.ndarray, est: np.ndarray) -> float:
    """|s_last / s_first - 1| of Sim(3) scales fitted to the first and the last third."""
    n = len(ref) // 3
    if n < 3:
        return float("nan")
    first = umeyama(est[:n], ref[:n], with_scale=True).scale
    last = umeyama(est[-n:], ref[-n:], with_scale=True).scale
    return abs(last / first - 1.0)


def score(gt: Trajectory, est: Trajectory) -> tuple[float, float, float, float]:
    """(path m, RTE m, RTE % of path, scale drift %) over the valid matched poses.

    The reference is interpolated at the estimate's stamps, as the ORACLE flow reads it:
    TUM-like ground truth is sampled at 100 Hz, not at the images, and its nearest stamp
    is up to 5 ms off, about 1 mm at hand-held speed, the size of the exact rung's goal.
    """
    assoc = associate(ref=gt, est=est, max_dt_s=0.01, interpolate=True)
    ref = assoc.ref.positions_m
    rte_m = rte(assoc).stats.rmse
    path = float(accumulated_distances_m(ref)[-1])
    return path, rte_m, 100 * rte_m / path, 100 * scale_drift(ref, assoc.est.positions_m)


def bench_sequences(suite_root: Path) -> list[tuple[str, Path, str]]:
    """(dataset key, root, sequence) of every sequence the bench suite holds."""
    out = []
    for key in ("kitti", "four_seasons", "cambridge", "euroc", "eth3d", "tum_rgbd"):
        root = suite_root / key
        if root.is_dir():
            out += [(key, root, name) for name in dataset_class(key)(root).sequence_names()]
    return out


def run_estimate(method: str, conf: dict, dataset: str, root: Path, sequence: str,
                 options: dict | None = None) -> tuple[Any, Any, FrameTimer, float]:
    """Run a method on one sequence in this process (the runner's frame loop, without a
    record): (sequence, estimate, its frame timer, wall seconds)."""
    seq = dataset_class(dataset)(root, **(options or {})).load(sequence)
    vo = build_method(method, resolve_method_conf(method, conf))
    timer = FrameTimer()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as work:
        info = SequenceInfo(dataset=dataset_key(dataset), name=sequence, n_frames=len(seq),
                            environment=seq.environment, trial=0, work_dir=Path(work),
                            frame_paths=tuple(seq.frame_paths), gt=seq.gt if vo.uses_ground_truth else None)
        estimate = run_method(vo, seq, info, timer)
    if estimate.trajectory is None:
        raise RuntimeError(f"{method} on {dataset}/{sequence}: {estimate.status.message}")
    return seq, estimate, timer, time.perf_counter() - started


def run_one(method: str, conf: dict, dataset: str, root: Path, sequence: str,
            max_frames: int | None = None) -> Score:
    """:func:`run_estimate`, scored against GT over its valid poses."""
    options = {"max_frames": max_frames} if max_frames else {}
    seq, estimate, _, seconds = run_estimate(method, conf, dataset, root, sequence, options)
    path, rte_m, rte_pct, drift = score(seq.gt, estimate.trajectory)
    return Score(dataset, sequence, estimate.status.state, estimate.status.lost_at_frame,
                 path, rte_m, rte_pct, drift, seconds)


def _one_thread() -> None:
    """Each worker process runs one sequence with one torch thread: several BA threads
    on a shared two-core machine spin against each other (measured ~20x slower)."""
    import torch

    torch.set_num_threads(1)


def _run_args(args: tuple) -> Score:
    return run_one(*args)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", type=Path, default=Path("outputs/synthetic_bench"))
    parser.add_argument("--rungs", nargs="+", default=list(RUNGS))
    parser.add_argument("--only", nargs="*", default=None, help="dataset/sequence substrings")
    parser.add_argument("--max-frames", type=int, default=None)
    parser.add_argument("--out", type=Path, default=Path("reports/bench/ladder.md"))
    parser.add_argument("--conf", type=json.loads, default={}, help="JSON merged into each rung's config")
    parser.add_argument("--jobs", type=int, default=1,
                        help="sequences run at once, one process each (one torch thread each)")
    args = parser.parse_args()
    runs = []
    for rung in args.rungs:
        method, conf, _, _ = RUNGS[rung]
        for dataset, root, sequence in bench_sequences(args.suite):
            if args.only and not any(s in f"{dataset}/{sequence}" for s in args.only):
                continue
            run_conf = rung_conf(method, conf, dataset, args.conf)
            runs.append((rung, (method, run_conf, dataset, root, sequence, args.max_frames)))
    with ProcessPoolExecutor(args.jobs, initializer=_one_thread) as pool:
        scores = pool.map(_run_args, [run for _, run in runs])
        rows = []
        for (rung, _), s in zip(runs, scores):  # in submission order: the table's order
            rows.append((rung, s))
            print(f"{rung:18s} {s.dataset}/{s.sequence:34s} {s.status:5s} path {s.path_m:7.2f} m  "
                  f"RTE {s.rte_m:.4f} m = {s.rte_pct:6.3f} %  drift {s.scale_drift_pct:6.2f} %  "
                  f"{s.seconds:5.1f} s", flush=True)
    if args.out and not args.only and args.max_frames is None:
        atomic_write_text(args.out, render(rows, args.jobs))


def render(rows: list[tuple[str, Score]], jobs: int = 1) -> str:
    """The ladder table: one row per rung (sequences meeting its goal, the worst one) and
    every figure per sequence."""
    lines = ["# VO engine correctness ladder (DROID-VO on the synthetic bench suite)", "",
             "Generated by `make bench-ladder`; never edited by hand. RTE: Sim(3)-aligned ATE in % of",
             "the path length; scale drift: |s_last / s_first - 1| of Sim(3) scales fitted to the",
             "first and the last third. Rung 1 (BA alone) is tests/methods_vo/test_ba_convergence.py.",
             f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}; "
             f"{jobs} sequence(s) at a time, one torch thread each (s: wall time under that load).",
             "", "| rung | goal | sequences meeting it | worst sequence | its RTE % | its drift % |",
             "|---|---|---:|---|---:|---:|"]
    by_rung: dict[str, list[Score]] = {}
    for rung, score in rows:
        by_rung.setdefault(rung, []).append(score)
    cv = {(s.dataset, s.sequence): s for s in by_rung.get("constant_velocity", [])}
    for rung, scores in by_rung.items():
        _, _, rte_goal, drift_goal = RUNGS[rung]
        if rte_goal is None:
            continue
        def meets(s: Score) -> bool:
            ok = s.status == "ok" and s.rte_pct < rte_goal
            if drift_goal is not None:
                ok &= s.scale_drift_pct < drift_goal
            if rung == "dis" and (s.dataset, s.sequence) in cv:
                ok &= s.rte_m < cv[(s.dataset, s.sequence)].rte_m
            return ok
        goal = f"RTE < {rte_goal} %" + (f", drift < {drift_goal} %" if drift_goal else "")
        if rung == "dis":
            goal += ", beats constant_velocity"
        worst = max(scores, key=lambda s: (s.status != "ok", s.rte_pct))
        lines.append(f"| {rung} | {goal} | {sum(map(meets, scores))} of {len(scores)} | "
                     f"{worst.dataset}/{worst.sequence} ({worst.status}) | {worst.rte_pct:.3f} | "
                     f"{worst.scale_drift_pct:.2f} |")
    lines += ["", "## Per sequence", "", "| rung | sequence | status | path (m) | RTE (m) | RTE % | drift % | s |",
              "|---|---|---|---:|---:|---:|---:|---:|"]
    for rung, s in rows:
        lost = f" at {s.lost_at}" if s.lost_at is not None else ""
        lines.append(f"| {rung} | {s.dataset}/{s.sequence} | {s.status}{lost} | {s.path_m:.2f} | "
                     f"{s.rte_m:.4f} | {s.rte_pct:.3f} | {s.scale_drift_pct:.2f} | {s.seconds:.0f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
