"""A seventh dataset with no edit to the project: the installed-package example of
datasets/README.md (adapter, YAML, entry point) on a temporary sys.path entry, run
through ``python -m harness run``, ``evaluate`` and ``table vo``.

The package is "installed" the way pip leaves it: a ``*.dist-info`` folder holding
METADATA and entry_points.txt beside the package, which importlib.metadata finds on
sys.path (here: PYTHONPATH of the subprocesses).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import cv2
import numpy as np
import pytest

from romeo_harness.core.formats import write_tum
from romeo_harness.run.plugins import DATASET_ENTRY_POINTS, DATASETS
from tests.conftest import REPO
from tests.helpers_sequences import random_image, smooth_gt, tiny_camera

KEY = "frame_folder"
PACKAGE = "frame_folder_dataset"
SEQUENCE = "walk"
N_FRAMES = 20


def _readme_block(language: str, first_line: str) -> str:
    """The fenced block of datasets/README.md that starts with ``first_line``."""
    readme = (REPO / "datasets" / "README.md").read_text(encoding="utf-8")
    pattern = rf"```{language}\n({re.escape(first_line)}\n.*?)```"
    match = re.search(pattern, readme, re.S)
    assert match, f"datasets/README.md has no {language} block starting {first_line!r}"
    return match.group(1)


def install_example(site: Path) -> Path:
    """Write the README's package under ``site`` as pip would install it; returns its folder."""
    package = site / PACKAGE
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "adapter.py").write_text(_readme_block("python", f"# {PACKAGE}/adapter.py"))
    (package / f"{KEY}.yaml").write_text(_readme_block("yaml", f"# {PACKAGE}/{KEY}.yaml"))
    project = tomllib.loads(_readme_block("toml", "# pyproject.toml of the package"))
    points = project["project"]["entry-points"][DATASET_ENTRY_POINTS]
    dist_info = site / f"{PACKAGE}-0.1.dist-info"
    dist_info.mkdir()
    (dist_info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {PACKAGE}\nVersion: 0.1\n")
    lines = [f"[{DATASET_ENTRY_POINTS}]", *(f"{name} = {target}" for name, target in points.items())]
    (dist_info / "entry_points.txt").write_text("\n".join(lines) + "\n")
    return package


def write_walk(root: Path) -> Path:
    """One sequence in the example's layout: random-texture images and a smooth GT."""
    folder = root / SEQUENCE
    (folder / "images").mkdir(parents=True)
    gt = smooth_gt(N_FRAMES, seed=7)
    for i in range(N_FRAMES):
        cv2.imwrite(str(folder / "images" / f"{i:06d}.png"), random_image(7, i))
    (folder / "times.txt").write_text("".join(f"{t:.6f}\n" for t in gt.timestamps_s))
    cam = tiny_camera()
    (folder / "calibration.txt").write_text(f"{cam.fx} {cam.fy} {cam.cx} {cam.cy}\n")
    write_tum(folder / "groundtruth.txt", gt)
    return folder


def _harness(site: Path, *args: str) -> subprocess.CompletedProcess:
    inherited = [os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else []
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), *inherited, str(REPO)])}
    result = subprocess.run([sys.executable, "-m", "harness", *args], capture_output=True,
                            text=True, cwd=REPO, env=env, timeout=120)
    assert result.returncode == 0, f"{args[0]}: {result.stdout}\n{result.stderr}"
    return result


def test_registry_finds_the_entry_point_without_importing_it(tmp_path, monkeypatch):
    package = install_example(tmp_path / "site")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    assert KEY in DATASETS.names()
    entry = DATASETS.entry(KEY)
    assert entry.target == f"{PACKAGE}.adapter:FrameFolder" and PACKAGE in entry.origin
    assert entry.config == package / f"{KEY}.yaml"  # the YAML beside the adapter's module
    assert f"{PACKAGE}.adapter" not in sys.modules  # listing and lookup import nothing
    assert DATASETS.info(KEY).display_name == "Frame folders"  # this imports the adapter
    for module in (f"{PACKAGE}.adapter", PACKAGE):  # leave no trace of the package behind
        sys.modules.pop(module)


def test_seventh_dataset_runs_evaluates_and_gets_a_table_column(tmp_path):
    site = tmp_path / "site"
    install_example(site)
    walk = write_walk(tmp_path / "data")
    store = tmp_path / "store"
    record = store / "runs" / KEY / SEQUENCE / "gt_noisy" / "trial_0"

    listed = _harness(site, "ls", "datasets").stdout.split()
    assert KEY in listed and "kitti" in listed
    ran = _harness(site, "run", "--method", "gt_noisy", "--dataset", KEY, "--root",
                   str(walk.parent), "--sequence", SEQUENCE, "--out", str(record))
    assert "ok" in ran.stdout
    metrics = json.loads((record / "metrics.json").read_text())
    assert metrics["status"] == "ok" and metrics["n_frames"] == N_FRAMES

    evaluated = _harness(site, "evaluate", "--ref", str(walk / "groundtruth.txt"),
                         "--est", str(record / "trajectory.txt"), "--json")
    errors = json.loads(evaluated.stdout)
    # gt_noisy's default noise (2 mm per pose, a 2 mm random walk over 20 frames)
    assert errors["n_matched"] == N_FRAMES and 0 < errors["ate_rmse_m"] < 0.05
    assert errors["ate_rmse_m"] == pytest.approx(metrics["ate_rmse_m"], rel=1e-9)

    _harness(site, "table", "vo", "--records", str(store), "--out", str(tmp_path / "tables"),
             "--with-paper", "--formats", "md,csv")
    md = (tmp_path / "tables" / "vo.md").read_text()
    header = next(line for line in md.splitlines() if line.startswith("| Method"))
    assert header.rstrip(" |").endswith("| Frame folders")  # after the paper's columns
    assert "Not evaluated in the paper: Frame folders (frame_folder)" in md
    csv = (tmp_path / "tables" / "vo.csv").read_text().splitlines()
    columns = csv[0].split(",")
    ours = dict(zip(columns, next(r for r in csv if r.startswith("gt_noisy,")).split(",")))
    assert float(ours[f"{KEY}_ate"]) == pytest.approx(metrics["ate_rmse_m"], rel=1e-9)
    assert float(ours[f"{KEY}_rte"]) == pytest.approx(metrics["rte_rmse_m"], rel=1e-9)
    assert ours["kitti_ate_flag"] == "missing"
    paper = dict(zip(columns, next(r for r in csv if r.startswith("romeo_vo,")).split(",")))
    assert paper["source"] == "paper" and paper[f"{KEY}_ate_flag"] == "missing"
    assert np.isfinite(float(paper["kitti_ate"]))  # the published columns are unchanged
