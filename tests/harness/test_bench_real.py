"""Rung 5's table (harness/bench/real.py), on made-up scores."""

from romeo_harness.bench.real import RealScore, render


def _score(method, dataset, sequence, rte_m, path_m=100.0, status="ok"):
    return RealScore(method, dataset, sequence, 150, 512, 320, status, path_m, rte_m,
                     100 * rte_m / path_m, 1.0, 0.01, 0.1, 2.0)


def test_goals_compare_with_the_blind_baseline_and_kittis_two_percent():
    scores = [_score("DROID-VO (DIS)", "kitti", "00", 1.5), _score("DROID-VO (XFeat)", "kitti", "00", 2.5),
              _score("constant_velocity", "kitti", "00", 9.0),
              _score("DROID-VO (DIS)", "tum_rgbd", "rgbd_dataset_freiburg3_teddy", 0.3, 2.0),
              _score("constant_velocity", "tum_rgbd", "rgbd_dataset_freiburg3_teddy", 0.2, 2.0)]
    goals = render(scores).split("## Goals")[1]
    assert ("kitti/00: DROID-VO (DIS) beats constant_velocity (RTE 1.5000 vs 9.0000 m); "
            "RTE 1.50 % of the path, goal < 2.0 %: met") in goals
    assert "kitti/00: DROID-VO (XFeat) beats constant_velocity (RTE 2.5000 vs 9.0000 m); RTE 2.50 %" in goals
    assert "goal < 2.0 %: not met" in goals
    assert "teddy: DROID-VO (DIS) does not beat constant_velocity" in goals
    assert "teddy: DROID-VO (XFeat)" not in goals  # no row, no verdict


def test_a_lost_track_never_counts_as_beating_the_baseline():
    scores = [_score("DROID-VO (DIS)", "kitti", "00", 0.1, status="lost"),
              _score("constant_velocity", "kitti", "00", 9.0)]
    assert "DROID-VO (DIS) does not beat" in render(scores)


def test_a_published_reference_is_compared_with_the_baseline_and_shows_no_fps():
    from romeo_harness.bench.real import REFERENCES

    rpy = ("tum_rgbd", "rgbd_dataset_freiburg1_rpy")
    [(label, _)] = REFERENCES[rpy]
    read = RealScore(label, *rpy, 30, 320, 240, "ok", 0.09, 0.0061, 6.7, 1.0, 0.008, 0.57, None)
    md = render([_score("constant_velocity", *rpy, 0.0047, 0.09), read])
    row = next(line for line in md.splitlines() if f"| {label} |" in line)
    assert row.endswith("| -- |")  # read, not run: no FPS
    assert (f"rgbd_dataset_freiburg1_rpy: {label} does not beat constant_velocity "
            "(RTE 0.0061 vs 0.0047 m)") in md.split("## Goals")[1]
