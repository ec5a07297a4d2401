"""Report figures: real files (PNG with content, PDF), drawn from a real results store."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from romeo_harness.core.geometry import se3_from_rt
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.report.export.record import ExportError, read_record, sequence_records
from romeo_harness.report.figures import (
    FigureError,
    plot_error_along_trajectory,
    plot_residual_flow,
    plot_trajectories_top_down,
    save_figure,
    write_sequence_figures,
)
from romeo_harness.report.figures.plane import top_down_plane
from romeo_harness.report.figures.plots import align_to_gt
from romeo_harness.report.figures.sequence import residuals_of
from tests.reports.conftest import DATASET, SEQUENCE

REPO = Path(__file__).resolve().parents[2]
FIGURES = ("trajectories", "error_along_trajectory", "residual_flow")


def assert_real_png(path: Path) -> None:
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert image is not None and image.shape[0] > 200 and image.shape[1] > 200, path
    assert image.std() > 10, f"{path} is nearly blank"
    colours = np.unique(image.reshape(-1, 3), axis=0)
    assert len(colours) > 20, f"{path} has only {len(colours)} colours"


def assert_real_pdf(path: Path) -> None:
    data = path.read_bytes()
    assert data[:4] == b"%PDF" and len(data) > 2000 and b"%%EOF" in data[-64:], path


def test_sequence_figures_from_a_real_store(tiny_store: Path, tmp_path: Path) -> None:
    result = write_sequence_figures(tiny_store, DATASET, SEQUENCE, tmp_path / "figs")
    assert sorted(result.written) == sorted(FIGURES) and not result.skipped
    for name in FIGURES:
        png, pdf = result.written[name]
        assert png == tmp_path / "figs" / f"fig_{name}.png" and pdf.suffix == ".pdf"
        assert_real_png(png)
        assert_real_pdf(pdf)


def test_figure_numbers_are_the_stored_metrics(tiny_store: Path, tum_sequence) -> None:
    """The RMSE in each legend is computed as the store computed ATE and RTE."""
    for record in sequence_records(tiny_store, DATASET, SEQUENCE):
        metrics = json.loads((record.record_dir / "metrics.json").read_text())
        sim3 = align_to_gt(tum_sequence.gt, record.trajectory, "sim3")
        se3 = align_to_gt(tum_sequence.gt, record.trajectory, "se3")
        assert sim3.rmse_m == pytest.approx(metrics["rte_rmse_m"], rel=1e-9)
        assert se3.rmse_m == pytest.approx(metrics["ate_rmse_m"], rel=1e-9)
        assert sim3.scale == pytest.approx(metrics["sim3_scale"], rel=1e-9)


def test_residuals_pool_trials_with_different_round_counts(gt_depth_record: Path, tmp_path) -> None:
    record = read_record(gt_depth_record)
    longer = np.array([[2.0, 1.0, 0.5, 0.4, 0.3, 0.3]])
    other = replace(record, trial=1, diagnostics={"residual_flow_px": longer})
    residuals, per_round = residuals_of([record, other])
    assert residuals["gt_depth"].shape == (3, 6) and per_round == {"gt_depth": 2}
    assert np.isnan(residuals["gt_depth"][:2, 4:]).all()
    fig = plot_residual_flow(residuals, ba_iterations_per_round=per_round, title="pooled")
    ax = fig.axes[0]
    np.testing.assert_allclose(ax.lines[0].get_xdata(), [0, 2, 4, 6, 8, 10])
    np.testing.assert_allclose(ax.lines[0].get_ydata()[:2], [np.mean([1.5, 1.2, 2.0]),
                                                             np.mean([0.8, 0.6, 1.0])])
    assert ax.get_xlabel() == "BA iterations before the flow step"
    png, _ = save_figure(fig, tmp_path / "residual")
    assert_real_png(png)


def _tilted_loop(n: int = 60) -> Trajectory:
    t = np.linspace(0, 2 * np.pi, n)
    flat = np.column_stack([3 * np.cos(t), 1.5 * np.sin(t), 0.02 * np.sin(5 * t)])
    tilt = Rotation.from_rotvec([0.6, -0.3, 0.2]).as_matrix()
    # Cameras look along the loop with their y axis down the plane's normal (upright).
    rot = np.stack([tilt @ Rotation.from_euler("zx", [a, -90], degrees=True).as_matrix()
                    for a in t])
    return Trajectory(t, se3_from_rt(rot, flat @ tilt.T + [1.0, 2.0, 3.0]))


def test_top_down_plane_finds_the_dominant_plane_seen_from_above() -> None:
    gt = _tilted_loop()
    plane = top_down_plane(gt)
    tilt = Rotation.from_rotvec([0.6, -0.3, 0.2]).as_matrix()
    assert plane.source == "pca"
    assert abs(plane.normal @ tilt[:, 2]) > 0.999
    assert plane.normal @ tilt[:, 2] > 0  # the side the cameras' up axis points to
    a, b = plane.basis
    assert np.linalg.det(np.stack([a, b, plane.normal])) == pytest.approx(1.0)  # not mirrored
    xy = plane.project(gt.positions_m)
    assert np.ptp(xy[:, 0]) == pytest.approx(6.0, rel=0.01)
    assert np.ptp(xy[:, 1]) == pytest.approx(3.0, rel=0.01)
    # Gravity given along a world axis: the other two axes, right-handed about up.
    up_z = top_down_plane(gt, up=np.array([0.0, 0.0, 1.0]))
    assert up_z.labels == ("x [m]", "y [m]") and up_z.source == "gravity"
    general = top_down_plane(gt, up=tilt[:, 2])
    assert np.linalg.det(np.stack([*general.basis, general.normal])) == pytest.approx(1.0)
    np.testing.assert_allclose(general.normal, tilt[:, 2], atol=1e-12)


def test_plots_refuse_missing_inputs() -> None:
    gt = _tilted_loop()
    with pytest.raises(FigureError, match="ground truth"):
        plot_trajectories_top_down(None, {"a": gt})
    with pytest.raises(FigureError, match="at least one estimate"):
        plot_error_along_trajectory(gt, {})
    with pytest.raises(FigureError, match=r"\(keyframes, rounds\)"):
        plot_residual_flow({"a": np.array([1.0, 2.0])})
    with pytest.raises(FigureError, match="x_axis"):
        plot_error_along_trajectory(gt, {"a": gt}, x_axis="frames")


def test_unalignable_estimate_is_listed_not_drawn(tmp_path: Path) -> None:
    gt = _tilted_loop()
    static = Trajectory(gt.timestamps_s, np.tile(np.eye(4), (len(gt), 1, 1)))
    later = Trajectory(gt.timestamps_s + 100.0, gt.world_from_cam)
    fig = plot_trajectories_top_down(gt, {"gt copy": gt, "static": static, "later": later},
                                     up=np.array([0.0, 0.0, 1.0]))
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert any(label.startswith("gt copy: RTE ") for label in labels)
    assert any(label.startswith("static: not aligned") for label in labels)
    assert any(label.startswith("later: not aligned") for label in labels)
    png, pdf = save_figure(fig, tmp_path / "traj")
    assert_real_png(png)
    assert_real_pdf(pdf)
    fig = plot_error_along_trajectory(gt, {"gt copy": gt}, x_axis="time")
    assert fig.axes[-1].get_xlabel() == "time [s]"


def test_cli_skips_the_residual_figure_of_runs_without_diagnostics(tiny_store: Path,
                                                                    tmp_path: Path) -> None:
    store = tmp_path / "store"
    rel = Path("runs") / DATASET / SEQUENCE / "gt_noisy" / "trial_0"
    shutil.copytree(tiny_store / rel, store / rel)
    out = tmp_path / "cli"
    ok = subprocess.run([sys.executable, "-m", "harness", "figures", "--store", str(store),
                         "--out", str(out)], cwd=REPO, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert "residual_flow skipped (no run records diagnostics residual_flow_px)" in ok.stdout
    for name in ("trajectories", "error_along_trajectory"):
        assert_real_png(out / DATASET / SEQUENCE / f"fig_{name}.png")
        assert_real_pdf(out / DATASET / SEQUENCE / f"fig_{name}.pdf")
    assert not (out / DATASET / SEQUENCE / "fig_residual_flow.png").exists()
    bad = subprocess.run([sys.executable, "-m", "harness", "figures", "--store", str(store),
                          "--out", str(out), "--sequence", SEQUENCE],
                         cwd=REPO, capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr == "error: --sequence needs --dataset\n"
    with pytest.raises(ExportError, match="no complete results record"):
        write_sequence_figures(store, DATASET, "absent", tmp_path / "none")
