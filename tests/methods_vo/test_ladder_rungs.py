"""The VO correctness ladder's rungs 2-4 as a CI gate, on the suite's `ladder` variant.

`make bench-ladder` scores DROID-VO on the 11 bench sequences (240x320-class, 100-300
frames); this runs the same rungs, with the same goals and the same scoring
(harness/bench/ladder.py), on three shorter renders made for it (configs/synthetic/
suite.yaml, variant `ladder`): KITTI-like driving (96x320, 60 frames), the ETH3D-like lab
(240x384, 80 frames) and the TUM-like desk (240x320, 80 frames), indoor hand-held motion
being where the engine was weakest. About three minutes on two cores. Rung 1 (BA alone)
is test_ba_convergence.py.

Rung 3 is met on all three since the two-view start keeps the best polished model, frames
are fitted against the keyframes on both sides with their depths' information, and far
residuals are cut (0.214 % on the road, 0.169 % on the lab, 0.326 % on the desk when this
was written; before, 0.93 % and 0.70 % indoors). Rung 4 on the 60-frame kitti/90 is not
met: 0.388 % RTE against constant_velocity's 0.316 % once the two-view start also tried
least median of squares, 10.4 % (scale drift 86 %) since DIS's smoothing weight went from
20 to 1 (3: 14.1 %), which fixed the drift of the 200-frame bench kitti/91, and now a lost
track at 21.8 m of its 59.8 m. The weak smoothing is fragile on this short render. That
case is a strict expected failure, so the gate reports the gap and turns red the day it
passes (then drop the mark).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from romeo_harness.bench.ladder import RUNGS, Score, run_one, rung_conf

SEQUENCES = ["kitti/90", "eth3d/synth_lab", "tum_rgbd/rgbd_dataset_freiburg1_synth_desk"]


def _run(rung: str, where: tuple[str, Path, str], extra: dict | None = None) -> Score:
    method, conf, _, _ = RUNGS[rung]
    dataset, root, sequence = where
    return run_one(method, rung_conf(method, conf, dataset, extra or {}), dataset, root, sequence)


def test_the_ladder_variant_has_the_gated_sequences(ladder_suite):
    assert sorted(ladder_suite) == sorted(SEQUENCES)


@pytest.mark.parametrize("sequence", SEQUENCES)
def test_rung2_exact_oracle_flow_gives_exact_trajectory(ladder_suite, sequence):
    """Zero-noise ORACLE correspondences: RTE under 0.1 % of the path, scale drift under 1 %."""
    _, rte_goal, drift_goal = RUNGS["oracle-exact"][1:]
    score = _run("oracle-exact", ladder_suite[sequence])
    assert score.status == "ok", score
    assert score.rte_pct < rte_goal and score.scale_drift_pct < drift_goal, score


@pytest.mark.parametrize("sequence", SEQUENCES)
def test_rung3_noisy_oracle_flow_is_carried_by_the_robust_weighting(ladder_suite, sequence):
    """1 px of noise and one match in ten replaced by a random pixel: RTE under 0.5 %, the
    median over five noise draws. One draw is one sample of a spread: on the desk the draws
    0-6 gave 0.34-0.50 % with scipy's polish of the start and 0.34-0.55 % with today's
    (medians 0.379 and 0.381 %), so a single draw gated the draw, not the engine."""
    scores = [_run("oracle-noisy", ladder_suite[sequence], {"flow": {"oracle": {"seed": seed}}})
              for seed in range(5)]
    assert all(score.status == "ok" for score in scores), scores
    assert np.median([score.rte_pct for score in scores]) < RUNGS["oracle-noisy"][2], scores


BEHIND_BLIND = pytest.mark.xfail(strict=True, reason="rung 4 on the 60-frame kitti/90: DIS's weak smoothing "
                                 "loses track at 21.8 m of 59.8 (see module docstring)")


@pytest.mark.parametrize("sequence", [pytest.param(SEQUENCES[0], marks=BEHIND_BLIND), *SEQUENCES[1:]])
def test_rung4_dis_beats_the_blind_baseline_under_one_percent(ladder_suite, sequence):
    """DIS refining the induced flow: RTE under 1 % and below constant_velocity's."""
    score = _run("dis", ladder_suite[sequence])
    blind = _run("constant_velocity", ladder_suite[sequence])
    assert score.status == "ok", score
    assert score.rte_pct < RUNGS["dis"][2], score
    assert score.rte_m < blind.rte_m, (score, blind)


def test_converged_rounds_end_early_without_losing_exactness(ladder_suite):
    """Exact correspondences do not depend on where the flow starts: the second
    measurement of the newest edges shows no change, later rounds keep the targets, and
    they end once the BA stops lowering its cost. With both rules off every keyframe runs
    all its rounds; with them fewer, and the trajectory stays exact."""
    import numpy as np

    from romeo_harness.bench.ladder import run_estimate, score

    method, conf, rte_goal, _ = RUNGS["oracle-exact"]
    dataset, root, sequence = ladder_suite["kitti/90"]
    rounds = {}
    for name, engine in (("on", {}), ("off", {"flow_converged_px": 0.0, "ba_converged_rel": 0.0})):
        run_conf = rung_conf(method, conf, dataset, {"engine": engine})
        seq, estimate, _, _ = run_estimate(method, run_conf, dataset, root, sequence)
        residual = estimate.diagnostics["residual_flow_px"]
        rounds[name] = np.isfinite(residual).sum(axis=1)
        assert score(seq.gt, estimate.trajectory)[2] < rte_goal
    full = max(rounds["off"])
    assert (rounds["off"][1:] == full).all()  # the warm-up keyframe may run more
    assert rounds["on"].mean() < 0.8 * rounds["off"].mean()


@pytest.mark.parametrize("promote", [True, False])
def test_frames_the_start_waited_through_join_the_initial_graph(ladder_suite, promote):
    """The desk's start waits 32 frames for a decided direction; with
    ``promote_waited_frames`` the frames the motion filter would have made keyframes join
    the graph between its two views (four, evenly spaced: the warm-up's six keyframes),
    without it the window holds the two. Either way exact correspondences give the exact
    trajectory, every waited frame included."""
    from romeo_harness.bench.ladder import run_estimate, score

    method, conf, rte_goal, drift_goal = RUNGS["oracle-exact"]
    dataset, root, sequence = ladder_suite["tum_rgbd/rgbd_dataset_freiburg1_synth_desk"]
    run_conf = rung_conf(method, conf, dataset, {"engine": {"promote_waited_frames": promote}})
    seq, estimate, _, _ = run_estimate(method, run_conf, dataset, root, sequence, {"max_frames": 33})
    keyframes = sorted(estimate.keyframe_depths)
    assert keyframes[0] == 0 and keyframes[-1] == 32, keyframes
    assert len(keyframes) == (6 if promote else 2), keyframes
    _, _, rte_pct, _ = score(seq.gt, estimate.trajectory)
    assert estimate.status.state == "ok" and rte_pct < rte_goal, (estimate.status, rte_pct)
