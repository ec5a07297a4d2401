"""The prior-corruption sweep's report: error against severity, and the gate against the truth.

Reads the sweep's store (:mod:`harness.run.sweep` names every point) and writes, under one
folder:

- ``sweep_priors.md``: per corruption kind, mean RTE and ATE over the sequences for every
  variant and severity; the gate's confusion matrix (its decision against whether the
  keyframe's prior really is corrupted) per kind and severity; the issue's goals, checked;
  the same keyframes scored under alternative gate rules (from the logged gate terms).
- ``sweep_priors_runs.csv`` (one row per run) and ``gate_keyframes.csv`` (one row per
  keyframe the adaptive variant logged), so every figure can be recomputed.
- ``figures/sweep_<kind>.png``: RTE and ATE against severity, one line per variant.

A keyframe's prior is *corrupted* when its AbsRel against the ground-truth depth exceeds
the sweep's threshold. The gate "detects" a corrupted prior when it decides C_i = 0 (do not
regularise); recall is detections over corrupted keyframes, the false-alarm rate is
C_i = 0 over clean ones. Only keyframes the gate decided count (not its warm-up).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from romeo_harness.core.files import atomic_write_text
from romeo_harness.run.provenance import collect_provenance, now_utc
from romeo_harness.run.store import ResultsStore
from romeo_harness.run.sweep import SweepGrid, SweepPoint, point_of

DETECTABLE_KINDS = ("jitter", "blobs", "edges")  # the goals apply to these
RTE_TOLERANCE = (0.10, 0.002)  # relative, absolute (m): whichever is larger
RECALL_GOAL, RECALL_FROM_SEVERITY, FALSE_ALARM_GOAL = 0.8, 0.67, 0.2
ROLLING_KEYFRAMES = 5
LABELS = {
    "romeo_vo": "RoMeO-VO (gate)",
    "romeo_always_regularize": "always regularise",
    "romeo_no_regularization": "no regularisation",
    "romeo_no_depth_prior": "no depth prior",
    "romeo_oracle_gate": "RoMeO-VO, ORACLE gate [ORACLE]",
    "romeo_oracle_gate_no_warmup": "RoMeO-VO, ORACLE gate, no warm-up [ORACLE]",
}


def label(variant: str) -> str:
    return LABELS.get(variant, variant)


# ----------------------------------------------------------------------------- collect


@dataclass(frozen=True)
class SweepResults:
    runs: pd.DataFrame  # variant kind severity dataset sequence status rte_m ate_m tag
    keyframes: pd.DataFrame  # the adaptive variant's gate, one row per logged keyframe
    n_points: int


def collect(store_root: Path | str, grid: SweepGrid, points: Sequence[SweepPoint],
            sequences: Collection[tuple[str, str]] | None = None) -> SweepResults:
    """Every finished record of the sweep (of ``sequences``, (dataset, sequence) pairs, if
    given: a store may hold sequences the sweep no longer names), severity 0 and the
    baselines repeated for every kind (they are one run each)."""
    rows, keyframes = [], []
    for record in ResultsStore(store_root).records():
        point = point_of(points, record.key.tag)
        if point is None or (sequences is not None
                             and (record.key.dataset, record.key.sequence) not in sequences):
            continue
        ok = record.status.state == "ok"
        base = {"tag": point.tag, "variant": point.variant, "dataset": record.key.dataset,
                "sequence": record.key.sequence, "status": record.status.state,
                "rte_m": record.metrics.get("rte_rmse_m") if ok else np.nan,
                "ate_m": record.metrics.get("ate_rmse_m") if ok else np.nan}
        kinds = grid.kinds if point.kind is None else (point.kind,)
        severities = grid.severities if point.severity is None else (point.severity,)
        rows += [{**base, "kind": k, "severity": s, "baseline": point.severity is None}
                 for k in kinds for s in severities]
        if point.variant == grid.adaptive_variant and ok:
            for kind in kinds:
                keyframes.append(_gate_rows(record.record_dir, kind, point.severity, base))
    runs = pd.DataFrame(rows)
    for name in ("rte_m", "ate_m"):
        if name in runs:
            runs[name] = pd.to_numeric(runs[name], errors="coerce")
    frames = pd.concat(keyframes, ignore_index=True) if keyframes else pd.DataFrame()
    if not frames.empty:
        frames["corrupted"] = frames["prior_abs_rel"] > grid.corrupted_abs_rel
    return SweepResults(runs, frames, len(points))


def _gate_rows(record_dir: Path, kind: str, severity: float, base: Mapping[str, Any]) -> pd.DataFrame:
    path = Path(record_dir) / "diagnostics.npz"
    if not path.is_file():
        return pd.DataFrame()
    with np.load(path) as diag:
        data = {name[len("guidance_"):]: diag[name] for name in diag.files if name.startswith("guidance_")}
    n = len(data.get("frames", []))
    table = pd.DataFrame({name: values for name, values in data.items() if len(values) == n and values.ndim == 1})
    for name, values in data.items():
        if values.shape == (1,) and n != 1:
            table[name] = float(values[0])  # eta_init, alpha, eta_init_<resolution>
    table["decided"] = np.isfinite(table["eta_prime"])
    return table.assign(kind=kind, severity=severity, dataset=base["dataset"], sequence=base["sequence"])


# ----------------------------------------------------------------------------- scoring


def mean_errors(runs: pd.DataFrame) -> pd.DataFrame:
    """Mean RTE and ATE over the sequences per (kind, variant, severity); NaN when any
    sequence failed (the paper's rule)."""
    def mean_or_nan(values: pd.Series) -> float:
        return float(values.mean()) if values.notna().all() else np.nan

    return (runs.groupby(["kind", "variant", "severity"], sort=False)
            .agg(rte_m=("rte_m", mean_or_nan), ate_m=("ate_m", mean_or_nan), n=("rte_m", "size"))
            .reset_index())


def confusion(keyframes: pd.DataFrame, decisions: pd.Series | None = None) -> pd.DataFrame:
    """Per (kind, severity), pooled over sequences: the gate's decisions (C_i; True =
    regularise) against the truth, over decided keyframes."""
    if keyframes.empty:
        return pd.DataFrame()
    gate = keyframes["gate"].astype(bool) if decisions is None else decisions
    frame = keyframes.assign(detected=~gate, scored=keyframes["decided"] & gate.notna())
    frame = frame[frame["scored"]]
    out = []
    for (kind, severity), group in frame.groupby(["kind", "severity"], sort=False):
        corrupted, detected = group["corrupted"].to_numpy(), group["detected"].to_numpy(bool)
        tp, fn = int((corrupted & detected).sum()), int((corrupted & ~detected).sum())
        fp, tn = int((~corrupted & detected).sum()), int((~corrupted & ~detected).sum())
        out.append({"kind": kind, "severity": severity, "corrupted_detected": tp, "corrupted_missed": fn,
                    "clean_flagged": fp, "clean_passed": tn,
                    "recall": tp / (tp + fn) if tp + fn else np.nan,
                    "false_alarm": fp / (fp + tn) if fp + tn else np.nan})
    return pd.DataFrame(out)


def _rolling_median(values: np.ndarray, window: int) -> np.ndarray:
    out = np.full(len(values), np.nan)
    for i in range(len(values)):
        previous = values[max(0, i - window):i]
        previous = previous[np.isfinite(previous)]
        if len(previous):
            out[i] = np.median(previous)
    return out


def _rule_threshold(keyframes: pd.DataFrame, prime: str, reference: Callable[[pd.DataFrame], np.ndarray]
                    ) -> pd.Series:
    """C_i = eta' < alpha * reference, per run (keyframes in order); NaN where a term is missing."""
    parts = []
    for _, run in keyframes.groupby(["kind", "severity", "dataset", "sequence"], sort=False):
        if prime not in run:
            parts.append(pd.Series(np.nan, index=run.index))
            continue
        ref = reference(run)
        eta = run[prime].to_numpy(float)
        ok = np.isfinite(eta) & np.isfinite(ref)
        decision = np.where(ok, eta < run["alpha"].to_numpy(float) * ref, np.nan)
        parts.append(pd.Series(decision, index=run.index))
    decided = pd.concat(parts).reindex(keyframes.index)
    return decided.map(lambda v: bool(v) if np.isfinite(v) else np.nan)


def gate_rules(keyframes: pd.DataFrame) -> dict[str, pd.Series]:
    """C_i of every keyframe under the paper's rule (as run) and the alternatives that the
    logged terms allow (counterfactual: the run's trajectory followed the paper's rule)."""
    if keyframes.empty or "eta_prime_grid" not in keyframes:
        return {}

    def initial(resolution: str):
        return lambda run: run[f"eta_init_{resolution}"].to_numpy(float)

    def rolling(resolution: str):
        return lambda run: _rolling_median(run[f"eta_final_{resolution}"].to_numpy(float), ROLLING_KEYFRAMES)

    def after_first_iteration(resolution: str):
        return lambda run: run[f"eta_ba_{resolution}"].to_numpy(float)

    rules: dict[str, pd.Series] = {"paper (as run): 1/8 grid, eta_init": keyframes["gate"].astype(bool)}
    rules["full resolution, eta_init"] = _rule_threshold(keyframes, "eta_prime_full", initial("full"))
    for resolution, name in (("grid", "1/8 grid"), ("full", "full resolution")):
        rules[f"{name}, median of the last {ROLLING_KEYFRAMES} keyframes' final eta"] = _rule_threshold(
            keyframes, f"eta_prime_{resolution}", rolling(resolution))
        rules[f"{name}, the keyframe's own eta after BA iteration 1"] = _rule_threshold(
            keyframes, f"eta_prime_{resolution}", after_first_iteration(resolution))
    return rules


@dataclass(frozen=True)
class GoalCheck:
    goal: str
    kind: str
    passed: bool
    detail: str


def check_goals(runs: pd.DataFrame, conf: pd.DataFrame, adaptive: str, always: str, never: str,
                no_prior: str | None, oracle_gates: Sequence[str] = ()) -> list[GoalCheck]:
    """The issue's goals on the kinds the gate can detect, per sequence and severity; for
    each of ``oracle_gates``, its RTE goals too (what a perfect detector would give)."""
    checks = []
    for kind in DETECTABLE_KINDS:
        checks += _rte_goals(runs, kind, adaptive, always, never, no_prior)
        checks += _recall_goal(conf, kind)
    zero = conf[conf["severity"] == 0] if not conf.empty else conf
    if not zero.empty:
        fa = float(zero["false_alarm"].iloc[0])
        checks.append(GoalCheck(f"false alarms < {FALSE_ALARM_GOAL} at severity 0", "good prior",
                                bool(fa < FALSE_ALARM_GOAL), _ratio(fa)))
    for variant in oracle_gates:
        if (runs["variant"] == variant).any():
            for kind in DETECTABLE_KINDS:
                checks += [replace(c, goal=f"{label(variant)}: {c.goal}")
                           for c in _rte_goals(runs, kind, variant, always, never, no_prior)]
    return checks


def _rte_goals(runs: pd.DataFrame, kind: str, adaptive: str, always: str, never: str,
               no_prior: str | None) -> list[GoalCheck]:
    sub = runs[runs["kind"] == kind]
    if sub.empty:
        return []
    rel, floor = RTE_TOLERANCE
    pivot = sub.pivot_table(index=["dataset", "sequence", "severity"], columns="variant",
                            values="rte_m", aggfunc="first", dropna=False)
    fails_best, fails_prior, n = [], [], 0
    for (dataset, sequence, severity), row in pivot.iterrows():
        gate, pair = row.get(adaptive, np.nan), [row.get(always, np.nan), row.get(never, np.nan)]
        if not np.isfinite(pair).any():
            continue  # neither comparison ran (yet): not a point
        best = float(np.nanmin(pair))
        n += 1
        where = f"{dataset}/{sequence} s={severity:g}"
        if not np.isfinite(gate) or gate > best + max(rel * best, floor):
            fails_best.append(f"{where}: {_m(gate)} vs {_m(best)}")
        prior = row.get(no_prior, np.nan) if no_prior is not None else np.nan
        if np.isfinite(prior) and not (np.isfinite(gate) and gate <= prior):
            fails_prior.append(f"{where}: {_m(gate)} vs {_m(prior)}")
    checks = [GoalCheck("RTE within max(10 %, 2 mm) of the better of always/never", kind, not fails_best,
                        f"{n - len(fails_best)}/{n} points; misses: " + ("; ".join(fails_best) or "none"))]
    if no_prior is not None:
        checks.append(GoalCheck("RTE never worse than no depth prior", kind, not fails_prior,
                                f"{n - len(fails_prior)}/{n} points; misses: " + ("; ".join(fails_prior) or "none")))
    return checks


def _recall_goal(conf: pd.DataFrame, kind: str) -> list[GoalCheck]:
    rows = conf[conf["kind"] == kind] if not conf.empty else conf
    high = rows[rows["severity"] >= RECALL_FROM_SEVERITY] if not rows.empty else rows
    recall = [f"s={r.severity:g}: {_ratio(r.recall)}" for r in high.itertuples()]
    ok = not high.empty and high["recall"].notna().all() and (high["recall"] >= RECALL_GOAL).all()
    return [GoalCheck(f"recall >= {RECALL_GOAL} at severity >= {RECALL_FROM_SEVERITY}", kind, bool(ok),
                      ", ".join(recall) or "no corrupted keyframe decided")]


def variant_order(runs: pd.DataFrame, kind: str, metric: str = "rte_m") -> str:
    """Variants from best to worst by their mean rank over the kind's points (sequence x
    severity; a failed run ranks last), which weighs a 1 cm indoor sequence like a 100 m
    drive; the mean error over the points beside it."""
    sub = runs[runs["kind"] == kind]
    pivot = sub.pivot_table(index=["dataset", "sequence", "severity"], columns="variant", values=metric,
                            aggfunc="first", dropna=False)
    if pivot.empty:
        return "no runs"
    ranks = pivot.rank(axis=1, na_option="bottom").mean().sort_values()
    return " < ".join(f"{label(v)} (rank {ranks[v]:.1f}, {_m(pivot[v].mean())})" for v in ranks.index)


# ----------------------------------------------------------------------------- output


def _m(x: float) -> str:
    return "--" if x is None or not np.isfinite(x) else f"{x:.3f}" if abs(x) >= 0.1 else f"{x:.4f}"


def _ratio(x: float) -> str:
    return "--" if x is None or not np.isfinite(x) else f"{x:.2f}"


def plot_kind(runs: pd.DataFrame, kind: str) -> Figure:
    """RTE (top) and ATE (bottom) against severity, a column per sequence (their scales
    differ by 100x), one line per variant; a failed run leaves a gap."""
    sub = runs[runs["kind"] == kind]
    sequences = sorted({(d, s) for d, s in zip(sub["dataset"], sub["sequence"])})
    figure = Figure(figsize=(3.6 * max(1, len(sequences)), 6.4), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(2, max(1, len(sequences)), squeeze=False)
    variants = sorted(set(runs["variant"]))
    colours = {v: f"C{i % 10}" for i, v in enumerate(variants)}  # one colour per variant everywhere
    for column, (dataset, sequence) in enumerate(sequences):
        runs_here = sub[(sub["dataset"] == dataset) & (sub["sequence"] == sequence)]
        for row, (metric, name) in enumerate((("rte_m", "RTE (m, Sim(3))"), ("ate_m", "ATE (m, SE(3))"))):
            ax = axes[row][column]
            for variant, rows in runs_here.groupby("variant", sort=True):
                rows = rows.sort_values("severity")
                style = "--" if rows["baseline"].all() else "-"
                ax.plot(rows["severity"], rows[metric], style, marker="o", markersize=3, color=colours[variant],
                        label=label(variant))
            ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
            if row == 0:
                ax.set_title(f"{dataset}/{sequence[:24]}", fontsize=8)
            else:
                ax.set_xlabel(f"severity ({kind})")
            if column == 0:
                ax.set_ylabel(name)
    handles = {h.get_label(): h for ax in axes.flat for h in ax.get_lines()}
    figure.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=3, fontsize=7)
    figure.suptitle(f"Prior corruption: {kind}")
    return figure


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(map(str, row)) + " |" for row in rows)]


def render(results: SweepResults, grid: SweepGrid, store_root: Path, always: str, never: str,
           no_prior: str | None, oracle_gates: Sequence[str] = ()) -> str:
    """The report's Markdown."""
    runs, keyframes = results.runs, results.keyframes
    means = mean_errors(runs)
    conf = confusion(keyframes)
    rules = gate_rules(keyframes)
    adaptive = grid.adaptive_variant
    prov = collect_provenance()
    checks = check_goals(runs, conf, adaptive, always, never, no_prior, oracle_gates)
    sequences = sorted({f"{d}/{s}" for d, s in zip(runs["dataset"], runs["sequence"])})
    n_runs = len(runs.drop_duplicates(["tag", "dataset", "sequence"]))
    n_ok = len(runs[runs["status"] == "ok"].drop_duplicates(["tag", "dataset", "sequence"]))
    lines = [
        "# Prior-corruption sweep: RoMeO's gate against always and never regularising",
        "",
        "Generated by `make sweep-priors` (`python -m harness sweep-priors`); never edited by hand.",
        f"The ORACLE mono prior starts at the `good` profile (severity 0) and one corruption kind at a time "
        f"is dialled up to severity 1, beyond the `bad` profile for that kind. A keyframe's prior counts as "
        f"corrupted when its AbsRel against the ground-truth depth exceeds {grid.corrupted_abs_rel:g}.",
        "",
        f"- store: `{store_root}`; runs: {n_ok} ok of {n_runs}; sequences: {', '.join(sequences)}",
        f"- date: {now_utc()}; git commit: {prov['git_commit']} (dirty: {prov['git_dirty']})",
        f"- machine: {prov['machine']['processor']}, {prov['machine']['cpu_count']} CPUs; Python {prov['python']}",
        "- RTE: Sim(3)-aligned RMSE (shape); ATE: SE(3)-aligned RMSE (metric scale counts). Cells are means "
        "over the sequences; `--` when a run failed or lost track.",
        "",
        "## Goals (kinds the gate can detect: " + ", ".join(DETECTABLE_KINDS) + ")",
        "",
        _verdict(checks, adaptive),
        "",
        *_table(["goal", "kind", "met", "detail"],
                [(c.goal, c.kind, "yes" if c.passed else "**no**", c.detail) for c in checks]),
        "",
        "## Ordering of the variants by RTE (mean rank over sequences and severities, best first; "
        "mean RTE in m)",
        "",
        *[f"- {kind}: {variant_order(runs, kind)}" for kind in grid.kinds],
        "",
        "## Ordering by ATE (metric scale counts)",
        "",
        *[f"- {kind}: {variant_order(runs, kind, 'ate_m')}" for kind in grid.kinds],
        "",
    ]
    for kind in grid.kinds:
        sub = means[means["kind"] == kind]
        header = ["variant", *[f"s={s:g} RTE/ATE" for s in grid.severities]]
        rows = []
        for variant, group in sub.groupby("variant", sort=False):
            cells = {row.severity: f"{_m(row.rte_m)}/{_m(row.ate_m)}" for row in group.itertuples()}
            rows.append([label(variant), *[cells.get(s, "n/a") for s in grid.severities]])
        lines += [f"## {kind}", "", f"![{kind}](figures/sweep_{kind}.png)", "", *_table(header, rows), ""]
        kconf = conf[conf["kind"] == kind] if not conf.empty else conf
        if not kconf.empty:
            lines += [f"Gate of {label(adaptive)} (C_i = 0: do not regularise) against the truth, pooled over "
                      "the sequences:", "",
                      *_table(["severity", "corrupted: C=0", "corrupted: C=1", "clean: C=0", "clean: C=1",
                               "recall", "false alarm"],
                              [(f"{r.severity:g}", r.corrupted_detected, r.corrupted_missed, r.clean_flagged,
                                r.clean_passed, _ratio(r.recall), _ratio(r.false_alarm))
                               for r in kconf.sort_values("severity").itertuples()]), ""]
    if rules:
        lines += ["## The same keyframes under other gate rules", "",
                  "Counterfactual: each rule is applied to the terms RoMeO-VO logged while it ran with the paper's "
                  "rule (the trajectory is the paper rule's). alpha is the paper's (1.75 outdoor, 1.5 indoor). "
                  "Recall is pooled over the detectable kinds at severity >= "
                  f"{RECALL_FROM_SEVERITY}; false alarms at severity 0.", "",
                  *_table(["rule", "recall (s >= 0.67)", "false alarm (s = 0)", "recall per kind"],
                          [_rule_row(name, decisions, keyframes) for name, decisions in rules.items()]), "",
                  "Whether another alpha would do: each ratio's alpha with the largest recall - false alarm "
                  f"(scanned {ALPHA_SCAN[0]:g} to {ALPHA_SCAN[-1]:g}), the same keyframes:", "",
                  *_table(["eta' / reference", "best alpha", "recall (s >= 0.67)", "false alarm (s = 0)"],
                          _alpha_rows(keyframes)),
                  "", "(The last reference is not causal, it exists only after the keyframe's BA: it shows "
                  "what the photometric error can tell at best once the scene's own error is divided out.)", ""]
    return "\n".join(lines) + "\n"


ALPHA_SCAN = tuple(np.round(np.arange(1.0, 3.01, 0.05), 2))


def best_alpha(keyframes: pd.DataFrame, prime: str, reference: str) -> tuple[float, float, float]:
    """(alpha, recall, false alarm) of ``eta' < alpha * reference`` at the alpha with the
    largest recall - false alarm (Youden's J), scored as :func:`_rule_row` scores."""
    best = (np.nan, np.nan, np.nan)
    if prime not in keyframes or reference not in keyframes:
        return best
    ratio = keyframes[prime] / keyframes[reference]
    high = _high(keyframes) & np.isfinite(ratio)
    zero = _zero(keyframes) & np.isfinite(ratio)
    if not high.any() or not zero.any():
        return best
    score = -np.inf
    for alpha in ALPHA_SCAN:
        recall = float((ratio[high] >= alpha).mean())
        false_alarm = float((ratio[zero] >= alpha).mean())
        if recall - false_alarm > score:
            score, best = recall - false_alarm, (float(alpha), recall, false_alarm)
    return best


def _high(keyframes: pd.DataFrame) -> pd.Series:
    """Corrupted, decided keyframes of the detectable kinds at the goal's severities."""
    return (keyframes["decided"] & keyframes["corrupted"] & keyframes["kind"].isin(DETECTABLE_KINDS)
            & (keyframes["severity"] >= RECALL_FROM_SEVERITY))


def _zero(keyframes: pd.DataFrame) -> pd.Series:
    """Clean, decided keyframes of the severity-0 runs (each once, not once per kind)."""
    first_kind = keyframes["kind"] == keyframes["kind"].iloc[0]
    return keyframes["decided"] & ~keyframes["corrupted"] & (keyframes["severity"] == 0) & first_kind


def _alpha_rows(keyframes: pd.DataFrame) -> list[tuple[str, str, str, str]]:
    references = (("eta_init", "eta_init_{}"), ("eta after BA iteration 1", "eta_ba_{}"),
                  ("final eta of the same keyframe", "eta_final_{}"))
    rows = []
    for res in ("grid", "full"):
        for name, column in references:
            alpha, recall, false_alarm = best_alpha(keyframes, f"eta_prime_{res}", column.format(res))
            rows.append((f"{res}: eta' / {name}", _ratio(alpha), _ratio(recall), _ratio(false_alarm)))
    return rows


def _verdict(checks: Sequence[GoalCheck], adaptive: str) -> str:
    """One plain sentence on whether the gate does what the paper says."""
    own = [c for c in checks if not any(c.goal.startswith(label(v)) for v in LABELS if v != adaptive)]
    met = sum(c.passed for c in own)
    if met == len(own):
        return f"**Verdict: {label(adaptive)} meets all {len(own)} goals on these sequences.**"
    return (f"**Verdict: the gate does not do what the paper says here: {label(adaptive)} meets {met} of "
            f"{len(own)} goals.** The rows after the gate's own show what an ORACLE gate (a perfect detector) "
            "would meet; gate_signal.md measures how well the photometric error can tell a corrupted prior "
            "at all, with ground-truth poses.")


def _rule_row(name: str, decisions: pd.Series, keyframes: pd.DataFrame) -> list[str]:
    detected = decisions.map(lambda v: float(not v) if isinstance(v, (bool, np.bool_)) else np.nan)
    high, zero = _high(keyframes) & detected.notna(), _zero(keyframes) & detected.notna()
    per_kind = ", ".join(f"{k} {_ratio(detected[high & (keyframes['kind'] == k)].mean())}"
                         for k in DETECTABLE_KINDS if (high & (keyframes["kind"] == k)).any())
    return [name, _ratio(detected[high].mean() if high.any() else np.nan),
            _ratio(detected[zero].mean() if zero.any() else np.nan), per_kind]


def render_sequences(runs: pd.DataFrame, grid: SweepGrid) -> str:
    """Every run's RTE/ATE: per kind, one row per (sequence, variant), a column per severity."""
    lines = ["# Prior-corruption sweep: every run", "",
             "Generated by `make sweep-priors` beside sweep_priors.md; never edited by hand. "
             "Cells: RTE/ATE (m); `--` where the run failed or lost track.", ""]
    for kind in grid.kinds:
        sub = runs[runs["kind"] == kind]
        rows = []
        for (dataset, sequence, variant), group in sub.groupby(["dataset", "sequence", "variant"], sort=True):
            cells = {r.severity: f"{_m(r.rte_m)}/{_m(r.ate_m)}" for r in group.itertuples()}
            rows.append([f"{dataset}/{sequence}", label(variant), *[cells.get(x, "n/a") for x in grid.severities]])
        lines += [f"## {kind}", "", *_table(["sequence", "variant", *[f"s={x:g}" for x in grid.severities]], rows), ""]
    return "\n".join(lines) + "\n"


def write_report(results: SweepResults, grid: SweepGrid, store_root: Path, out_dir: Path | str,
                 always: str = "romeo_always_regularize", never: str = "romeo_no_regularization",
                 no_prior: str | None = "romeo_no_depth_prior",
                 oracle_gates: Sequence[str] = ("romeo_oracle_gate", "romeo_oracle_gate_no_warmup"),
                 ) -> list[Path]:
    """Write the Markdown, the CSVs and one figure per kind; returns the paths."""
    out_dir = Path(out_dir)
    (out_dir / "figures").mkdir(parents=True, exist_ok=True)
    written = [out_dir / "sweep_priors.md", out_dir / "sweep_priors_runs.csv", out_dir / "gate_keyframes.csv",
               out_dir / "sweep_priors_sequences.md"]
    atomic_write_text(written[0], render(results, grid, store_root, always, never, no_prior, oracle_gates))
    atomic_write_text(written[3], render_sequences(results.runs, grid))
    atomic_write_text(written[1], results.runs.to_csv(index=False, float_format="%.6g"))
    atomic_write_text(written[2], results.keyframes.to_csv(index=False, float_format="%.6g"))
    for kind in grid.kinds:
        path = out_dir / "figures" / f"sweep_{kind}.png"
        plot_kind(results.runs, kind).savefig(path, dpi=110)
        written.append(path)
    return written
