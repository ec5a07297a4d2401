"""The regression gate: --update writes the baseline, a worse metric fails naming it."""

from __future__ import annotations

from pathlib import Path

import yaml

from romeo_harness.cli import main
from romeo_harness.run.regress import Baseline, Tolerance, compare


def test_update_then_pass_then_fail(write_experiment, tmp_path: Path, capsys) -> None:
    exp = write_experiment(["gt_noisy", "constant_velocity"], sequences=("a", "b"),
                           metrics=["ate_rmse_m", "rte_rmse_m", "tracking_rate_pct", "fps"])
    baseline = tmp_path / "baseline.yaml"
    tolerances = {"default": {"abs": 1e-9, "rel": 0.01}}
    baseline.write_text(yaml.safe_dump({"experiment": exp.name, "tolerances": tolerances}))
    args = ["regress", "--baseline", str(baseline), "--executor", "inline"]
    assert main([*args, "--update"]) == 0
    data = yaml.safe_load(baseline.read_text())
    assert len(data["results"]) == 4 and "fps" not in data["results"][0]  # machine-dependent
    assert main(args) == 0
    assert "no regression: 12 values within tolerance" in capsys.readouterr().out

    for row in data["results"]:
        if (row["method"], row["sequence"]) == ("gt_noisy", "b"):
            row["ate_rmse_m"] *= 0.5  # pretend the baseline was twice as good
    baseline.write_text(yaml.safe_dump(data))
    assert main(args) == 1
    out = capsys.readouterr().out
    assert "REGRESSION gt_noisy on memory/b, ate_rmse_m:" in out and "1 regression(s)" in out


def test_compare_rules() -> None:
    base = Baseline(Path("x"), tolerances={"default": Tolerance(abs=0.01)},
                    results=({"method": "m", "dataset": "d", "sequence": "s", "status": "ok",
                              "ate_rmse_m": 1.0, "tracking_rate_pct": 100.0, "sim3_scale": 1.0},))
    row = {"method": "m", "dataset": "d", "sequence": "s", "status": "ok", "ate_rmse_m": 0.5,
           "tracking_rate_pct": 99.0, "sim3_scale": 0.9}
    report = compare(base, [row], ["ate_rmse_m", "tracking_rate_pct", "sim3_scale"])
    # Lower error is fine; a lower rate and any scale change beyond tolerance are not.
    assert [r.metric for r in report.regressions] == ["tracking_rate_pct", "sim3_scale"]
    lost = compare(base, [{**row, "status": "lost"}], ["ate_rmse_m"])
    assert [r.message for r in lost.regressions] == ["was ok, now lost"]
    missing = compare(base, [], ["ate_rmse_m"])
    assert "not produced by this run" in missing.regressions[0].message
