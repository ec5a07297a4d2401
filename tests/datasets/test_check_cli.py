"""``python -m harness datasets check``: says what is missing, sequence by sequence."""

from __future__ import annotations

import subprocess
import sys

from romeo_harness.cli import main
from tests.conftest import REPO
from tests.datasets.conftest import need
from tests.datasets.layouts import make_kitti


def test_real_euroc_sample_reports_missing_images_and_gt(real_data, capsys):
    root = need(real_data / "euroc_mav" / "V1_01_easy").parent
    code = main(["datasets", "check", "--dataset", "euroc", "--root", str(root),
                 "--sequence", "V1_01_easy"])
    out = capsys.readouterr().out.splitlines()
    assert code == 2
    assert ("V1_01_easy: mav0/cam0/data.csv lists 95 frames but 45 images are missing "
            "(first: mav0/cam0/data/1403715275762142976.png)") in out
    assert any(line.startswith("V1_01_easy: mav0/state_groundtruth_estimate0/data.csv: ground truth "
                               "not found") for line in out)


def test_broken_layout_via_subprocess(tmp_path):
    make_kitti(tmp_path, "00")
    make_kitti(tmp_path, "01")
    (tmp_path / "dataset" / "sequences" / "00" / "calib.txt").unlink()
    (tmp_path / "dataset" / "sequences" / "00" / "image_2" / "000001.png").unlink()
    (tmp_path / "dataset" / "sequences" / "00" / "image_2" / "000003.png").unlink()
    result = subprocess.run(
        [sys.executable, "-m", "harness", "datasets", "check", "--dataset", "kitti", "--root",
         str(tmp_path)], capture_output=True, text=True, cwd=REPO, timeout=120,
    )
    lines = result.stdout.splitlines()
    assert result.returncode == 2, result.stderr
    assert "00: times.txt lists 4 frames but 2 images are missing (first: image_2/000001.png)" in lines
    assert "00: calib.txt: file not found" in lines
    assert "01: ok" in lines
    assert "1 of 2 sequences ok under " + str(tmp_path) in lines


def test_clean_layout_exits_zero(tmp_path, capsys):
    make_kitti(tmp_path, "04")
    assert main(["datasets", "check", "--dataset", "kitti", "--root", str(tmp_path)]) == 0
    assert "04: ok" in capsys.readouterr().out


def test_empty_root_and_bad_option(tmp_path, capsys):
    assert main(["datasets", "check", "--dataset", "tum_rgbd", "--root", str(tmp_path)]) == 2
    assert "no tum_rgbd sequence folders found" in capsys.readouterr().out
    assert main(["datasets", "check", "--dataset", "kitti", "--root", str(tmp_path),
                 "--dataset-set", "camra=image_3"]) == 2
    assert "did you mean 'camera'" in capsys.readouterr().err


def test_dataset_options_are_spelled_as_in_run(tmp_path, capsys):
    """--dataset-set, as `run` spells it; the old --set still works, with a warning."""
    make_kitti(tmp_path, "00")
    args = ["datasets", "check", "--dataset", "kitti", "--root", str(tmp_path)]
    assert main([*args, "--dataset-set", "camera=image_3"]) == 2
    assert "sequences/00 has image_2 only; set camera: image_2" in capsys.readouterr().out
    assert main([*args, "--set", "camera=image_3", "--set", "camera=image_2"]) == 0
    captured = capsys.readouterr()
    assert "00: ok" in captured.out  # the later value wins, as with --dataset-set
    assert "warning: --set is deprecated here; use --dataset-set" in captured.err


def test_grey_only_kitti_download_says_which_camera_to_set(real_sequences, capsys):
    """The real KITTI 00 sample has image_0 only; the default camera is image_2."""
    root = need(real_sequences / "kitti_odometry")
    args = ["datasets", "check", "--dataset", "kitti", "--root", str(root), "--sequence", "00"]
    assert main(args) == 2
    out = capsys.readouterr().out.splitlines()
    assert ("00: image_2: not found; sequences/00 has image_0 only; set camera: image_0 "
            "(--dataset-set camera=image_0)") in out
    assert not any("missing" in line for line in out)
    assert main([*args, "--dataset-set", "camera=image_0"]) == 0
    assert "00: ok" in capsys.readouterr().out
