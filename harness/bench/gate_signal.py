"""What the photometric error can tell about a prior, with the engine taken out.

RoMeO's gate (Eq. 2) compares a keyframe's photometric error eta' under its mono prior
with a reference. Whether any rule on eta can separate corrupted priors from clean ones is
a property of the images and the prior, not of the VO engine; this bench measures it with
ground truth in every place the engine would estimate: ground-truth poses, and eta of the
same keyframe under its ground-truth depth as the scene's own error.

For every third frame i of a sequence (neighbours i - gap and i + gap, 0.2 s away, as a
keyframe and its window edges) and every corruption kind at severities 0.33, 0.67 and 1, it computes
eta with the corrupted prior and with the ground-truth depth, at the 1/8 grid and at full
resolution and at full resolution with a gain and offset fitted per edge (exposure
changes divided out), and scores two detectors of "AbsRel > 0.15" by their AUC (the probability
that a corrupted keyframe scores above a clean one; 0.5 = chance, 1 = perfect):

- fixed reference: eta_prior / (median eta_gt of the sequence), the best a single
  eta_init can do (the paper's rule, with the reference's noise removed);
- own reference: eta_prior / eta_gt of the same frame, the scene's error divided out.

The spread of eta_gt over frames (p90 / p10) says how much scene content alone moves eta.
Writes ``reports/sweep_priors/gate_signal.md``; part of ``make sweep-priors``.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import cv2
import numpy as np

from romeo_harness.core.files import atomic_write_text
from romeo_harness.methods.priors.noise import CORRUPTION_KINDS, corrupted_noise, noisy_depth
from romeo_harness.methods.romeo.gate import photometric_error
from romeo_harness.methods.romeo.guidance import pool_inverse_depth, prior_abs_rel
from romeo_harness.methods.vo import KeyframeView, WindowView
from romeo_harness.run.job import dataset_class
from romeo_harness.run.provenance import collect_provenance, now_utc
from romeo_harness.run.sweep import load_sweep

SEVERITIES = (0.33, 0.67, 1.0)
# how eta is measured: (label, resolution, brightness model)
MEASURES = (("grid", "grid", "none"), ("full", "full", "none"), ("full+affine", "full", "affine"))
GRID_FACTOR = 8
GAP_S, STRIDE = 0.2, 3  # neighbours 0.2 s before and after (2 frames on KITTI, 6 at 30 fps)


def auc(positive: np.ndarray, negative: np.ndarray) -> float:
    """P(a positive scores above a negative), ties counted half (Mann-Whitney)."""
    positive, negative = np.asarray(positive, float), np.asarray(negative, float)
    if not len(positive) or not len(negative):
        return float("nan")
    greater = (positive[:, None] > negative[None, :]).mean()
    ties = (positive[:, None] == negative[None, :]).mean()
    return float(greater + 0.5 * ties)


def _grey(frame, height: int, width: int) -> np.ndarray:
    image = frame.image if frame.image.ndim == 2 else cv2.cvtColor(frame.image, cv2.COLOR_RGB2GRAY)
    return image[:height, :width].astype(np.float32) / 255.0


def sequence_rows(dataset: str, root: str, sequence: str, corrupted_abs_rel: float) -> list[dict]:
    """One row per (frame, kind, severity): AbsRel, eta under GT depth and under the prior."""
    seq = dataset_class(dataset)(Path(root)).load(sequence)
    frames = list(seq)
    camera = frames[0].camera
    height, width = (camera.height // GRID_FACTOR) * GRID_FACTOR, (camera.width // GRID_FACTOR) * GRID_FACTOR
    working = camera.cropped(0, 0, width, height)
    grid_shape = (height // GRID_FACTOR, width // GRID_FACTOR)
    grid_cam = working.resized(grid_shape[1], grid_shape[0])
    stamps = seq.gt.timestamps_s
    cam_from_world = [np.linalg.inv(seq.gt.world_from_cam[int(np.argmin(np.abs(stamps - f.timestamp_s)))])
                      for f in frames]
    gap = max(1, round(GAP_S / float(np.median(np.diff([f.timestamp_s for f in frames])))))
    rows = []
    for i in range(gap, len(frames) - gap, STRIDE):
        gt_depth = frames[i].depth_m[:height, :width]
        rho_gt = pool_inverse_depth(gt_depth, GRID_FACTOR, grid_shape)
        views = tuple(KeyframeView(frames[k].index, _grey(frames[k], height, width), cam_from_world[k], rho_gt)
                      for k in (i - gap, i + gap, i))
        window = WindowView(views, grid_shape, (grid_cam.fx, grid_cam.fy, grid_cam.cx, grid_cam.cy),
                            working, edge_radius=2, n_keyframes=len(views))
        eta_gt = {name: photometric_error(window, 2, None, res, bright) for name, res, bright in MEASURES}
        for kind in CORRUPTION_KINDS:
            for severity in SEVERITIES:
                prior = noisy_depth(frames[i].depth_m, corrupted_noise(kind, severity), 0, frames[i].index)
                prior = prior[:height, :width]
                rho = pool_inverse_depth(prior, GRID_FACTOR, grid_shape)
                row = {"sequence": f"{dataset}/{sequence}", "frame": frames[i].index, "kind": kind,
                       "severity": severity, "abs_rel": prior_abs_rel(prior, gt_depth)}
                for name, res, bright in MEASURES:
                    row[f"eta_gt_{name}"] = eta_gt[name]
                    row[f"eta_prior_{name}"] = photometric_error(window, 2, rho, res, bright)
                rows.append(row)
    for row in rows:
        row["corrupted"] = row["abs_rel"] > corrupted_abs_rel
    return rows


def summarise(rows: list[dict]) -> list[list[str]]:
    """Per (sequence, kind), severities pooled: corrupted share, spread of eta_gt and both
    detectors' AUC per resolution."""
    import pandas as pd

    table = pd.DataFrame(rows)
    out = []
    for (sequence, kind), group in table.groupby(["sequence", "kind"], sort=False):
        corrupted = group["corrupted"].to_numpy(bool)
        cells = [sequence, kind, f"{corrupted.mean():.2f}"]
        for name, _, _ in MEASURES:
            gt, prior = group[f"eta_gt_{name}"].to_numpy(float), group[f"eta_prior_{name}"].to_numpy(float)
            spread = np.nanpercentile(gt, 90) / np.nanpercentile(gt, 10)
            fixed, own = prior / np.nanmedian(gt), prior / gt
            cells += [f"{spread:.1f}", _auc(fixed, corrupted), _auc(own, corrupted)]
        out.append(cells)
    return out


def _auc(score: np.ndarray, corrupted: np.ndarray) -> str:
    ok = np.isfinite(score)
    value = auc(score[ok & corrupted], score[ok & ~corrupted])
    return "--" if not np.isfinite(value) else f"{value:.2f}"


def render(summary: list[list[str]], corrupted_abs_rel: float) -> str:
    prov = collect_provenance()
    header = ["sequence", "kind", "corrupted share"]
    header += [f"{name}: {what}" for name, _, _ in MEASURES
               for what in ("eta_gt p90/p10", "AUC fixed ref", "AUC own ref")]
    lines = [
        "# What the photometric error can tell about a prior (ground-truth poses, no engine)",
        "",
        "Generated by `make sweep-priors` (`python -m romeo_harness.bench.gate_signal`); never edited by hand.",
        f"Every {STRIDE}rd frame, with neighbours {GAP_S:g} s before and after and ground-truth "
        "poses; each corruption kind at severities " + ", ".join(f"{s:g}" for s in SEVERITIES) + " pooled. "
        f"Corrupted: AbsRel > {corrupted_abs_rel:g}. AUC: the chance that a corrupted keyframe's score beats a "
        "clean one's (0.5 = chance). Fixed ref: eta_prior over the sequence's median eta_gt (a perfect eta_init); "
        "own ref: eta_prior over the same frame's eta_gt. eta_gt p90/p10: how much the scene alone moves eta.",
        "",
        f"- date: {now_utc()}; git commit: {prov['git_commit']} (dirty: {prov['git_dirty']})",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
        *("| " + " | ".join(row) + " |" for row in summary),
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", default="configs/experiments/sweep_priors.yaml",
                        help="the sweep file: its sequences and corruption threshold")
    parser.add_argument("--out", default="reports/sweep_priors/gate_signal.md")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    from romeo_harness.run.experiment import dataset_roots

    conf, grid, _ = load_sweep(args.sweep)
    roots = dataset_roots(conf)
    tasks = [(ds.name, str(roots[ds.name]), name, grid.corrupted_abs_rel)
             for ds in conf.datasets for name in ds.sequences]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = [row for part in pool.map(sequence_rows, *zip(*tasks)) for row in part]
    atomic_write_text(Path(args.out), render(summarise(rows), grid.corrupted_abs_rel))
    print(args.out)


if __name__ == "__main__":
    main()
