"""Run one job: (method, config) on (dataset, sequence, trial) -> a record in the store.

The runner, not the method, owns the frame loop and the clock (``perf_counter`` around
each ``track`` call, synchronising CUDA when used) and reads peak memory. A method that
raises, loses track or exceeds the job's time limit yields a record with that status;
only setup errors (unknown dataset, missing data) propagate, and those write nothing, so
the next run retries them.
"""

from __future__ import annotations

import logging
import os
import platform
import re
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, replace
from datetime import datetime, timezone
from functools import lru_cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, Literal

import numpy as np

from romeo_harness.run.plugins import DATASETS
from romeo_harness.datasets.base import DatasetAdapter
from romeo_harness.core.sequence import Frame, Sequence
from romeo_harness.core.alignment import ALIGN_MODES
from romeo_harness.core.association import associate
from romeo_harness.core.config import REPO_ROOT, ConfigError, build_config, config_hash, config_to_dict, import_target
from romeo_harness.core.errors import HarnessError
from romeo_harness.core.evaluate import METRICS_VERSION, EvalSettings, evaluate
from romeo_harness.core.metrics import absolute_error
from romeo_harness.run.store import RunKey, check_same_config, jsonable, read_estimate_trajectory, read_json, read_run, update_metrics, write_record
from romeo_harness.core.trajectory import Trajectory
from romeo_harness.run.plugins import method_class
from romeo_harness.methods.base import Estimate, RunStatus, SequenceInfo, VOMethod

logger = logging.getLogger(__name__)

Outcome = Literal["ran", "skipped", "recomputed", "error"]
EMPTY_IMAGE = np.zeros((0, 0, 3), np.uint8)
# A method's timestamps must equal the frame stamps; this allows float re-computation.
STAMP_TOL_S = 1e-6
# Packages whose versions go into every record's provenance (when installed).
PROVENANCE_PACKAGES = (
    "romeo-harness", "numpy", "scipy", "pyyaml", "pandas", "torch", "opencv-python-headless",
    "ray",
)


class JobTimeout(BaseException):
    """The job's time limit passed. A BaseException so a method's ``except Exception``
    cannot swallow it."""


@dataclass(frozen=True)
class Job:
    """Everything a worker needs, as plain data (picklable for process pools and Ray)."""

    key: RunKey
    method: str  # registry key, "module:Class" or "file.py:Class"
    conf: Mapping[str, Any]  # resolved method config (JSON-ready)
    config_hash: str
    dataset: str  # registry key or target of the adapter
    root: str
    record_dir: str
    dataset_options: Mapping[str, Any] = field(default_factory=dict)
    eval: Mapping[str, Any] = field(default_factory=dict)  # EvalSettings fields
    alignment: tuple[str, ...] = ("se3", "sim3")
    timeout_s: float | None = None
    device: str = "cpu"
    overwrite: bool = False
    recompute_metrics: bool = False
    provenance: Mapping[str, Any] | None = None

    def resolved_config(self) -> dict[str, Any]:
        """What the config hash covers (the record stores it beside the hash)."""
        return {
            "method": self.method,
            "conf": dict(self.conf),
            "dataset": self.dataset,
            "dataset_options": dict(self.dataset_options),
            "device": self.device,
        }


@dataclass(frozen=True)
class JobResult:
    """What an executor hands back; the record on disk is the full story."""

    key: RunKey
    outcome: Outcome
    state: str  # the record's status state, or "error" when no record was written
    message: str = ""
    record_dir: str = ""
    metrics: Mapping[str, Any] = field(default_factory=dict)


# --------------------------------------------------------------------------- plugins


def dataset_class(name: str) -> type[DatasetAdapter]:
    """A registered adapter key or a ``module:Class`` / ``file.py:Class`` target."""
    if ":" in name:
        cls = import_target(name)
    else:
        cls = DATASETS.get(name)
    if not (isinstance(cls, type) and issubclass(cls, DatasetAdapter)):
        raise ConfigError(f"dataset {name!r} resolves to {cls!r}, not a DatasetAdapter subclass")
    return cls


def dataset_key(name: str) -> str:
    """The folder name of a dataset in the store: the adapter's ``name``, else the key."""
    if ":" not in name:
        return name
    cls = dataset_class(name)
    return cls.name or _snake(cls.__name__)


def default_tag(method: str) -> str:
    """Tag for a method given without a config file: its key, or the class in snake case."""
    return _snake(method.rpartition(":")[2]) if ":" in method else method


def _snake(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def method_config_hash(method: str, conf: Mapping[str, Any], dataset: str,
                       dataset_options: Mapping[str, Any], device: str) -> str:
    """Hash of what determines a trajectory (plugin versions included, data root not)."""
    payload = {
        "method": method,
        "method_version": method_class(method).version,
        "conf": conf,
        "dataset": dataset,
        "dataset_version": dataset_class(dataset).version,
        "dataset_options": dataset_options,
        "device": device,
    }
    return config_hash(payload)


def single_job(method: str, conf: Mapping[str, Any], dataset: str, root: Path | str, sequence: str,
               record_dir: Path | str, *, trial: int = 0, options: Mapping[str, Any] | None = None,
               tag: str | None = None, **fields: Any) -> "Job":
    """A Job for one (method, sequence) outside an experiment, config resolved and hashed."""
    from romeo_harness.run.store import RunKey

    resolved = resolve_method_conf(method, conf)
    options = dict(options or {})
    device = fields.get("device", "cpu")
    return Job(
        key=RunKey(tag or default_tag(method), dataset_key(dataset), sequence, trial),
        method=method,
        conf=resolved,
        config_hash=method_config_hash(method, resolved, dataset, options, device),
        dataset=dataset,
        root=str(root),
        record_dir=str(record_dir),
        dataset_options=options,
        **fields,
    )


def build_method(method: str, conf: Mapping[str, Any], device: str = "cpu") -> VOMethod:
    """Instantiate a plugin from its name and a plain config mapping (unknown keys raise)."""
    cls = method_class(method)
    return cls(build_config(cls.Config, conf, where=f"method {method!r} config"), device=device)


def resolve_method_conf(method: str, conf: Mapping[str, Any]) -> dict[str, Any]:
    """The full config (defaults filled in), JSON-ready; raises ConfigError on bad keys."""
    cls = method_class(method)
    return config_to_dict(build_config(cls.Config, conf, where=f"method {method!r} config"))


# --------------------------------------------------------------------------- timing


@dataclass
class FrameTimer:
    """Filled while the job runs, so a time-out still reports the frames done."""

    frame_s: list[float] = field(default_factory=list)
    load_s: float = 0.0
    start_s: float = 0.0
    finish_s: float = 0.0
    rss_start_mb: float = 0.0
    peak_rss_mb: float = 0.0
    cuda_peak_mb: float | None = None

    def summary(self, device: str) -> dict[str, Any]:
        track_s = float(np.sum(self.frame_s)) if self.frame_s else 0.0
        busy_s = track_s + self.finish_s
        n = len(self.frame_s)
        return {
            "per_frame_s": self.frame_s,
            "n_frames_timed": n,
            "start_s": self.start_s,
            "track_total_s": track_s,
            "finish_s": self.finish_s,
            "load_images_s": self.load_s,
            # FPS over the method's own work (track + finish), not image decoding.
            "fps": n / busy_s if busy_s > 0 and n else None,
            "mean_frame_s": track_s / n if n else None,
            "median_frame_s": float(np.median(self.frame_s)) if n else None,
            "peak_rss_mb": self.peak_rss_mb,
            "rss_growth_mb": max(0.0, self.peak_rss_mb - self.rss_start_mb),
            "cuda_peak_mb": self.cuda_peak_mb,
            "device": device,
            "torch_threads": _torch_threads(),
        }


def _max_rss_mb() -> float:
    # Linux reports ru_maxrss in KiB (macOS in bytes). A fresh worker per job makes the
    # peak the job's own.
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / (1024.0 * 1024.0) if sys.platform == "darwin" else rss / 1024.0


def _torch_threads() -> int | None:
    torch = sys.modules.get("torch")
    return int(torch.get_num_threads()) if torch is not None else None


def _cuda(device: str) -> Any:
    """The torch module when the job runs on CUDA and it is usable, else None."""
    if not device.startswith("cuda"):
        return None
    try:
        import torch
    except ImportError:
        return None
    return torch if torch.cuda.is_available() else None


@contextmanager
def deadline(seconds: float | None) -> Iterator[None]:
    """Raise JobTimeout in this (main) thread after ``seconds``; a no-op elsewhere.

    The executor also kills a worker that does not return in time (a C call that never
    reaches the interpreter), so this is the polite first attempt, not the only one.
    """
    usable = (
        seconds is not None
        and seconds > 0
        and hasattr(signal, "setitimer")
        and threading.current_thread() is threading.main_thread()
    )
    if not usable:
        yield
        return

    def _raise(signum: int, frame: Any) -> None:
        raise JobTimeout(f"job exceeded its time limit of {seconds} s")

    previous = signal.signal(signal.SIGALRM, _raise)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# --------------------------------------------------------------------------- frame loop


def run_method(method: VOMethod, seq: Sequence, info: SequenceInfo, timer: FrameTimer) -> Estimate:
    """Stream ``seq`` through ``method``; exceptions inside the method become failed status.

    Raises:
        JobTimeout: from :func:`deadline`.
        HarnessError: a frame could not be loaded (a data problem, not the method's).
    """
    cuda = _cuda(method.device)
    if cuda is not None:
        cuda.cuda.reset_peak_memory_stats()
    timer.rss_start_mb = _max_rss_mb()
    phase, index = "start", -1
    try:
        t0 = time.perf_counter()
        method.start(seq.camera, info)
        timer.start_s = time.perf_counter() - t0
        for index in range(len(seq)):
            phase = "track"
            frame = _load_frame(seq, index, method.needs_images, timer)
            t0 = time.perf_counter()
            method.track(frame)
            if cuda is not None:
                cuda.cuda.synchronize()
            timer.frame_s.append(time.perf_counter() - t0)
        phase = "finish"
        t0 = time.perf_counter()
        estimate = method.finish()
        if cuda is not None:
            cuda.cuda.synchronize()
        timer.finish_s = time.perf_counter() - t0
    except (JobTimeout, _FrameLoadError):
        raise
    except Exception as exc:  # a failure is a result: record it, never crash the run
        where = f"frame {index}" if phase == "track" else phase
        tb = "".join(traceback.format_exception(exc)[-3:]).strip()
        estimate = Estimate(
            None, RunStatus.failed(f"{type(exc).__name__} in {phase} ({where}): {exc}\n{tb}")
        )
    finally:
        timer.peak_rss_mb = _max_rss_mb()
        if cuda is not None:
            timer.cuda_peak_mb = cuda.cuda.max_memory_allocated() / 2**20
    if not isinstance(estimate, Estimate):
        message = f"finish() returned {type(estimate).__name__}, not Estimate"
        return Estimate(None, RunStatus.failed(message))
    return check_estimate(estimate, seq)


class _FrameLoadError(HarnessError):
    """Reading frame i failed: the data is broken, the method is not to blame."""


def _load_frame(seq: Sequence, index: int, needs_images: bool, timer: FrameTimer) -> Frame:
    if not needs_images:
        return Frame(index, float(seq.timestamps_s[index]), EMPTY_IMAGE, seq.camera)
    t0 = time.perf_counter()
    try:
        frame = seq.load_frame(index)
    except Exception as exc:
        where = f"{seq.dataset}/{seq.name}"
        raise _FrameLoadError(f"{where}: loading frame {index} failed: {exc}") from exc
    timer.load_s += time.perf_counter() - t0
    return frame


def check_estimate(estimate: Estimate, seq: Sequence) -> Estimate:
    """Enforce the contract: one pose per frame at the frame stamps; fill lost_at_frame."""
    status, traj = estimate.status, estimate.trajectory
    if status.state == "failed":
        return estimate
    problem = None
    if traj is None:
        problem = "returned no trajectory"
    elif len(traj) != len(seq):
        problem = f"returned {len(traj)} poses for {len(seq)} frames (one per frame expected)"
    else:
        err = float(np.max(np.abs(traj.timestamps_s - seq.timestamps_s))) if len(seq) else 0.0
        if err > STAMP_TOL_S:
            problem = f"pose timestamps differ from the frame timestamps by up to {err:.3g} s"
    if problem:
        return Estimate(None, RunStatus.failed(f"method {problem}"), logs=estimate.logs)
    if status.state == "lost" and status.lost_at_frame is None:
        invalid = np.flatnonzero(~traj.valid)
        frame = int(invalid[0]) if invalid.size else len(traj)
        return replace(estimate, status=RunStatus.lost(frame, status.message))
    return estimate


# --------------------------------------------------------------------------- metrics


@lru_cache(maxsize=1)
def evaluate_keys() -> tuple[str, ...]:
    """The scalar keys :func:`harness.evaluate.evaluate` returns, found by evaluating a
    tiny fixed helix (so this list can never drift from evaluate itself)."""
    t = np.arange(12, dtype=np.float64)
    positions = np.column_stack([np.cos(t / 3), np.sin(t / 3), 0.1 * t])
    traj = Trajectory.from_positions(t, positions)
    record = evaluate(ref=traj, est=traj)
    return tuple(k for k, v in record.items() if not isinstance(v, dict) and k != "metrics_version")


RUN_KEYS = ("status", "lost_at_frame", "fps", "tracking_rate_pct", "n_frames", "n_valid")


def metric_names(alignment: tuple[str, ...] = ("se3", "sim3")) -> list[str]:
    """Every scalar key of a metrics.json record for the given alignment modes."""
    extra = [f"ape_{mode}_rmse_m" for mode in alignment if mode not in ("se3", "sim3")]
    return [*RUN_KEYS, *evaluate_keys(), *extra]


def metrics_record(
    status: RunStatus,
    traj: Trajectory | None,
    gt: Trajectory | None,
    n_frames: int,
    fps: float | None,
    settings: EvalSettings,
    alignment: tuple[str, ...],
) -> dict[str, Any]:
    """The metrics.json content. Only an ok run gets numbers in the headline keys; a lost
    run's numbers on its valid frames go under ``partial`` (the tables show ``--``)."""
    n_valid = int(traj.valid.sum()) if traj is not None else 0
    record: dict[str, Any] = {
        "status": status.state,
        "lost_at_frame": status.lost_at_frame,
        "fps": fps if status.state in ("ok", "lost") else None,
        "tracking_rate_pct": 100.0 * n_valid / n_frames if n_frames else None,
        "n_frames": n_frames,
        "n_valid": n_valid,
        **{k: None for k in evaluate_keys()},
        **{f"ape_{m}_rmse_m": None for m in alignment if m not in ("se3", "sim3")},
        "eval_error": None,
        "alignment": list(alignment),
        "settings": asdict(settings),
        "metrics_version": METRICS_VERSION,
    }
    if traj is None or status.state in ("failed", "timeout"):
        return record
    if gt is None:
        record["eval_error"] = "sequence has no ground truth"
        return record
    try:
        values = evaluate(ref=gt, est=traj, settings=settings)
        assoc = associate(
            ref=gt, est=traj, max_dt_s=settings.max_dt_s, offset_s=settings.offset_s,
            interpolate=settings.interpolate,
        )
        for mode in alignment:
            if mode not in ("se3", "sim3"):
                err = absolute_error(assoc, mode, settings.align_num_frames)
                values[f"ape_{mode}_rmse_m"] = err.stats.rmse
    except HarnessError as exc:
        record["eval_error"] = str(exc)
        return record
    values = {k: v for k, v in values.items() if k not in ("settings", "metrics_version")}
    if status.state == "ok":
        record.update(values)
    else:
        record["partial"] = values
    return record


def _eval_settings(job: Job) -> EvalSettings:
    return build_config(EvalSettings, job.eval, where="eval settings")


def metrics_stale(record_dir: Path, job: Job) -> bool:
    metrics = read_json(record_dir / "metrics.json")
    return (
        metrics.get("settings") != jsonable(asdict(_eval_settings(job)))
        or metrics.get("alignment") != list(job.alignment)
        or metrics.get("metrics_version") != METRICS_VERSION
    )


def recompute_metrics(job: Job) -> dict[str, Any]:
    """Re-evaluate a finished record from its stored trajectory (no method is run)."""
    record_dir = Path(job.record_dir)
    run = read_run(record_dir)
    if run is None:
        raise HarnessError(f"{record_dir}: no finished record to re-evaluate")
    traj = read_estimate_trajectory(record_dir)
    gt = None
    if traj is not None:  # ground truth is only needed when there is something to score
        gt = dataset_class(job.dataset)(job.root, **job.dataset_options).load(job.key.sequence).gt
    timing = read_json(record_dir / "timing.json")
    metrics = metrics_record(
        RunStatus.from_dict(run["status"]),
        traj,
        gt,
        run.get("n_frames") or 0,
        timing.get("fps"),
        _eval_settings(job),
        job.alignment,
    )
    update_metrics(record_dir, metrics)
    return metrics


# --------------------------------------------------------------------------- provenance


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(
            ["git", "--no-optional-locks", "-C", str(REPO_ROOT), *args],
            capture_output=True, text=True, timeout=10, check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def collect_provenance() -> dict[str, Any]:
    """Git commit and dirty flag (tracked files), package versions, machine, time."""
    packages = {}
    for name in PROVENANCE_PACKAGES:
        try:
            packages[name] = version(name)
        except PackageNotFoundError:
            continue
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {
        "git_commit": _git("rev-parse", "HEAD"),
        "git_dirty": None if status is None else bool(status),
        "packages": packages,
        "python": platform.python_version(),
        "machine": {
            "hostname": platform.node(),
            "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(),
        },
        "argv": sys.argv,
    }


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


# --------------------------------------------------------------------------- one job


def execute_job(job: Job) -> JobResult:
    """Skip a finished record (re-evaluating it if its eval settings changed), else run.

    Raises:
        ConfigMismatch: a finished record under this key used a different config.
        HarnessError: setup problems (unknown plugin, missing data); nothing is written.
    """
    record_dir = Path(job.record_dir)
    existing = read_run(record_dir)
    if existing is not None and not job.overwrite:
        check_same_config(record_dir, job.config_hash, job.resolved_config())
        if job.recompute_metrics or metrics_stale(record_dir, job):
            metrics = recompute_metrics(job)
            return JobResult(job.key, "recomputed", existing["status"]["state"],
                             existing["status"]["message"], str(record_dir), metrics)
        return JobResult(job.key, "skipped", existing["status"]["state"],
                         existing["status"]["message"], str(record_dir),
                         read_json(record_dir / "metrics.json"))
    return _run_and_record(job)


def _run_and_record(job: Job) -> JobResult:
    started = _now()
    timer = FrameTimer()
    settings = _eval_settings(job)
    seq: Sequence | None = None
    estimate: Estimate
    try:
        with deadline(job.timeout_s):
            seq = dataset_class(job.dataset)(job.root, **job.dataset_options).load(job.key.sequence)
            method = build_method(job.method, job.conf, job.device)
            with tempfile.TemporaryDirectory(prefix="harness_work_") as work:
                info = SequenceInfo(
                    dataset=job.key.dataset,
                    name=job.key.sequence,
                    n_frames=len(seq),
                    environment=seq.environment,
                    trial=job.key.trial,
                    work_dir=Path(work),
                    frame_paths=tuple(seq.frame_paths),
                    gt=seq.gt if method.uses_ground_truth else None,
                )
                estimate = run_method(method, seq, info, timer)
    except JobTimeout as exc:
        if seq is None:
            message = f"{job.key}: loading the sequence took longer than {job.timeout_s} s"
            raise HarnessError(message) from None
        estimate = Estimate(None, RunStatus("timeout", None, str(exc)))
    timing = timer.summary(job.device)
    metrics = metrics_record(estimate.status, estimate.trajectory, seq.gt, len(seq),
                             timing["fps"], settings, job.alignment)
    return _write(job, estimate, metrics, timing, started, len(seq))


def _write(job: Job, estimate: Estimate, metrics: dict[str, Any], timing: dict[str, Any],
           started: str, n_frames: int | None) -> JobResult:
    status = estimate.status
    run = {
        "key": asdict(job.key),
        "method": job.method,
        "config_hash": job.config_hash,
        "config": job.resolved_config(),
        "status": status.to_dict(),
        "n_frames": n_frames,
        "started": started,
        "finished": _now(),
        "worker_pid": os.getpid(),
    }
    provenance = {
        **(job.provenance or collect_provenance()),
        "resolved_config": job.resolved_config(),
        "eval": dict(job.eval),
        "dataset_root": job.root,
    }
    write_record(job.record_dir, run=run, metrics=metrics, timing=timing, provenance=provenance,
                 estimate=estimate)
    first_line = status.message.splitlines()[0] if status.message else ""
    logger.info("%s: %s %s", job.key, status.state, first_line)
    return JobResult(job.key, "ran", status.state, status.message, job.record_dir, metrics)


def record_timeout(job: Job, message: str) -> JobResult:
    """Write a timeout record from outside the (killed) worker."""
    estimate = Estimate(None, RunStatus("timeout", None, message))
    settings = _eval_settings(job)
    metrics = metrics_record(estimate.status, None, None, 0, None, settings, job.alignment)
    metrics["n_frames"] = None
    return _write(job, estimate, metrics, FrameTimer().summary(job.device), _now(), None)


def record_crash(job: Job, message: str) -> JobResult:
    """Write a failed record for a job whose worker process died."""
    estimate = Estimate(None, RunStatus.failed(message))
    settings = _eval_settings(job)
    metrics = metrics_record(estimate.status, None, None, 0, None, settings, job.alignment)
    metrics["n_frames"] = None
    return _write(job, estimate, metrics, FrameTimer().summary(job.device), _now(), None)


def check_alignment(modes: tuple[str, ...]) -> tuple[str, ...]:
    bad = [m for m in modes if m not in ALIGN_MODES]
    if bad:
        raise ConfigError(f"unknown alignment mode(s) {bad}; expected some of {ALIGN_MODES}")
    return tuple(modes)
