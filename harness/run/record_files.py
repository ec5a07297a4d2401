"""The files of one record folder: strict JSON, the estimate's arrays, clearing.

The layout itself (which file holds what) is documented in :mod:`harness.run.store`;
:mod:`harness.run.record` is the one writer and reader built on these helpers.
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from romeo_harness.core.errors import HarnessError
from romeo_harness.core.files import atomic_write, atomic_write_text
from romeo_harness.core.formats import write_tum
from romeo_harness.core.trajectory import Trajectory

if TYPE_CHECKING:
    from romeo_harness.methods.base import Estimate

MARKER = "run.json"
RECORD_FILES = (
    "trajectory.txt", "estimate.npz", "metrics.json", "timing.json", "provenance.json",
    "keyframes.npz", "points.npy", "diagnostics.npz",
)
LOGS_DIR = "logs"


class StoreError(HarnessError):
    """A results record is unreadable or inconsistent."""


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


def read_json(path: Path) -> dict[str, Any]:
    """A JSON object from ``path``; StoreError naming the file when absent or malformed."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StoreError(f"{path}: missing") from None
    except ValueError as exc:
        raise StoreError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise StoreError(f"{path}: a JSON {type(data).__name__}; expected an object")
    return data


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
        atomic_write(record_dir / "estimate.npz", lambda fh: np.savez(fh, **arrays))
        written.append("estimate.npz")
    if estimate.keyframe_depths:
        depths = {f"depth_{int(i):06d}": np.asarray(d) for i, d in estimate.keyframe_depths.items()}
        atomic_write(record_dir / "keyframes.npz", lambda fh: np.savez_compressed(fh, **depths))
        written.append("keyframes.npz")
    if estimate.points_m is not None:
        points = np.asarray(estimate.points_m)
        atomic_write(record_dir / "points.npy", lambda fh: np.save(fh, points))
        written.append("points.npy")
    if estimate.diagnostics:
        diag = {str(k): np.asarray(v) for k, v in estimate.diagnostics.items()}
        atomic_write(record_dir / "diagnostics.npz", lambda fh: np.savez_compressed(fh, **diag))
        written.append("diagnostics.npz")
    for name, text in estimate.logs.items():
        atomic_write_text(record_dir / LOGS_DIR / f"{name}.txt", text)
        written.append(f"{LOGS_DIR}/{name}.txt")
    return written


def read_estimate_trajectory(record_dir: Path | str) -> Trajectory | None:
    """Every frame's pose with its valid mask, exactly as the method returned it."""
    path = Path(record_dir) / "estimate.npz"
    if not path.is_file():
        return None
    with np.load(path) as data:
        return Trajectory(data["timestamps_s"], data["world_from_cam"], data["valid"])
