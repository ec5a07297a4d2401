"""RoMeO's gate on a sequence long enough for it to act: CI's share of `make sweep-priors`.

The suite's `ladder` KITTI-like render (96x320, 60 frames, about 28 keyframes: 16 past the
gate's 12 warm-up keyframes) with the ORACLE prior at the `good` profile and with severe
wrong-depth blobs (severity 1). What the sweep measures on three longer sequences
(reports/sweep_priors/sweep_priors.md) holds here too:

- the gate acts: it decides every keyframe after the warm-up and logs the truth beside it;
- an ORACLE gate decides exactly by the truth;
- the paper's claims are not met: with severe blobs RoMeO-VO does not beat
  always-regularise (0.093 m RTE against 0.085 m when this test was written), and with
  the good prior it is not within max(10 %, 2 mm) of the better of always and never
  (0.079 m against 0.044 m). Those two are strict expected failures: the test turns red
  the day the gate earns its place (then drop the mark).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from romeo_harness.bench.ladder import run_estimate, score

SEQUENCE = "kitti/90"
SEVERE_BLOBS = {"model": "oracle", "corruption": "blobs", "severity": 1.0}
GOOD = {"model": "oracle", "noise_profile": "good"}
WARMUP = 12
CORRUPTED = 0.15


@pytest.fixture(scope="module")
def run(ladder_suite):
    """(mono, regularization) -> (RTE m, guidance log), each run once per module."""
    dataset, root, sequence = ladder_suite[SEQUENCE]

    @cache
    def one(prior: str, mode: str):
        mono = SEVERE_BLOBS if prior == "blobs" else GOOD
        seq, estimate, _, _ = run_estimate("romeo_vo", {"mono": mono, "guidance": {"regularization": mode}},
                                           dataset, root, sequence)
        assert estimate.status.state == "ok", estimate.status
        return score(seq.gt, estimate.trajectory)[1], estimate.diagnostics

    return one


def test_the_gate_decides_every_keyframe_after_its_warmup_and_logs_the_truth(run):
    _, log = run("blobs", "adaptive")
    decided = np.isfinite(log["guidance_eta_prime"])
    n = len(log["guidance_frames"])
    assert n > WARMUP + 8  # long enough for the gate to act
    assert not decided[:WARMUP - 1].any() and decided[WARMUP:].all()
    abs_rel = log["guidance_prior_abs_rel"]
    assert np.isfinite(abs_rel).all()
    assert (abs_rel[decided] > CORRUPTED).sum() >= 3  # severe blobs corrupt some keyframes
    assert (abs_rel[decided] <= CORRUPTED).sum() >= 1  # and leave others clean
    assert log["guidance_alpha"][0] == 1.75  # KITTI is outdoor


def test_the_good_prior_is_clean_on_every_keyframe(run):
    _, log = run("good", "adaptive")
    assert (log["guidance_prior_abs_rel"] < 0.05).all()


def test_an_oracle_gate_regularises_exactly_the_clean_keyframes_after_the_warmup(run):
    _, log = run("blobs", "oracle")
    gate, abs_rel = log["guidance_gate"], log["guidance_prior_abs_rel"]
    # The log starts at the second keyframe (the first has no BA of its own), and the
    # ORACLE gate decides once more than WARMUP keyframes exist.
    after = np.arange(len(gate)) + 2 > WARMUP
    assert after.any()
    assert not gate[~after].any()
    assert (gate[after] == (abs_rel[after] <= CORRUPTED)).all()


@pytest.mark.xfail(strict=True, reason="the paper's gate does not beat always-regularise on severe blobs "
                   "(module docstring; reports/sweep_priors/sweep_priors.md)")
def test_with_severe_blobs_the_gate_beats_always_regularise(run):
    assert run("blobs", "adaptive")[0] < run("blobs", "always")[0]


@pytest.mark.xfail(strict=True, reason="with the good prior the gate's false alarms cost RTE "
                   "(module docstring; reports/sweep_priors/sweep_priors.md)")
def test_with_the_good_prior_the_gate_is_within_the_bound(run):
    best = min(run("good", "always")[0], run("good", "never")[0])
    assert run("good", "adaptive")[0] <= best + max(0.1 * best, 0.002)
