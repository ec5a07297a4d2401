"""``make bench-metrics``: ``python -m harness evaluate`` against evo, end to end and in-process.

End to end is how a user meets both tools: fresh processes, imports included. Our one
command prints ATE, RTE, RPE and the KITTI errors; evo needs three for the first three
numbers (``evo_ape -a``, ``evo_ape -as``, ``evo_rpe -as``). Runs of the two alternate, so
load on the machine falls on both, and each side's time is the median of several runs.
The cases: a generated 100k-pose TUM pair and, where the real samples are present, KITTI
00 with ORB-SLAM's estimate. Before any time is reported, evo's saved results are
checked equal to ours. The in-process comparison (library calls, files read each time)
follows in the same report.
"""

from __future__ import annotations

import argparse
import copy
import json
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from romeo_harness.core import formats as io
from romeo_harness.core.association import associate
from romeo_harness.core.config import REPO_ROOT
from romeo_harness.core.evaluate import evaluate
from romeo_harness.core.files import atomic_write_text
from romeo_harness.core.geometry import Sim3, se3_from_rt
from romeo_harness.core.metrics import relative_error
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.run.config_files import real_data_root

# evo's command for each of our numbers (its RPE with -as scales the estimate first).
EVO_COMMANDS = {"ate_rmse_m": ("evo_ape", "-a"), "rte_rmse_m": ("evo_ape", "-as"),
                "rpe_sim3_trans_rmse_m": ("evo_rpe", "-as")}
# Both tools compute in float64 from the same parsed numbers: anything above rounding
# noise is a real disagreement and stops the benchmark.
MAX_REL_DIFF = 1e-9


def synthetic_pair(n: int, seed: int = 0) -> tuple[Trajectory, Trajectory]:
    """A 100 Hz reference and a noisy, Sim(3)-transformed estimate with jittered stamps."""
    rng = np.random.default_rng(seed)
    stamps = 1.6e9 + 0.01 * np.arange(n)
    pos = np.cumsum(rng.normal(size=(n, 3)) * 0.002 + [0.01, 0.002, 0.0], axis=0)
    rot = Rotation.from_rotvec(np.cumsum(rng.normal(size=(n, 3)) * 0.002, axis=0)).as_matrix()
    ref = Trajectory(stamps, se3_from_rt(rot, pos))
    noisy_rot = rot @ Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.001).as_matrix()
    est = Trajectory(
        stamps + rng.uniform(-0.002, 0.002, n), se3_from_rt(noisy_rot, pos + rng.normal(size=(n, 3)) * 0.01)
    )
    transform = Sim3(Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_matrix(), np.array([1.0, 2.0, 3.0]), 0.7)
    return ref, est.transformed(transform)


# --------------------------------------------------------------------------- end to end


def harness_command(ref: Path, est: Path, fmt: str) -> list[str]:
    """Our command as a user types it in the repository: ``python -m harness evaluate``."""
    formats = ["--ref-format", fmt, "--est-format", fmt] if fmt != "tum" else []
    return [sys.executable, "-m", "harness", "evaluate", "--ref", str(ref), "--est", str(est),
            *formats, "--json"]


def evo_command(key: str, ref: Path, est: Path, fmt: str) -> list[str]:
    tool, flags = EVO_COMMANDS[key]
    return [str(Path(sys.executable).with_name(tool)), fmt, str(ref), str(est), flags]


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run_process(command: list[str]) -> tuple[float, float, str]:
    """(wall seconds, CPU seconds, stdout) of one fresh process; a failure stops the
    benchmark. CPU time (user + system) hardly depends on what else the machine runs."""
    cpu, start = _children_cpu_s(), time.perf_counter()
    proc = subprocess.run(command, capture_output=True, text=True, cwd=REPO_ROOT)
    seconds, cpu = time.perf_counter() - start, _children_cpu_s() - cpu
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({proc.returncode}): {proc.stderr.strip()}")
    return seconds, cpu, proc.stdout


def evo_values(ref: Path, est: Path, fmt: str, tmp: Path) -> dict[str, float]:
    """evo's rmse for each of its three commands, from the results it saves (full precision)."""
    values = {}
    for key in EVO_COMMANDS:
        archive = tmp / f"evo_{key}.zip"
        run_process(evo_command(key, ref, est, fmt) + ["--save_results", str(archive), "--no_warnings"])
        with zipfile.ZipFile(archive) as results:
            values[key] = json.loads(results.read("stats.json"))["rmse"]
    return values


def our_values(record: dict, ref: Path, est: Path, fmt: str) -> dict[str, float]:
    """Our numbers for evo's three: ATE and RTE from the CLI's record; the RPE of the
    estimate scaled by the record's Sim(3) scale (what ``evo_rpe -as`` reports) from the
    library, since the record's RPE is the metric one."""
    assoc = associate(ref=io.read_trajectory(ref, fmt), est=io.read_trajectory(est, fmt))
    scaled = relative_error(assoc, scale=record["sim3_scale"])
    return {"ate_rmse_m": record["ate_rmse_m"], "rte_rmse_m": record["rte_rmse_m"],
            "rpe_sim3_trans_rmse_m": scaled.trans.rmse}


def end_to_end(name: str, ref: Path, est: Path, fmt: str, repeats: int, evo_repeats: int,
               tmp: Path) -> dict:
    """Median times of our command and of evo's three, and the values checked equal."""
    ours_s, ours_cpu, evo_s, evo_cpu = [], [], {key: [] for key in EVO_COMMANDS}, []
    record: dict = {}
    for i in range(max(repeats, evo_repeats)):
        if i < repeats:
            seconds, cpu, out = run_process(harness_command(ref, est, fmt))
            ours_s.append(seconds)
            ours_cpu.append(cpu)
            record = json.loads(out)
        if i < evo_repeats:
            evo_cpu.append(0.0)
            for key in EVO_COMMANDS:
                seconds, cpu, _ = run_process(evo_command(key, ref, est, fmt))
                evo_s[key].append(seconds)
                evo_cpu[-1] += cpu
    ours, theirs = our_values(record, ref, est, fmt), evo_values(ref, est, fmt, tmp)
    rel = max(abs(ours[k] - theirs[k]) / abs(theirs[k]) for k in EVO_COMMANDS)
    if rel > MAX_REL_DIFF:
        raise SystemExit(f"{name}: harness and evo disagree (max rel. diff {rel:.1e}): {ours} vs {theirs}")
    evo_total = [sum(runs) for runs in zip(*evo_s.values())]
    return {"name": name, "poses": record["n_est"], "ours_s": statistics.median(ours_s),
            "evo_s": statistics.median(evo_total),
            "evo_each_s": {k: statistics.median(v) for k, v in evo_s.items()},
            "ours_cpu_s": statistics.median(ours_cpu), "evo_cpu_s": statistics.median(evo_cpu),
            "rel_diff": rel, "ate_m": ours["ate_rmse_m"], "rte_m": ours["rte_rmse_m"]}


# --------------------------------------------------------------------------- in one process


def ours(ref_path: Path, est_path: Path, fmt: str) -> dict[str, float]:
    record = evaluate(ref=io.read_trajectory(ref_path, fmt), est=io.read_trajectory(est_path, fmt))
    return {k: record[k] for k in ("ate_rmse_m", "rte_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg")}


def evo_reference(ref_path: Path, est_path: Path, fmt: str) -> dict[str, float]:
    from evo.core import metrics, sync
    from evo.main_ape import ape
    from evo.main_rpe import rpe
    from evo.tools import file_interface

    if fmt == "kitti":
        ref = file_interface.read_kitti_poses_file(str(ref_path))
        est = file_interface.read_kitti_poses_file(str(est_path))
    else:
        ref = file_interface.read_tum_trajectory_file(str(ref_path))
        est = file_interface.read_tum_trajectory_file(str(est_path))
        ref, est = sync.associate_trajectories(ref, est, max_diff=0.01)
    t, r = metrics.PoseRelation.translation_part, metrics.PoseRelation.rotation_angle_deg
    frames = metrics.Unit.frames
    return {
        # evo aligns the estimate in place: each call gets its own copy.
        "ate_rmse_m": ape(ref, copy.deepcopy(est), t, align=True).stats["rmse"],
        "rte_rmse_m": ape(ref, copy.deepcopy(est), t, align=True, correct_scale=True).stats["rmse"],
        "rpe_trans_rmse_m": rpe(ref, est, t, delta=1, delta_unit=frames).stats["rmse"],
        "rpe_rot_rmse_deg": rpe(ref, est, r, delta=1, delta_unit=frames).stats["rmse"],
    }


def timed(fn: Callable[[], dict], repeats: int) -> tuple[float, dict]:
    times, result = [], {}
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def in_process(name: str, ref: Path, est: Path, fmt: str, repeats: int, evo_repeats: int) -> tuple:
    t_ours, v_ours = timed(lambda: ours(ref, est, fmt), repeats)
    t_evo, v_evo = timed(lambda: evo_reference(ref, est, fmt), evo_repeats)
    rel = {k: abs(v_ours[k] - v_evo[k]) / abs(v_evo[k]) for k in v_ours}
    rel_pos = max(rel["ate_rmse_m"], rel["rte_rmse_m"], rel["rpe_trans_rmse_m"])
    return name, t_ours, t_evo, t_evo / t_ours, rel_pos, rel["rpe_rot_rmse_deg"]


# --------------------------------------------------------------------------- report


def run(out: Path, n_poses: int, repeats: int, evo_repeats: int, library_repeats: int,
        real_root: Path) -> str:
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        ref, est = synthetic_pair(n_poses)
        ref_path, est_path = tmp / "ref.txt", tmp / "est.txt"
        io.write_tum(ref_path, ref)
        io.write_tum(est_path, est)
        cases = [(f"generated {n_poses // 1000}k-pose pair (TUM, stamps jittered)", ref_path, est_path, "tum")]
        kitti_gt = real_root / "kitti_odometry/dataset/poses/00.txt"
        kitti_est = real_root / "kitti_odometry/estimates/evo/KITTI_00_ORB.txt"
        if kitti_gt.exists() and kitti_est.exists():
            cases.append(("real KITTI 00, ORB-SLAM", kitti_gt, kitti_est, "kitti"))
        rows = [end_to_end(*case, repeats, evo_repeats, tmp) for case in cases]
        library = [in_process(*case, library_repeats, 1) for case in cases]
    text = "\n".join(report_lines(rows, library, repeats, evo_repeats, library_repeats)) + "\n"
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out, text)
    return text


def report_lines(rows: list[dict], library: list[tuple], repeats: int, evo_repeats: int,
                 library_repeats: int) -> list[str]:
    lines = [
        "# Metrics benchmark: `python -m harness evaluate` vs evo 1.38",
        "",
        "Generated by `make bench-metrics`; never edited by hand.",
        "",
        f"Machine: {platform.machine()}, {platform.processor() or 'cpu'}, Python "
        f"{platform.python_version()}.",
        "",
        "## End to end, as a user runs it",
        "",
        f"Fresh processes, imports included: the median wall time of {repeats} runs of ours and",
        f"{evo_repeats} of evo's, alternating. Ours prints ATE, RTE, RPE and the KITTI devkit",
        "errors in one command; evo needs three for the first three. evo's saved results equal",
        "ours to the relative difference shown (ATE, RTE, and RPE of the Sim(3)-scaled",
        "estimate, which is what `evo_rpe -as` reports). CPU time (user + system, median) is",
        "the view of the same runs that hardly depends on what else the machine runs.",
        "",
        "| case | poses | `harness evaluate` (s) | evo, 3 commands (s) | `evo_ape -a` | `evo_ape -as` "
        "| `evo_rpe -as` | speed-up | CPU s, ours / evo | CPU speed-up | max rel. diff |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        each = " | ".join(f"{s:.2f}" for s in r["evo_each_s"].values())
        lines.append(
            f"| {r['name']} | {r['poses']} | {r['ours_s']:.3f} | {r['evo_s']:.2f} | {each} "
            f"| {r['evo_s'] / r['ours_s']:.1f}x | {r['ours_cpu_s']:.2f} / {r['evo_cpu_s']:.2f} "
            f"| {r['evo_cpu_s'] / r['ours_cpu_s']:.1f}x | {r['rel_diff']:.1e} |"
        )
    lines += ["", "Values: " + "; ".join(
        f"{r['name']}: ATE {r['ate_m']:.6f} m, RTE {r['rte_m']:.6f} m" for r in rows) + "."]
    lines += [
        "",
        "## In one process",
        "",
        "Library calls, both files read on every call, no imports: median of "
        f"{library_repeats} runs of ours, 1 of evo's.",
        "Ours also computes the KITTI devkit errors and every summary statistic.",
        "",
        "| case | harness (s) | evo (s) | speed-up | rel. diff ATE/RTE/RPE-t | rel. diff RPE-rot |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name, t_ours, t_evo, ratio, rel_pos, rel_rot in library:
        lines.append(f"| {name} | {t_ours:.3f} | {t_evo:.3f} | {ratio:.1f}x | {rel_pos:.1e} | {rel_rot:.1e} |")
    lines += [
        "",
        "RPE-rot differs in the 8th digit on KITTI only: its files print rotations to 7 digits",
        "(det 0.99999994); evo projects each error matrix onto SO(3) (scipy) before taking the",
        "angle, the harness reads the angle off the matrix as stored.",
    ]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("reports/bench/metrics.md"))
    parser.add_argument("--poses", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=5, help="runs of our command per case")
    parser.add_argument("--evo-repeats", type=int, default=3, help="runs of evo's three commands")
    parser.add_argument("--library-repeats", type=int, default=3, help="in-process runs of ours")
    parser.add_argument("--real", type=Path, default=None, help="real samples root")
    args = parser.parse_args()
    real = args.real or real_data_root()
    print(run(args.out, args.poses, args.repeats, args.evo_repeats, args.library_repeats, real))


if __name__ == "__main__":
    main()
