"""The real-sequence VO table of ``make table-real``: one row per (sequence, method).

The paper-layout tables (``layout.py``) give a method a row and a dataset a column. The
real sequences here are few, short partial copies of very different kinds (a car, a
hand-held Kinect, a drone), so this table keeps every (sequence, method) apart with the
numbers that explain it: RTE (Sim(3)-aligned ATE) in metres and in % of the path, scale
drift, ATE (SE(3)-aligned), ATE/RTE (1 when the metric scale is right), RPE, FPS; ``--``
where a run lost track or failed. The goals under it are evaluated from the same numbers.

RPE translation is recomputed here with the Sim(3) scale applied (the record's
``rpe_trans_rmse_m`` is at the estimate's own scale, which for a monocular method is
mostly its scale error); that reads each sequence's ground truth again with the record's
adapter and options, as the figures do.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from romeo_harness.core.errors import HarnessError
from romeo_harness.core.files import atomic_write_text
from romeo_harness.report.tables.layout import ORACLE_MARK, RGBD_MARK, SENSOR_MARK
from romeo_harness.report.tables.protocol import protocol_lines
from romeo_harness.report.tables.published import load_methods, load_paper_table
from romeo_harness.report.tables.records import (
    RecordsError,
    read_records,
    store_oracles,
    store_rgbd_input,
    store_sensor_depth,
)
from romeo_harness.report.tables.render import LOST_TEXT, flatten_provenance, tex_escape
from romeo_harness.run.plugins import PRECOMPUTED
from romeo_harness.run.record_files import check_name
from romeo_harness.run.store import jsonable, summarize

# The flow model is what tells the two DROID-VO rows apart here; the paper's tables keep
# methods.yaml's "DROID-VO".
DISPLAY = {"droid_vo": "DROID-VO (DIS)"}


@dataclass(frozen=True)
class Column:
    key: str
    label: str
    decimals: int
    meaning: str


COLUMNS = (
    Column("path_m", "path (m)", 3, "ground-truth path length over the matched poses"),
    Column("rte_m", "RTE (m)", 4, "rte_rmse_m: RMSE of the positions after Sim(3) Umeyama "
           "alignment (scale corrected)"),
    Column("rte_pct", "RTE %", 2, "RTE as % of the path"),
    Column("scale_drift", "scale drift", 3, "max / min of the Sim(3) scales fitted to ten "
           "equal pieces of the path (1: none; harness/core/scale_drift.py)"),
    Column("ate_m", "ATE (m)", 4, "ate_rmse_m: RMSE after SE(3) Umeyama alignment (metric "
           "scale counts)"),
    Column("ate_over_rte", "ATE/RTE", 2, "ATE over RTE: 1 when the metric scale is right"),
    Column("rpe_trans_m", "RPE trans (m)", 4, "RPE translation RMSE, the estimate scaled by its "
           "Sim(3) scale"),
    Column("rpe_rot_deg", "RPE rot (deg)", 3, "rpe_rot_rmse_deg: RPE rotation RMSE"),
    Column("fps", "FPS", 2, "frames over the method's own time (image decoding excluded)"),
)
# Record metrics summarised over trials (medians over ok trials, store.summarize).
METRICS = ("rte_rmse_m", "ate_rmse_m", "scale_drift", "ref_path_length_m", "rpe_rot_rmse_deg",
           "fps", "rpe_trans_sim3_m", "rpe_trans_rmse_m")

SHORT_PATH_M = 0.1  # below this, noise dominates RTE % and the fitted scale
KITTI_GOAL_PCT = 2.0
TEDDY_ATE_OVER_RTE = 1.3
KITTI_SEQUENCE = ("kitti", "00")
TEDDY_SEQUENCE = ("tum_rgbd", "rgbd_dataset_freiburg3_teddy")


@dataclass(frozen=True)
class RealRow:
    dataset: str
    sequence: str
    method: str  # the tag
    display: str
    plugin: str  # the method the tag runs (droid_vo for both DROID-VO rows)
    status: str
    frames: int | None
    values: Mapping[str, float]  # COLUMNS keys; NaN where there is no number
    oracle: bool = False
    sensor_depth: bool = False
    rpe_trans_unscaled_m: float = math.nan
    rgbd: bool = False  # the method read colour and depth (not a depth prior: its input)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def value(self, key: str) -> float:
        return self.values.get(key, math.nan)


@dataclass(frozen=True)
class Goal:
    text: str
    verdict: str  # "met", "not met" or "not evaluated"
    figures: str

    def line(self) -> str:
        return f"{self.text}: **{self.verdict}** ({self.figures})"


@dataclass(frozen=True)
class RealTable:
    name: str
    title: str
    caption: str
    rows: tuple[RealRow, ...]
    goals: tuple[Goal, ...]
    notes: tuple[str, ...] = ()
    protocol: Mapping[str, Any] = field(default_factory=dict)
    provenance: Mapping[str, Any] = field(default_factory=dict)


# --------------------------------------------------------------------------- building


def _scaled_rpe(record: Any, gt_cache: dict[tuple, Any]) -> float:
    """The record's RPE translation RMSE with its Sim(3) scale applied (NaN unless ok)."""
    from romeo_harness.core.association import associate
    from romeo_harness.core.metrics import relative_error
    from romeo_harness.report.export.record import load_record_sequence

    scale = record.run.metrics.get("sim3_scale")
    if record.state != "ok" or record.trajectory is None or scale is None:
        return math.nan
    key = (record.dataset, record.sequence, record.data_root,
           json.dumps(record.config.get("dataset_options") or {}, sort_keys=True))
    if key not in gt_cache:
        gt_cache[key] = load_record_sequence(record).gt
    settings = record.run.metrics.get("settings") or {}
    assoc = associate(ref=gt_cache[key], est=record.trajectory.subset(record.trajectory.valid),
                      max_dt_s=settings.get("max_dt_s", 0.01), offset_s=settings.get("offset_s", 0.0),
                      interpolate=bool(settings.get("interpolate", False)))
    rpe = relative_error(assoc, settings.get("rpe_delta", 1), settings.get("rpe_delta_unit", "frames"),
                         bool(settings.get("rpe_all_pairs", False)), scale=float(scale))
    return float(rpe.trans.rmse)


def _store_frame(root: Path) -> tuple[pd.DataFrame, list[str]]:
    """One row per complete record: key, status, frames, plugin and METRICS; and the notes
    of records whose scaled RPE could not be recomputed."""
    from romeo_harness.report.export.record import read_record
    from romeo_harness.run.store import ResultsStore

    rows, problems, gt_cache = [], [], {}
    for record_dir in ResultsStore(root).completed():
        record = read_record(record_dir)
        metrics = record.run.metrics if record.state in ("ok", "lost") else {}
        timing = record.run.timing or {}
        row = {"method": record.tag, "dataset": record.dataset, "sequence": record.sequence,
               "trial": record.trial, "status": record.state, "plugin": record.run.method,
               "frames": record.run.n_frames,
               "timed_on": f"{timing.get('device', '?')}, torch threads {timing.get('torch_threads', '?')}"}
        for name in METRICS:
            value = metrics.get(name)
            row[name] = float(value) if isinstance(value, (int, float)) else math.nan
        try:
            row["rpe_trans_sim3_m"] = _scaled_rpe(record, gt_cache)
        except (HarnessError, OSError) as exc:
            problems.append(f"{record.tag} on {record.dataset}/{record.sequence}: RPE trans not "
                            f"recomputed ({exc})")
        rows.append(row)
    if not rows:
        raise RecordsError(f"{root / 'runs'}: no complete record (run.json) found")
    return pd.DataFrame(rows), problems


def _order(datasets: Sequence[str]) -> list[str]:
    """Datasets in the paper's column order (vo_main: outdoor, then indoor), then the rest."""
    paper = [c.key for c in load_paper_table("vo_main").columns if not c.mean_of]
    return sorted(set(datasets), key=lambda d: (paper.index(d) if d in paper else len(paper), d))


def build_real_table(root: Path | str, methods: Sequence[str] | None = None,
                     name: str = "real") -> RealTable:
    """The table of the records under ``root`` (an experiment's out folder).

    Args:
        methods: tags to show, in this order within each sequence (default: every tag,
            in configs/paper/methods.yaml's order, then the rest sorted).
    """
    root = Path(root)
    if not (root / "runs").is_dir():
        raise RecordsError(f"{root}: no runs/ folder; expected an experiment's out folder")
    frame, problems = _store_frame(root)
    summary = summarize(frame, list(METRICS)).set_index(["method", "dataset", "sequence"])
    known = load_methods()
    records = read_records(root)
    oracles, sensor = store_oracles(records), store_sensor_depth(records)
    rgbd = store_rgbd_input(records)
    tags = list(methods) if methods is not None else sorted(
        set(frame["method"]), key=lambda t: (list(known).index(t) if t in known else len(known), t))
    first = frame.groupby(["method", "dataset", "sequence"]).first()
    frames_of = frame.groupby(["dataset", "sequence"])["frames"].max()
    path_of = frame.groupby(["dataset", "sequence"])["ref_path_length_m"].max()
    rows = []
    for dataset in _order(frame["dataset"]):
        for sequence in sorted(set(frame.loc[frame["dataset"] == dataset, "sequence"])):
            for tag in tags:
                if (tag, dataset, sequence) not in summary.index:
                    continue
                s, f = summary.loc[(tag, dataset, sequence)], first.loc[(tag, dataset, sequence)]
                ok = s["status"] == "ok"
                rte, ate = s["rte_rmse_m"], s["ate_rmse_m"]
                path = s["ref_path_length_m"]
                values = {
                    "path_m": float(path_of[(dataset, sequence)]),
                    "rte_m": rte, "rte_pct": 100.0 * rte / path if path > 0 else math.nan,
                    "scale_drift": s["scale_drift"], "ate_m": ate,
                    "ate_over_rte": ate / rte if rte > 0 else math.nan,
                    "rpe_trans_m": s["rpe_trans_sim3_m"], "rpe_rot_deg": s["rpe_rot_rmse_deg"],
                    "fps": s["fps"],
                }
                values = {k: (float(v) if ok or k == "path_m" else math.nan) for k, v in values.items()}
                if f["plugin"] == PRECOMPUTED:
                    values["fps"] = math.nan  # the file's reading, not the method's speed
                display = (DISPLAY.get(tag) or (known[tag].display if tag in known else tag))
                display += (ORACLE_MARK if tag in oracles else "") + (SENSOR_MARK if tag in sensor else "")
                display += RGBD_MARK if tag in rgbd else ""
                n = frames_of[(dataset, sequence)]
                rows.append(RealRow(dataset, sequence, tag, display, str(f["plugin"]), str(s["status"]),
                                    None if pd.isna(n) else int(n), values, tag in oracles, tag in sensor,
                                    float(s["rpe_trans_rmse_m"]) if ok else math.nan, tag in rgbd))
    notes = [f"{c.label}: {c.meaning}." for c in COLUMNS]
    notes += [f"`{LOST_TEXT}`: the run lost track, failed or timed out (its status), or the "
              "number is undefined (scale drift on a path too short for two fitted pieces; "
              "the FPS of a trajectory read from a file)."]
    notes += [f"FPS measured on: {', '.join(sorted(set(frame['timed_on'])))} (the machine: "
              "provenance)."]
    notes += [f"{d}/{q} moves only {p:.3f} m over its frames: its RTE %, scale drift and "
              "ATE/RTE say little." for (d, q), p in path_of.items() if p < SHORT_PATH_M]
    notes += [f"{r.display}: its depth prior is the dataset's own depth images (RGB-D sensor): a "
              "real measurement, privileged input a monocular method does not have; not an ORACLE."
              for r in _first_of(rows, "sensor_depth")]
    notes += [f"{r.display}: {oracles[r.method]}, not a model." for r in _first_of(rows, "oracle")]
    notes += [f"{r.display}: an RGB-D method (colour and depth images in), not a monocular one."
              for r in _first_of(rows, "rgbd")]
    notes += problems
    return RealTable(name, "VO on real sequences with ground truth",
                     "One row per (sequence, method): RTE (Sim(3)-aligned ATE), scale drift, ATE "
                     "(SE(3)-aligned), RPE between consecutive frames and FPS; medians over ok trials.",
                     tuple(rows), evaluate_goals(rows), tuple(notes))


def _first_of(rows: Sequence[RealRow], flag: str) -> list[RealRow]:
    seen: dict[str, RealRow] = {}
    for row in rows:
        if getattr(row, flag):
            seen.setdefault(row.method, row)
    return list(seen.values())


# --------------------------------------------------------------------------- goals


def _on(rows: Sequence[RealRow], key: tuple[str, str]) -> list[RealRow]:
    return [r for r in rows if (r.dataset, r.sequence) == key]


def _droid_configs(rows: Sequence[RealRow]) -> list[RealRow]:
    """DROID-VO configurations that use no ground truth (DIS, XFeat, learned flow)."""
    return [r for r in rows if r.plugin == "droid_vo" and not r.oracle]


def _rte_text(row: RealRow) -> str:
    if not row.ok or not math.isfinite(row.value("rte_m")):
        return f"{row.display}: {row.status}"
    return f"{row.display}: RTE {row.value('rte_m'):.4f} m = {row.value('rte_pct'):.2f} %"


def evaluate_goals(rows: Sequence[RealRow]) -> tuple[Goal, ...]:
    """The two goals of the real-sequence table, each met / not met with its figures, or
    not evaluated when the store has no record to judge it by."""
    goals = []
    text = (f"KITTI 00: RTE at most {KITTI_GOAL_PCT:g} % of the path for the best non-oracle "
            "DROID-VO configuration")
    droid = _droid_configs(_on(rows, KITTI_SEQUENCE))
    scored = [r for r in droid if r.ok and math.isfinite(r.value("rte_pct"))]
    if not droid:
        goals.append(Goal(text, "not evaluated", "no DROID-VO record on kitti/00"))
    else:
        best = min(scored, key=lambda r: r.value("rte_pct"), default=None)
        met = best is not None and best.value("rte_pct") <= KITTI_GOAL_PCT
        figures = "; ".join(_rte_text(r) for r in droid)
        figures = (f"best {best.display} {best.value('rte_pct'):.2f} %; " if best else "") + figures
        goals.append(Goal(text, "met" if met else "not met", figures))
    teddy = _on(rows, TEDDY_SEQUENCE)
    text = (f"TUM fr3/teddy: RoMeO-VO with the sensor prior has ATE/RTE at most "
            f"{TEDDY_ATE_OVER_RTE:g} and RTE below DROID-VO's (best of DIS/XFeat)")
    sensor = [r for r in teddy if r.sensor_depth]
    droid = _droid_configs(teddy)
    if not sensor or not droid:
        missing = "RoMeO-VO sensor-prior" if not sensor else "DROID-VO"
        goals.append(Goal(text, "not evaluated", f"no {missing} record on fr3/teddy"))
        return tuple(goals)
    scored = [r for r in droid if r.ok and math.isfinite(r.value("rte_m"))]
    best = min(scored, key=lambda r: r.value("rte_m"), default=None)
    for row in sensor:
        ratio, rte = row.value("ate_over_rte"), row.value("rte_m")
        if not row.ok or not math.isfinite(ratio):
            goals.append(Goal(text, "not met", f"{row.display}: {row.status}"))
            continue
        below = best is None or rte < best.value("rte_m")
        than = (f"{best.display} {best.value('rte_m'):.4f} m" if best
                else "every DROID-VO configuration lost track or failed")
        figures = (f"{row.display}: ATE/RTE {ratio:.3f} (goal <= {TEDDY_ATE_OVER_RTE:g}), "
                   f"RTE {rte:.4f} m vs {than}")
        met = ratio <= TEDDY_ATE_OVER_RTE and below
        goals.append(Goal(text, "met" if met else "not met", figures))
    return tuple(goals)


# --------------------------------------------------------------------------- rendering


def _text(row: RealRow, column: Column) -> str:
    value = row.value(column.key)
    return f"{value:.{column.decimals}f}" if math.isfinite(value) else LOST_TEXT


def _cells(row: RealRow) -> list[str]:
    return [f"{row.dataset}/{row.sequence}", "" if row.frames is None else str(row.frames),
            _text(row, COLUMNS[0]), row.display, row.status, *(_text(row, c) for c in COLUMNS[1:])]


HEADER = ("sequence", "frames", COLUMNS[0].label, "method", "status", *(c.label for c in COLUMNS[1:]))


def render_markdown(table: RealTable) -> str:
    """Title, caption, the table, its goals, notes, protocol and provenance."""
    lines = [f"# {table.title}", "", table.caption, "",
             "| " + " | ".join(HEADER) + " |",
             "|:---|---:|---:|:---|:---|" + "---:|" * (len(COLUMNS) - 1)]
    lines += ["| " + " | ".join(c.replace("|", "\\|") for c in _cells(r)) + " |" for r in table.rows]
    lines += ["", "## Goals", "", *(f"- {g.line()}" for g in table.goals)]
    lines += ["", "Notes:", "", *(f"- {n}" for n in table.notes)]
    if table.protocol:
        lines += ["", "Protocol:", "", *(f"- {line}" for line in protocol_lines(table.protocol))]
    lines += ["", "Provenance:", ""]
    lines += [f"- {key}: {value}" for key, value in flatten_provenance(table.provenance)]
    return "\n".join(lines) + "\n"


def render_latex(table: RealTable) -> str:
    """A booktabs ``table*``; goals, notes, protocol and provenance as ``%`` comments."""
    lines = [f"% {table.title}: generated by python -m harness table real; never edited by hand.",
             "% Needs \\usepackage{booktabs}."]
    lines += [f"% goal: {g.text}: {g.verdict} ({g.figures})" for g in table.goals]
    lines += [f"% note: {' '.join(n.split())}" for n in table.notes]
    lines += [f"% protocol: {' '.join(line.split())}" for line in protocol_lines(table.protocol)]
    lines.append("% provenance:")
    lines += [f"%   {key}: {value}" for key, value in flatten_provenance(table.provenance)]
    caption = f"{table.caption} {LOST_TEXT}: lost track or failed."
    lines += [r"\begin{table*}[t]", r"  \centering", f"  \\caption{{{tex_escape(caption)}}}",
              f"  \\label{{tab:harness_{table.name}}}",
              f"  \\begin{{tabular}}{{@{{}}lrrll{'r' * (len(COLUMNS) - 1)}@{{}}}}",
              r"    \toprule", "    " + " & ".join(tex_escape(h) for h in HEADER) + r" \\",
              r"    \midrule"]
    previous = None
    for row in table.rows:
        if previous is not None and (row.dataset, row.sequence) != previous:
            lines.append(r"    \midrule")
        previous = (row.dataset, row.sequence)
        lines.append("    " + " & ".join(tex_escape(c) for c in _cells(row)) + r" \\")
    lines += [r"    \bottomrule", r"  \end{tabular}", r"\end{table*}"]
    return "\n".join(lines) + "\n"


CSV_COLUMNS = ("dataset", "sequence", "frames", "method", "display", "status",
               *(c.key for c in COLUMNS), "rpe_trans_unscaled_m")


def render_csv(table: RealTable) -> str:
    """Full-precision numbers, empty where there is none (printed ``--``)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in table.rows:
        numbers = [*(r.value(c.key) for c in COLUMNS), r.rpe_trans_unscaled_m]
        writer.writerow([r.dataset, r.sequence, "" if r.frames is None else r.frames, r.method,
                         r.display, r.status, *(repr(v) if np.isfinite(v) else "" for v in numbers)])
    return buffer.getvalue()


def render_sidecar(table: RealTable) -> str:
    """The CSV's companion: columns, goals, notes, protocol and provenance (JSON)."""
    columns = {c.key: {"label": c.label, "meaning": c.meaning, "decimals": c.decimals} for c in COLUMNS}
    columns["rpe_trans_unscaled_m"] = {"label": "RPE trans (m, own scale)",
                                       "meaning": "the record's rpe_trans_rmse_m, no scale applied"}
    data = {"table": table.name, "title": table.title, "caption": table.caption, "columns": columns,
            "goals": [{"goal": g.text, "verdict": g.verdict, "figures": g.figures} for g in table.goals],
            "notes": list(table.notes), "protocol": table.protocol, "provenance": table.provenance}
    return json.dumps(jsonable(data), indent=1, allow_nan=False) + "\n"


RENDERERS = {"md": render_markdown, "tex": render_latex, "csv": render_csv}


def write_real_table(table: RealTable, out_dir: Path | str, stem: str | None = None,
                     formats: Sequence[str] = ("md", "tex", "csv")) -> list[Path]:
    """Write ``<out_dir>/<stem>.<fmt>`` per format (with csv, ``<stem>.provenance.json``)."""
    out_dir, stem = Path(out_dir), check_name(stem or table.name, "table name")
    written = []
    for fmt in formats:
        path = out_dir / f"{stem}.{fmt}"
        atomic_write_text(path, RENDERERS[fmt](table))
        written.append(path)
        if fmt == "csv":
            written.append(out_dir / f"{stem}.provenance.json")
            atomic_write_text(written[-1], render_sidecar(table))
    return written
