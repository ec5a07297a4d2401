"""The results store: one folder per run, written atomically, so experiments resume.

Layout (``<root>`` is an experiment's ``out``)::

    <root>/runs/<dataset>/<sequence>/<method_tag>/trial_<k>/   ("/" in a sequence name -> "__")
        trajectory.txt    TUM "t tx ty tz qx qy qz qw", world_from_cam, valid poses only
        estimate.npz      every frame: timestamps_s (N,), world_from_cam (N,4,4), valid (N,)
        metrics.json      evaluate() keys + status, fps, tracking_rate_pct, settings
        timing.json       per-frame seconds, fps, peak memory
        provenance.json   git commit + dirty flag, package versions, machine, resolved config
        keyframes.npz / points.npy / diagnostics.npz / logs/*.txt   (when the method gives them)
        run.json          the marker, written last: key, config hash, resolved config, status

Every file is written to a temporary name and renamed (``os.replace``), and a record is
complete only once ``run.json`` exists, so a run killed at any moment leaves either a
complete record or one the next run redoes. The config hash is part of the run key:
a record made with a different config under the same (method tag, dataset, sequence,
trial) is refused rather than silently reused or overwritten.
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from romeo_harness.core.errors import HarnessError
from romeo_harness.core.files import atomic_write, atomic_write_text
from romeo_harness.core.formats import write_tum
from romeo_harness.core.trajectory import Trajectory

if TYPE_CHECKING:
    import pandas as pd

    from romeo_harness.methods.base import Estimate

RECORD_VERSION = 1
MARKER = "run.json"
RECORD_FILES = (
    "trajectory.txt", "estimate.npz", "metrics.json", "timing.json", "provenance.json",
    "keyframes.npz", "points.npy", "diagnostics.npz",
)
LOGS_DIR = "logs"


class StoreError(HarnessError):
    """A results record is unreadable or inconsistent."""


class ConfigMismatch(StoreError):
    """A finished record under this key was made with a different config."""


@dataclass(frozen=True, order=True)
class RunKey:
    """What identifies a run, besides its config hash."""

    tag: str  # method tag: the method config's file stem
    dataset: str
    sequence: str
    trial: int

    def relpath(self) -> Path:
        # Some sequence names hold a slash (Cambridge "Scene/seq1"): one folder each.
        sequence = self.sequence.replace("/", "__")
        return Path("runs") / self.dataset / sequence / self.tag / f"trial_{self.trial}"

    def __str__(self) -> str:
        return f"{self.tag} on {self.dataset}/{self.sequence} trial {self.trial}"


# --------------------------------------------------------------------------- atomic files


def jsonable(value: Any) -> Any:
    """Numpy scalars -> Python, NaN/inf -> None (strict JSON has no NaN), Paths -> str."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, Path):
        return str(value)
    return value


def atomic_write_json(path: Path, data: Mapping[str, Any]) -> None:
    atomic_write_text(path, json.dumps(jsonable(data), indent=1, allow_nan=False) + "\n")


def _atomic_save(path: Path, write: Any) -> None:
    atomic_write(path, write)


def read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StoreError(f"{path}: missing") from None
    except ValueError as exc:
        raise StoreError(f"{path}: not valid JSON ({exc})") from None


# --------------------------------------------------------------------------- one record


def read_run(record_dir: Path | str) -> dict[str, Any] | None:
    """The marker of a complete record, or None when the record is absent or unfinished."""
    marker = Path(record_dir) / MARKER
    return read_json(marker) if marker.is_file() else None


def _flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(data, Mapping):
        out: dict[str, Any] = {}
        for key, value in data.items():
            out.update(_flatten(value, f"{prefix}{key}."))
        return out
    return {prefix[:-1]: data}


def check_same_config(record_dir: Path, config_hash: str, config: Mapping[str, Any]) -> None:
    """Raise ConfigMismatch (naming the differing keys) if the record's hash differs."""
    run = read_run(record_dir)
    if run is None or run.get("config_hash") == config_hash:
        return
    old, new = _flatten(run.get("config", {})), _flatten(jsonable(config))
    diffs = [
        f"{k}: {old.get(k, '<unset>')!r} (stored) vs {new.get(k, '<unset>')!r} (now)"
        for k in sorted(set(old) | set(new))
        if old.get(k, "<unset>") != new.get(k, "<unset>")
    ]
    detail = "; ".join(diffs[:5]) + (f"; ... {len(diffs) - 5} more" if len(diffs) > 5 else "")
    raise ConfigMismatch(
        f"{record_dir} holds results made with config {run.get('config_hash')}, not "
        f"{config_hash} ({detail or 'same values, different hash'}). Give the changed config "
        "its own method tag (a new configs/methods/<tag>.yaml), or rerun with --overwrite"
    )


def clear_record(record_dir: Path) -> None:
    """Make a record incomplete first (marker gone), then remove its files."""
    record_dir = Path(record_dir)
    (record_dir / MARKER).unlink(missing_ok=True)
    for name in RECORD_FILES:
        (record_dir / name).unlink(missing_ok=True)
    shutil.rmtree(record_dir / LOGS_DIR, ignore_errors=True)
    for stale in record_dir.glob(".*.tmp") if record_dir.is_dir() else ():
        stale.unlink(missing_ok=True)


def write_estimate(record_dir: Path, estimate: "Estimate") -> list[str]:
    """Write the estimate's files; returns their names."""
    written = []
    traj = estimate.trajectory
    if traj is not None:
        if traj.valid.any():
            write_tum(record_dir / "trajectory.txt", traj.subset(traj.valid))
            written.append("trajectory.txt")
        arrays = {"timestamps_s": traj.timestamps_s, "world_from_cam": traj.world_from_cam,
                  "valid": traj.valid}
        _atomic_save(record_dir / "estimate.npz", lambda fh: np.savez(fh, **arrays))
        written.append("estimate.npz")
    if estimate.keyframe_depths:
        depths = {f"depth_{int(i):06d}": np.asarray(d) for i, d in estimate.keyframe_depths.items()}
        _atomic_save(record_dir / "keyframes.npz", lambda fh: np.savez_compressed(fh, **depths))
        written.append("keyframes.npz")
    if estimate.points_m is not None:
        points = np.asarray(estimate.points_m)
        _atomic_save(record_dir / "points.npy", lambda fh: np.save(fh, points))
        written.append("points.npy")
    if estimate.diagnostics:
        diag = {str(k): np.asarray(v) for k, v in estimate.diagnostics.items()}
        _atomic_save(record_dir / "diagnostics.npz", lambda fh: np.savez_compressed(fh, **diag))
        written.append("diagnostics.npz")
    for name, text in estimate.logs.items():
        atomic_write_text(record_dir / LOGS_DIR / f"{name}.txt", text)
        written.append(f"{LOGS_DIR}/{name}.txt")
    return written


def write_record(
    record_dir: Path | str,
    *,
    run: Mapping[str, Any],
    metrics: Mapping[str, Any],
    timing: Mapping[str, Any],
    provenance: Mapping[str, Any],
    estimate: "Estimate | None",
) -> Path:
    """Write a complete record; the marker ``run.json`` goes last."""
    record_dir = Path(record_dir)
    record_dir.mkdir(parents=True, exist_ok=True)
    clear_record(record_dir)
    files = write_estimate(record_dir, estimate) if estimate is not None else []
    atomic_write_json(record_dir / "timing.json", timing)
    atomic_write_json(record_dir / "provenance.json", provenance)
    atomic_write_json(record_dir / "metrics.json", metrics)
    files += ["timing.json", "provenance.json", "metrics.json"]
    marker = {**run, "record_version": RECORD_VERSION, "files": files}
    atomic_write_json(record_dir / MARKER, marker)
    return record_dir


def update_metrics(record_dir: Path | str, metrics: Mapping[str, Any]) -> None:
    """Replace metrics.json of a complete record (recomputation never touches the rest)."""
    atomic_write_json(Path(record_dir) / "metrics.json", metrics)


def read_estimate_trajectory(record_dir: Path | str) -> Trajectory | None:
    """Every frame's pose with its valid mask, exactly as the method returned it."""
    path = Path(record_dir) / "estimate.npz"
    if not path.is_file():
        return None
    with np.load(path) as data:
        return Trajectory(data["timestamps_s"], data["world_from_cam"], data["valid"])


# --------------------------------------------------------------------------- the store


class ResultsStore:
    """All records under one root (an experiment's ``out`` folder)."""

    def __init__(self, root: Path | str) -> None:
        self.root = Path(root)

    def record_dir(self, key: RunKey) -> Path:
        return self.root / key.relpath()

    def completed(self) -> Iterator[Path]:
        """Folders of complete records, in sorted order."""
        for marker in sorted((self.root / "runs").glob(f"*/*/*/trial_*/{MARKER}")):
            yield marker.parent

    def table(self, keys: Sequence[RunKey] | None = None) -> "pd.DataFrame":
        """One row per complete record (restricted to ``keys`` if given): key, status,
        config hash and every scalar metric; non-ok runs have NaN metrics."""
        import pandas as pd

        dirs = self.completed() if keys is None else (self.record_dir(k) for k in keys)
        rows = []
        for record in dirs:
            run = read_run(record)
            if run is None:
                continue
            metrics = read_json(record / "metrics.json")
            row = {
                "method": run["key"]["tag"],
                "dataset": run["key"]["dataset"],
                "sequence": run["key"]["sequence"],
                "trial": run["key"]["trial"],
                "status": run["status"]["state"],
                "message": run["status"]["message"],
                "config_hash": run["config_hash"],
                "record": str(record),
            }
            for name, value in metrics.items():
                if name not in row and (value is None or isinstance(value, (int, float))):
                    row[name] = np.nan if value is None else value
            rows.append(row)
        return pd.DataFrame(rows)


def summarize(table: "pd.DataFrame", metrics: Sequence[str]) -> "pd.DataFrame":
    """Per (method, dataset, sequence): medians over trials whose status is ok.

    ``n_ok`` / ``n_trials`` say how many trials the medians rest on, and ``status`` is
    "ok" only if every trial was; a metric with no ok trial is NaN (printed ``--``).
    """
    import pandas as pd

    group_cols = ["method", "dataset", "sequence"]
    if table.empty:
        return pd.DataFrame(columns=[*group_cols, "n_trials", "n_ok", "status", *metrics])
    rows = []
    for (method, dataset, sequence), group in table.groupby(group_cols, sort=True):
        ok = group[group["status"] == "ok"]
        states = group["status"].tolist()
        worst = next((s for s in ("failed", "timeout", "lost") if s in states), "ok")
        row = {
            "method": method,
            "dataset": dataset,
            "sequence": sequence,
            "n_trials": len(group),
            "n_ok": len(ok),
            "status": worst,
        }
        for name in metrics:
            values = ok[name].dropna() if name in ok else pd.Series(dtype=float)
            row[name] = float(np.median(values)) if len(values) else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def format_summary(summary: "pd.DataFrame", metrics: Sequence[str], decimals: int = 4) -> str:
    """A plain-text table; NaN shows as ``--`` (the paper's mark for lost/failed)."""
    header = ["method", "dataset", "sequence", "status", "ok", *metrics]
    lines = [header]
    for _, row in summary.iterrows():
        cells = [str(row["method"]), str(row["dataset"]), str(row["sequence"]), str(row["status"]),
                 f"{row['n_ok']}/{row['n_trials']}"]
        for name in metrics:
            value = row.get(name)
            missing = value is None or not np.isfinite(value)
            cells.append("--" if missing else f"{value:.{decimals}f}")
        lines.append(cells)
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(line, widths)).rstrip() for line in lines)
