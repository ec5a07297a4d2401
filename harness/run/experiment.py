"""Experiments: methods x datasets x sequences x trials from one YAML file.

``configs/experiments/<name>.yaml`` names method tags (``configs/methods/<tag>.yaml``,
or inline entries), datasets with their roots and sequences, trials, alignment modes,
evaluation settings and the per-job time limit. :func:`plan` turns it into jobs,
checking every config before anything runs; :func:`run_experiment` runs them through
an executor and returns the results.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from romeo_harness.core.config import ConfigError, build_config, expand_env_path
from romeo_harness.core.errors import HarnessError
from romeo_harness.core.evaluate import EvalSettings
from romeo_harness.run.config_files import config_dirs, deep_merge, load_yaml, parse_dotlist
from romeo_harness.run.job import (
    Job,
    JobResult,
    check_alignment,
    dataset_class,
    dataset_key,
    default_tag,
    method_config_hash,
    resolve_method_conf,
)
from romeo_harness.run.present import present_sequences
from romeo_harness.run.provenance import collect_provenance
from romeo_harness.run.record import is_complete
from romeo_harness.run.store import ResultsStore, RunKey, check_same_config
from romeo_harness.run.store_lock import store_lock

logger = logging.getLogger(__name__)

DEFAULT_METRICS = ("ate_rmse_m", "rte_rmse_m", "rpe_trans_rmse_m", "rpe_rot_rmse_deg",
                   "tracked_rte_rmse_m", "completion", "scale_drift", "tracking_rate_pct", "fps")


@dataclass(frozen=True)
class MethodEntry:
    """A method under a tag. ``per_dataset`` maps a dataset key to ``{conf: {...}}``."""

    tag: str
    method: str
    conf: dict[str, Any] = field(default_factory=dict)
    per_dataset: dict[str, Any] = field(default_factory=dict)

    def conf_for(self, dataset: str) -> dict[str, Any]:
        override = self.per_dataset.get(dataset, {})
        if not isinstance(override, Mapping) or set(override) - {"conf"}:
            where = f"method {self.tag!r}: per_dataset.{dataset}"
            raise ConfigError(f"{where} must be {{conf: {{...}}}}")
        return deep_merge(self.conf, override.get("conf") or {})


@dataclass(frozen=True)
class DatasetEntry:
    name: str  # registry key or "module:Class"
    root: Path | None = None  # None: taken from the generated synthetic suite
    # None: the dataset YAML's sequences (a real root), else every sequence under the root
    sequences: tuple[str, ...] | None = None
    options: dict[str, Any] = field(default_factory=dict)  # adapter keyword options
    # Shell patterns instead of sequences: every sequence under the root that matches and
    # loads with images and ground truth (harness/run/present.py); the rest are logged.
    present: tuple[str, ...] | None = None
    # Options of one sequence over ``options`` (a partial copy's own ground-truth file).
    sequence_options: dict[str, dict[str, Any]] = field(default_factory=dict)
    # The experiment's method tags that run here (None: all): a method that needs what
    # only some datasets have (sensor depth) is planned only where it can run.
    methods: tuple[str, ...] | None = None

    def options_for(self, sequence: str) -> dict[str, Any]:
        """The adapter options of one sequence: its ``sequence_options`` over ``options``."""
        return deep_merge(self.options, self.sequence_options.get(sequence) or {})


@dataclass(frozen=True)
class SyntheticSuite:
    """Generate ``datasets.synthetic.generate_suite(variant, root, seed)`` first."""

    variant: str = "tiny"
    seed: int = 0
    root: Path = Path("outputs/synthetic")


@dataclass(frozen=True)
class ExperimentConfig:
    name: str
    methods: tuple[Any, ...]  # tags (str) or inline MethodEntry mappings
    datasets: tuple[DatasetEntry, ...] = ()  # empty: every dataset of the synthetic suite
    out: Path = Path("outputs")  # the results store root
    trials: int = 1
    timeout_s: float | None = None  # per job
    # Per job: a run whose process's resident memory passes this is a failed record.
    # The whole process counts (the interpreter and its libraries too: ~0.5 GB with torch).
    memory_limit_mb: float | None = None
    device: str = "cpu"
    alignment: tuple[str, ...] = ("se3", "sim3")
    metrics: tuple[str, ...] = DEFAULT_METRICS  # shown in summaries and checked by regress
    eval: EvalSettings = field(default_factory=EvalSettings)
    synthetic: SyntheticSuite | None = None
    methods_dir: Path | None = None  # default: configs/methods beside the experiments folder


def load_experiment(
    path: Path | str, overrides: Sequence[str] = ()
) -> tuple[ExperimentConfig, Path]:
    """Read an experiment file (with ``include:``) plus ``key=value`` overrides.

    Relative paths in the file (out, roots, methods_dir) are relative to the working
    directory, like paths on the command line. Returns the config and its file path.
    """
    path = Path(path)
    data = deep_merge(load_yaml(path), parse_dotlist(overrides))
    conf = build_config(ExperimentConfig, data, where=str(path))
    if conf.trials < 1:
        raise ConfigError(f"{path}: trials must be >= 1, got {conf.trials}")
    check_alignment(conf.alignment)
    return conf, path.resolve()


def method_entry(spec: Any, search: Sequence[Path]) -> MethodEntry:
    """A tag -> ``<dir>/<tag>.yaml`` (``method: key``, ``conf:``, ``per_dataset:``); a tag
    without a file is a registered method with its defaults; a mapping is inline."""
    if isinstance(spec, Mapping):
        data = dict(spec)
        data.setdefault("tag", default_tag(str(data.get("method", ""))))
        return build_config(MethodEntry, data, where=f"method entry {spec}")
    if not isinstance(spec, str):
        raise ConfigError(f"method entries are tags or mappings, got {spec!r}")
    if spec.endswith((".yaml", ".yml")):
        candidates = [Path(spec)]
    else:
        candidates = [d / f"{spec}.yaml" for d in search]
    for file in candidates:
        if file.is_file():
            data = load_yaml(file)
            data.setdefault("tag", file.stem)
            return build_config(MethodEntry, data, where=str(file))
    return MethodEntry(tag=default_tag(spec), method=spec)


def _methods_search(conf: ExperimentConfig, config_path: Path | None) -> list[Path]:
    dirs = []
    if conf.methods_dir is not None:
        dirs.append(conf.methods_dir)
    if config_path is not None:
        dirs.append(config_path.parent.parent / "methods")
    dirs += [d / "methods" for d in config_dirs()]
    return list(dict.fromkeys(dirs))


def dataset_roots(conf: ExperimentConfig) -> dict[str, Path]:
    """Roots of the generated synthetic suite (generated now if asked), else {}."""
    if conf.synthetic is None:
        return {}
    try:
        from romeo_harness.datasets.synthetic import generate_suite
    except ImportError as exc:
        raise ConfigError(
            f"the experiment asks for a synthetic suite, but datasets.synthetic is missing ({exc})"
        ) from None
    roots = generate_suite(conf.synthetic.variant, conf.synthetic.root, conf.synthetic.seed)
    return {key: Path(root) for key, root in roots.items()}


def _expand_root(root: Path) -> Path:
    """A dataset root may name environment variables (``${DATA_ROOT}/kitti``), so one
    experiment file serves every machine."""
    return expand_env_path(root, "dataset root", "DATA_ROOT=/path/to/downloads")


def _with_dataset_config(ds: DatasetEntry) -> DatasetEntry:
    """Merge ``configs/datasets/<key>.yaml`` (preprocessing, the paper's sequence list)
    under the entry's own options and sequences. Synthetic suites skip this: they are
    written at working resolution already."""
    from romeo_harness.run.dataset_config import load_dataset_config
    from romeo_harness.run.plugins import DATASETS

    if ds.name not in DATASETS.names():
        return ds  # a "module:Class" adapter has no dataset YAML
    dconf = load_dataset_config(ds.name, ds.options)
    listed = ds.sequences or (None if ds.present is not None else dconf.sequences) or None
    return replace(ds, sequences=listed, options=dconf.options)


def _sequences_of(ds: DatasetEntry, cls: type, root: Path) -> tuple[str, ...]:
    """The entry's sequences: listed, found by ``present`` patterns, or all under the root."""
    if ds.present is not None:
        if ds.sequences:
            raise ConfigError(f"dataset {ds.name!r} (root {ds.root}): give sequences or "
                              "present patterns, not both")
        return tuple(present_sequences(cls, root, ds))
    if ds.sequences is None:
        return tuple(cls(root, **ds.options).sequence_names())
    unknown = sorted(set(ds.sequence_options) - set(ds.sequences))
    if unknown:
        raise ConfigError(f"dataset {ds.name!r} (root {ds.root}): sequence_options names "
                          f"{unknown}, which are not among its sequences {list(ds.sequences)}")
    return ds.sequences


def _entries_for(ds: DatasetEntry, entries: Sequence[MethodEntry]) -> list[MethodEntry]:
    """The method entries a dataset entry runs: its ``methods`` list, else all."""
    if ds.methods is None:
        return list(entries)
    unknown = [t for t in ds.methods if t not in {e.tag for e in entries}]
    if unknown:
        raise ConfigError(f"dataset {ds.name!r} (root {ds.root}): methods {unknown} are not "
                          f"method tags of this experiment ({[e.tag for e in entries]})")
    return [e for e in entries if e.tag in ds.methods]


def plan(
    conf: ExperimentConfig,
    config_path: Path | None = None,
    *,
    overwrite: bool = False,
    recompute_metrics: bool = False,
    provenance: Mapping[str, Any] | None = None,
) -> list[Job]:
    """Every job of the experiment, in a stable order; all configs are checked here.

    Raises:
        ConfigError: unknown keys, unknown plugins, a dataset without a root.
        ConfigMismatch: a finished record under a job's key has a different config.
    """
    store = ResultsStore(conf.out)
    search = _methods_search(conf, config_path)
    entries = [method_entry(spec, search) for spec in conf.methods]
    tags = [e.tag for e in entries]
    if len(set(tags)) != len(tags):
        raise ConfigError(f"method tags must be unique, got {tags}")
    roots = dataset_roots(conf)
    provenance = dict(provenance) if provenance is not None else collect_provenance()
    datasets = conf.datasets or tuple(DatasetEntry(name=key) for key in roots)
    if not datasets:
        raise ConfigError(
            f"experiment {conf.name!r} names no datasets and generates no synthetic suite"
        )
    jobs = []
    for ds in datasets:
        here = _entries_for(ds, entries)  # checked before any data is read
        cls = dataset_class(ds.name)
        key = dataset_key(ds.name)
        root = _expand_root(ds.root) if ds.root is not None else roots.get(key)
        if root is None:
            raise ConfigError(
                f"dataset {ds.name!r} has no root (and no synthetic suite provides one)"
            )
        if ds.root is not None:
            ds = _with_dataset_config(ds)  # a real download: its dataset YAML applies
        sequences = _sequences_of(ds, cls, root)
        for entry in here:
            conf_dict = resolve_method_conf(entry.method, entry.conf_for(key))
            for sequence in sequences:
                options = ds.options_for(str(sequence))
                chash = method_config_hash(entry.method, conf_dict, ds.name, options, conf.device)
                for trial in range(conf.trials):
                    run_key = RunKey(entry.tag, key, str(sequence), trial)
                    jobs.append(
                        Job(
                            key=run_key,
                            method=entry.method,
                            conf=conf_dict,
                            config_hash=chash,
                            dataset=ds.name,
                            root=str(Path(root).resolve()),
                            record_dir=str(store.record_dir(run_key).resolve()),
                            dataset_options=options,
                            eval=asdict(conf.eval),
                            alignment=conf.alignment,
                            timeout_s=conf.timeout_s, memory_limit_mb=conf.memory_limit_mb,
                            device=conf.device,
                            overwrite=overwrite,
                            recompute_metrics=recompute_metrics,
                            provenance=provenance,
                        )
                    )
    if not overwrite:
        for job in jobs:
            check_same_config(Path(job.record_dir), job.config_hash, job.resolved_config())
    return jobs


def run_experiment(
    conf: ExperimentConfig,
    config_path: Path | None = None,
    *,
    executor: str = "local",
    jobs: int = 1,
    address: str | None = None,
    overwrite: bool = False,
    recompute_metrics: bool = False,
    progress: bool = True,
    executor_options: Mapping[str, Any] | None = None,
) -> list[JobResult]:
    """Plan, skip what is finished, run the rest; one JobResult per job."""
    from romeo_harness.run.executors import make_executor

    all_jobs = plan(conf, config_path, overwrite=overwrite, recompute_metrics=recompute_metrics)
    with store_lock(conf.out):
        todo = [j for j in all_jobs if overwrite or not is_complete(j.record_dir)]
        logger.info("%s: %d jobs, %d to run", conf.name, len(all_jobs), len(todo))
        ran = {}
        if todo:
            runner = make_executor(executor, jobs=jobs, address=address, progress=progress,
                                   **dict(executor_options or {}))
            ran = {r.key: r for r in runner.run(todo)}
        # Finished records are checked (and re-evaluated if their eval settings changed)
        # in this process: cheaper than a worker per record, and no method runs.
        return [ran[j.key] if j.key in ran else _skip_or_recompute(j) for j in all_jobs]


def _skip_or_recompute(job: Job) -> JobResult:
    from romeo_harness.run.runner import execute_job

    try:
        return execute_job(job)
    except HarnessError as exc:
        return JobResult(job.key, "error", "error", str(exc), job.record_dir)


def summary_table(conf: ExperimentConfig, results: Sequence[JobResult]) -> Any:
    """Medians over trials per (method, dataset, sequence) for this experiment's runs."""
    from romeo_harness.run.store import summarize

    store = ResultsStore(conf.out)
    table = store.table([r.key for r in results if r.outcome != "error"])
    return summarize(table, conf.metrics)
