"""The prior-corruption sweep: its expansion into an experiment and its report's scoring,
on a tiny store written with the store's own writer and hand-made gate logs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from romeo_harness.core.config import ConfigError
from romeo_harness.methods.base import RunStatus
from romeo_harness.report import prior_sweep
from romeo_harness.run.experiment import plan
from romeo_harness.run.record import RunRecord, write_record
from romeo_harness.run.store import ResultsStore, RunKey
from romeo_harness.run.sweep import load_sweep, named_sequences

SWEEP = {
    "experiment": {"name": "s", "out": "OUT", "datasets": [{"name": "kitti", "root": "ROOT", "sequences": ["00"]}]},
    "sweep": {
        "kinds": ["blobs", "jitter"],
        "severities": [0.0, 0.5, 1.0],
        "adaptive_variant": "gate",
        "variants": {"gate": {"method": "romeo_vo", "conf": {"guidance": {"regularization": "adaptive"}}},
                     "always": {"method": "romeo_vo", "conf": {"guidance": {"regularization": "always"}}}},
        "baselines": {"none": {"method": "droid_vo"}},
    },
}


def _sweep_file(tmp_path: Path, data: dict = SWEEP) -> Path:
    path = tmp_path / "sweep.yaml"
    text = yaml.safe_dump(data, sort_keys=False).replace("OUT", str(tmp_path / "store")).replace("ROOT", str(tmp_path))
    path.write_text(text)
    return path


def test_the_sweep_expands_into_one_entry_per_point(tmp_path):
    conf, grid, points = load_sweep(_sweep_file(tmp_path))
    tags = [p.tag for p in points]
    # severity 0 once per variant; 2 kinds x 2 severities each; the baseline once
    assert tags == ["gate.good", "gate.blobs-0.5", "gate.blobs-1", "gate.jitter-0.5", "gate.jitter-1",
                    "always.good", "always.blobs-0.5", "always.blobs-1", "always.jitter-0.5",
                    "always.jitter-1", "none"]
    entries = {m["tag"]: m for m in conf.methods}
    assert entries["gate.blobs-0.5"]["conf"] == {
        "guidance": {"regularization": "adaptive"},
        "mono": {"model": "oracle", "corruption": "blobs", "severity": 0.5}}
    assert entries["always.good"]["conf"]["mono"] == {"model": "oracle", "noise_profile": "good"}
    assert entries["none"] == {"tag": "none", "method": "droid_vo", "conf": {}}
    assert grid.corrupted_abs_rel == 0.15
    assert named_sequences(conf) == {("kitti", "00")}


@pytest.mark.parametrize("change,message", [
    (lambda d: d["experiment"].update(methods=["droid_vo"]), "experiment.methods comes from the sweep"),
    (lambda d: d.pop("sweep"), "exactly two blocks"),
    (lambda d: d["sweep"].update(severities=[0.0, 1.5]), r"severities must lie in \[0, 1\]"),
    (lambda d: d["sweep"].update(adaptive_variant="nope"), "adaptive_variant 'nope'"),
    (lambda d: d["sweep"]["variants"].update({"a.b": {"method": "romeo_vo"}}), "may not contain '.'"),
    (lambda d: d["sweep"]["variants"].update(bad={"conf": {}}), r"must be \{method: key"),
    (lambda d: d["sweep"].update(colour=1), "colour"),
])
def test_malformed_sweep_files_are_refused_naming_the_file(tmp_path, change, message):
    import copy

    data = copy.deepcopy(SWEEP)
    change(data)
    with pytest.raises(ConfigError, match=message) as info:
        load_sweep(_sweep_file(tmp_path, data))
    assert "sweep.yaml" in str(info.value)


def test_an_unknown_corruption_kind_fails_when_the_experiment_is_planned(tmp_path):
    import copy

    data = copy.deepcopy(SWEEP)
    data["sweep"]["kinds"] = ["fog"]
    conf, _, _ = load_sweep(_sweep_file(tmp_path, data))
    with pytest.raises(ConfigError, match="unknown corruption kind 'fog'"):
        plan(conf, provenance={})


# ----------------------------------------------------------------------------- report


def _gate_log(n: int, corrupted: np.ndarray, gate: np.ndarray, warmup: int = 2) -> dict[str, np.ndarray]:
    """A RoMeO-VO guidance log: eta' = 2 where corrupted, 1 where clean; eta_init 1."""
    eta = np.where(corrupted, 2.0, 1.0)
    eta[:warmup] = np.nan  # the gate's warm-up: undecided
    terms = {f"guidance_eta_{kind}_{res}": (eta if kind == "prime" else np.ones(n))
             for kind in ("prime", "ba", "final") for res in ("grid", "full")}
    return {"guidance_frames": np.arange(n), "guidance_gate": gate, "guidance_eta_prime": eta,
            "guidance_prior_abs_rel": np.where(corrupted, 0.3, 0.02),
            "guidance_eta_init": np.array([1.0]), "guidance_alpha": np.array([1.5]),
            "guidance_eta_init_grid": np.array([1.0]), "guidance_eta_init_full": np.array([1.0]),
            "guidance_mvs": np.zeros(n, bool), **terms}


def _write(store: ResultsStore, tag: str, rte: float | None, diagnostics: dict | None = None,
           sequence: str = "00") -> None:
    key = RunKey(tag, "kitti", sequence, 0)
    ok = rte is not None
    record = RunRecord(store.record_dir(key), key, f"hash_{tag}", RunStatus("ok" if ok else "lost", None if ok else 5),
                       config={"conf": {}}, metrics={"status": "ok" if ok else "lost", "rte_rmse_m": rte,
                                                     "ate_rmse_m": None if rte is None else 10 * rte})
    write_record(record)
    if diagnostics is not None:
        np.savez(store.record_dir(key) / "diagnostics.npz", **diagnostics)


@pytest.fixture
def swept(tmp_path):
    """A finished sweep: the gate catches every corrupted blob keyframe and passes the
    clean ones; at jitter 1 it lost track."""
    conf, grid, points = load_sweep(_sweep_file(tmp_path))
    store = ResultsStore(conf.out)
    n = 10
    clean, half = np.zeros(n, bool), np.arange(n) % 2 == 0
    _write(store, "gate.good", 0.10, _gate_log(n, clean, ~clean))
    _write(store, "gate.blobs-0.5", 0.11, _gate_log(n, half, ~half))
    _write(store, "gate.blobs-1", 0.12, _gate_log(n, half, np.ones(n, bool)))  # misses them all
    _write(store, "gate.jitter-0.5", 0.30, _gate_log(n, half, ~half))
    _write(store, "gate.jitter-1", None)
    for tag, rte in (("always.good", 0.10), ("always.blobs-0.5", 0.20), ("always.blobs-1", 0.40),
                     ("always.jitter-0.5", 0.25), ("always.jitter-1", 0.5), ("none", 0.2)):
        _write(store, tag, rte)
    return prior_sweep.collect(conf.out, grid, points), grid, conf


def test_collect_repeats_the_shared_runs_for_every_kind(swept):
    results, grid, _ = swept
    runs = results.runs
    assert set(runs[runs["tag"] == "gate.good"]["kind"]) == {"blobs", "jitter"}
    assert len(runs[runs["tag"] == "none"]) == len(grid.kinds) * len(grid.severities)
    assert np.isnan(runs[runs["tag"] == "gate.jitter-1"]["rte_m"]).all()
    # the keyframes of the adaptive variant: 10 per run, blobs and jitter at severity 0 each
    assert len(results.keyframes) == 10 * (2 + 2 + 1)


def test_collect_reads_only_the_sequences_it_is_given(swept, tmp_path):
    """A store can hold sequences the sweep no longer names: they stay out when asked."""
    conf, grid, points = load_sweep(tmp_path / "sweep.yaml")
    _write(ResultsStore(conf.out), "always.good", 9.0, sequence="07")
    everything = prior_sweep.collect(conf.out, grid, points)
    named = prior_sweep.collect(conf.out, grid, points, {("kitti", "00")})
    assert set(everything.runs["sequence"]) == {"00", "07"}
    assert set(named.runs["sequence"]) == {"00"}


def test_confusion_counts_decided_keyframes_only(swept):
    results, _, _ = swept
    conf = prior_sweep.confusion(results.keyframes).set_index(["kind", "severity"])
    blobs = conf.loc[("blobs", 0.5)]
    # frames 2..9 decided; corrupted (even) 2, 4, 6, 8 all detected; clean 3, 5, 7, 9 passed
    assert (blobs.corrupted_detected, blobs.corrupted_missed, blobs.clean_flagged, blobs.clean_passed) == (4, 0, 0, 4)
    assert blobs.recall == 1.0 and blobs.false_alarm == 0.0
    assert conf.loc[("blobs", 1.0)].recall == 0.0
    assert np.isnan(conf.loc[("blobs", 0.0)].recall) and conf.loc[("blobs", 0.0)].false_alarm == 0.0


def test_goals_are_checked_per_sequence_and_severity(swept):
    results, grid, _ = swept
    conf = prior_sweep.confusion(results.keyframes)
    checks = {(c.goal.split(" ")[0] + c.goal.split(" ")[-1], c.kind): c
              for c in prior_sweep.check_goals(results.runs, conf, "gate", "always", "never", "none")}
    rte_blobs = checks[("RTEalways/never", "blobs")]
    assert rte_blobs.passed and rte_blobs.detail.startswith("3/3")
    rte_jitter = checks[("RTEalways/never", "jitter")]
    # jitter 0.5: 0.30 vs 0.25 (+20 %), jitter 1: lost: two misses
    assert not rte_jitter.passed and "1/3" in rte_jitter.detail and "kitti/00 s=1: --" in rte_jitter.detail
    assert not checks[("RTEprior", "jitter")].passed  # 0.30 > no prior's 0.2
    assert not checks[("recall0.67", "blobs")].passed  # severity 1 recall 0
    assert checks[("false0", "good prior")].passed


def test_best_alpha_finds_the_threshold_that_separates(swept):
    results, _, _ = swept
    alpha, recall, false_alarm = prior_sweep.best_alpha(results.keyframes, "eta_prime_grid", "eta_init_grid")
    assert 1.0 < alpha <= 2.0 and recall == 1.0 and false_alarm == 0.0


def test_counterfactual_rules_apply_alpha_to_the_logged_terms(swept):
    results, _, _ = swept
    rules = prior_sweep.gate_rules(results.keyframes)
    full = rules["full resolution, eta_init"]
    frames = results.keyframes
    decided = frames["decided"]
    # eta' 2 vs 1.5 * 1 -> C = 0 where corrupted; 1 < 1.5 -> C = 1 where clean
    assert (full[decided] == ~frames["corrupted"][decided]).all()
    assert full[~decided].isna().all()
    assert (rules["paper (as run): 1/8 grid, eta_init"] == frames["gate"]).all()


def test_report_and_figures_are_written(swept, tmp_path):
    results, grid, conf = swept
    out = tmp_path / "report"
    written = prior_sweep.write_report(results, grid, conf.out, out, always="always", never="never",
                                       no_prior="none")
    text = (out / "sweep_priors.md").read_text()
    assert "## blobs" in text and "![jitter](figures/sweep_jitter.png)" in text
    assert "| 0.5 | 4 | 0 | 0 | 4 | 1.00 | 0.00 |" in text
    # the gate's 8 goals: two RTE goals each for blobs and jitter, a recall goal per detectable
    # kind (edges has no keyframe), the false-alarm goal; blobs' two and the last are met
    assert "**Verdict: the gate does not do what the paper says here: gate meets 3 of 8 goals.**" in text
    assert (out / "figures" / "sweep_blobs.png").stat().st_size > 1000
    runs = pd.read_csv(out / "sweep_priors_runs.csv")
    assert len(runs) == len(results.runs)
    assert out / "gate_keyframes.csv" in written
