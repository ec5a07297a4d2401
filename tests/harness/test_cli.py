"""The evaluate CLI: JSON keys scripts depend on, and the bad-input corpus (exit 2, one line)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from romeo_harness.cli import main
from tests.conftest import BAD_INPUT, REPO

JSON_KEYS = {"ate_rmse_m", "rte_rmse_m", "sim3_scale", "n_matched", "rpe_trans_rmse_m", "rpe_rot_rmse_deg"}


def test_json_output_has_the_documented_keys(real_data, capsys):
    ref = real_data / "tum_rgbd/rgbd_dataset_freiburg1_xyz/groundtruth.txt"
    est = real_data / "tum_rgbd/estimates/evo/freiburg1_xyz-rgbdslam.txt"
    assert main(["evaluate", "--ref", str(ref), "--est", str(est), "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert JSON_KEYS <= record.keys()
    assert record["n_matched"] == 785
    assert 0 < record["ate_rmse_m"] < 0.05


def test_summary_and_kitti_times(real_data, capsys):
    gt = real_data / "kitti_odometry/dataset/poses/09.txt"
    est = real_data / "kitti_odometry/estimates/kitti-odom-eval/example_0/09.txt"
    argv = ["evaluate", "--ref", str(gt), "--est", str(est), "--ref-format", "kitti", "--est-format", "kitti"]
    # Without times.txt both use frame indices; the estimate's index column starts at 2.
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "matched 1589 of 1589" in out and "KITTI devkit" in out and "t_rel" in out
    # 00's times.txt has 4541 stamps for 09's 1591 unindexed poses: refused, not guessed.
    times = real_data / "kitti_odometry/dataset/sequences/00/times.txt"
    assert main(argv + ["--ref-times", str(times)]) == 2
    assert "cannot tell which frames are missing" in capsys.readouterr().err


# (file(s), format, expected text in the one-line error)
BAD_CASES = [
    ("malformed_value.txt", "tum", "malformed_value.txt:5: 'oops' is not a number"),
    ("wrong_column_count.txt", "tum", "wrong_column_count.txt:2: 7 values, expected 8 like line 1"),
    ("nan_value.txt", "tum", "nan_value.txt:2: NaN or infinite value"),
    ("duplicate_timestamp.txt", "tum", "duplicate_timestamp.txt:2: timestamp 1305031102.160407 duplicates line 1"),
    ("unsorted_timestamps.txt", "tum", "unsorted_timestamps.txt:3: timestamp 1305031102.1 is earlier than line 2"),
    ("nanosecond_stamps.txt", "tum", "nanosecond_stamps.txt:1: timestamp 1403715274312143104 looks like nanoseconds"),
    ("empty.txt", "tum", "empty.txt: no poses found"),
    ("only_comments.txt", "tum", "only_comments.txt: no poses found"),
    ("non_unit_quaternion.txt", "tum", "non_unit_quaternion.txt:2: quaternion norm 1.173848"),
    ("kitti_wrong_columns.txt", "kitti", "kitti_wrong_columns.txt:2: 13 values, expected 12 like line 1"),
    ("kitti_not_rotation.txt", "kitti", "kitti_not_rotation.txt:2: rotation block is not a rotation"),
    ("euroc_malformed.csv", "euroc", "euroc_malformed.csv:3: 'x' is not a number"),
    ("binary_file.txt", "tum", "binary_file.txt: not a text file"),
    ("does_not_exist.txt", "tum", "does_not_exist.txt: file not found"),
]


@pytest.mark.parametrize("name,fmt,expected", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_bad_input_is_one_line_exit_2(name, fmt, expected, capsys):
    good = BAD_INPUT / "no_overlap_ref.txt"
    path = BAD_INPUT / name
    code = main(["evaluate", "--ref", str(good), "--est", str(path), "--est-format", fmt])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert expected in err, err


def test_no_overlap_in_time_is_one_line_exit_2(capsys):
    code = main(["evaluate", "--ref", str(BAD_INPUT / "no_overlap_ref.txt"), "--est", str(BAD_INPUT / "no_overlap_est.txt")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "no estimate pose within 0.01 s of a reference pose" in err
    assert "no_overlap_est.txt against " in err and "no_overlap_ref.txt" in err  # names both files


def _tum(path, stamps) -> str:
    path.write_text("".join(f"{t:.9f} {0.1 * k} {0.05 * k * k} {0.01 * k} 0 0 0 1\n"
                            for k, t in enumerate(stamps)))
    return str(path)


def test_a_file_in_another_time_unit_says_so(tmp_path, capsys):
    """Unix-time nanoseconds in a TUM file are caught by the parser; stamps from the start
    of the recording in milliseconds parse, then overlap nothing, and the message names
    the likely cause."""
    seconds = [1.0 + 0.1 * k for k in range(20)]
    ref = _tum(tmp_path / "ref.txt", seconds)
    est = _tum(tmp_path / "est_ms.txt", [t * 1e3 for t in seconds])
    assert main(["evaluate", "--ref", ref, "--est", est]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "est_ms.txt against " in err
    assert "the estimate's stamps are about 1000 times the other's: milliseconds read as seconds?" in err


def test_too_few_poses_to_align_names_the_files(tmp_path, capsys):
    ref = _tum(tmp_path / "ref.txt", [0.0, 0.1, 0.2, 0.3])
    est = _tum(tmp_path / "two.txt", [0.0, 0.1])
    assert main(["evaluate", "--ref", ref, "--est", est]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "two.txt against " in err and "need at least 3 poses" in err


def test_degenerate_alignment_is_one_line_exit_2(tmp_path, capsys):
    line = "\n".join(f"{i}.0 {i}.0 0 0 0 0 0 1" for i in range(5))
    path = tmp_path / "line.txt"
    path.write_text(line + "\n")
    assert main(["evaluate", "--ref", str(path), "--est", str(path)]) == 2
    assert "collinear" in capsys.readouterr().err


def test_real_process_exit_status_and_no_traceback():
    """The module entry point itself (not only main()) exits 2 without a traceback."""
    proc = subprocess.run(
        [sys.executable, "-m", "harness", "evaluate", "--ref", str(BAD_INPUT / "no_overlap_ref.txt"),
         "--est", str(BAD_INPUT / "nan_value.txt")],
        capture_output=True, text=True, cwd=REPO,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "nan_value.txt:2" in proc.stderr


def test_evaluate_imports_numpy_but_not_scipy_or_the_rest_of_the_project():
    """A fresh `evaluate` process pays for numpy only: scipy.spatial alone costs about half a
    second, the run and report layers far more."""
    script = (
        "import sys\n"
        "from romeo_harness.cli import main\n"
        f"main(['evaluate', '--ref', {str(BAD_INPUT / 'no_overlap_ref.txt')!r}, "
        f"'--est', {str(BAD_INPUT / 'no_overlap_ref.txt')!r}, '--json'])\n"
        "heavy = ('scipy', 'pandas', 'torch', 'matplotlib', 'yaml', 'romeo_harness.run',\n"
        "         'romeo_harness.report', 'romeo_harness.datasets', 'romeo_harness.methods')\n"
        "print([m for m in sys.modules if m.split('.')[0] in heavy or m.startswith(heavy)])\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    record, loaded = proc.stdout.strip().splitlines()
    assert json.loads(record)["n_matched"] == 3
    assert loaded == "[]"
