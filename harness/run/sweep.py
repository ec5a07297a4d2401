"""Prior-corruption sweeps: one experiment file expanded into methods x corruption x severity.

A sweep file (``configs/experiments/sweep_priors.yaml``) holds an ordinary experiment
under ``experiment:`` (datasets, store, trials, evaluation) and under ``sweep:`` the grid:

- ``variants``: tag -> method entry (``method:``, ``conf:``) whose mono prior is dialled;
  every one gets ``mono: {model: oracle, corruption: <kind>, severity: <s>}`` merged in.
- ``baselines``: method entries run once, whatever the prior (e.g. no depth prior).
- ``kinds`` and ``severities``: severity 0 is the ``good`` profile for every kind, so it
  runs once per variant (tag ``<variant>.good``); other points are ``<variant>.<kind>-<s>``.

The result is an :class:`ExperimentConfig` whose records live in one store, so a sweep
resumes like any experiment and a finished point is never run again.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from romeo_harness.core.config import ConfigError, build_config
from romeo_harness.run.config_files import deep_merge, load_yaml
from romeo_harness.run.experiment import ExperimentConfig
from romeo_harness.run.job import check_alignment, dataset_key

GOOD_TAG = "good"


@dataclass(frozen=True)
class SweepGrid:
    """The ``sweep:`` block of a sweep file."""

    variants: dict[str, Any]  # tag -> {method: key, conf: {...}}
    kinds: tuple[str, ...]
    severities: tuple[float, ...] = (0.0, 0.33, 0.67, 1.0)
    baselines: dict[str, Any] = field(default_factory=dict)  # tag -> {method, conf}
    adaptive_variant: str | None = None  # whose gate decisions are scored
    corrupted_abs_rel: float = 0.15  # a keyframe's prior is corrupted above this AbsRel

    def __post_init__(self) -> None:
        if not self.variants or not self.kinds:
            raise ConfigError("sweep: needs at least one variant and one kind")
        if any(not 0.0 <= s <= 1.0 for s in self.severities):
            raise ConfigError(f"sweep.severities must lie in [0, 1], got {list(self.severities)}")
        if self.adaptive_variant is not None and self.adaptive_variant not in self.variants:
            raise ConfigError(f"sweep.adaptive_variant {self.adaptive_variant!r} is not one of the "
                              f"variants {sorted(self.variants)}")
        if not self.corrupted_abs_rel > 0:
            raise ConfigError(f"sweep.corrupted_abs_rel must be > 0, got {self.corrupted_abs_rel}")
        for tag in (*self.variants, *self.baselines):
            if "." in tag:
                raise ConfigError(f"sweep: tag {tag!r} may not contain '.' (it separates the point)")


@dataclass(frozen=True)
class SweepPoint:
    """One method tag of the expanded experiment."""

    tag: str
    variant: str
    kind: str | None  # None: severity 0 (shared by every kind) or a baseline
    severity: float | None  # None: a baseline


def point_tag(variant: str, kind: str | None, severity: float) -> str:
    return f"{variant}.{GOOD_TAG}" if severity == 0 else f"{variant}.{kind}-{severity:g}"


def sweep_points(grid: SweepGrid) -> list[SweepPoint]:
    """Every point of the grid, baselines last, in a stable order."""
    points = []
    for variant in grid.variants:
        if 0.0 in grid.severities:
            points.append(SweepPoint(point_tag(variant, None, 0.0), variant, None, 0.0))
        for kind in grid.kinds:
            points += [SweepPoint(point_tag(variant, kind, s), variant, kind, s)
                       for s in grid.severities if s != 0]
    points += [SweepPoint(tag, tag, None, None) for tag in grid.baselines]
    return points


def _entry(tag: str, spec: Any, mono: Mapping[str, Any] | None, where: str) -> dict[str, Any]:
    if not isinstance(spec, Mapping) or "method" not in spec or set(spec) - {"method", "conf"}:
        raise ConfigError(f"{where}: must be {{method: key, conf: {{...}}}}, got {spec!r}")
    conf = dict(spec.get("conf") or {})
    if mono is not None:
        conf = deep_merge(conf, {"mono": dict(mono)})
    return {"tag": tag, "method": spec["method"], "conf": conf}


def load_sweep(path: Path | str) -> tuple[ExperimentConfig, SweepGrid, list[SweepPoint]]:
    """The sweep file's experiment with every point as an inline method entry, the grid
    and its points.

    Raises:
        ConfigError: a missing block, an unknown key, a malformed entry (with the file).
    """
    path = Path(path)
    data = load_yaml(path)
    if not isinstance(data, Mapping) or set(data) != {"experiment", "sweep"}:
        raise ConfigError(f"{path}: a sweep file has exactly two blocks, experiment: and sweep:")
    try:
        grid = build_config(SweepGrid, data["sweep"], where=f"{path}: sweep")
    except ConfigError as exc:
        raise ConfigError(exc if str(path) in str(exc) else f"{path}: {exc}") from None
    points = sweep_points(grid)
    methods = []
    for point in points:
        if point.severity is None:
            methods.append(_entry(point.tag, grid.baselines[point.tag], None,
                                  f"{path}: sweep.baselines.{point.tag}"))
            continue
        mono = ({"model": "oracle", "noise_profile": GOOD_TAG} if point.severity == 0 else
                {"model": "oracle", "corruption": point.kind, "severity": point.severity})
        methods.append(_entry(point.tag, grid.variants[point.variant], mono,
                              f"{path}: sweep.variants.{point.variant}"))
    experiment = dict(data["experiment"])
    if "methods" in experiment:
        raise ConfigError(f"{path}: experiment.methods comes from the sweep block; remove it")
    conf = build_config(ExperimentConfig, {**experiment, "methods": methods}, where=f"{path}: experiment")
    check_alignment(conf.alignment)
    return replace(conf, methods=tuple(methods)), grid, points


def named_sequences(conf: ExperimentConfig) -> set[tuple[str, str]] | None:
    """(dataset key, sequence) of every sequence the experiment names; None when a dataset
    names none (then every sequence under its root runs, and the store is the list)."""
    if not conf.datasets or not all(ds.sequences for ds in conf.datasets):
        return None
    return {(dataset_key(ds.name), str(name)) for ds in conf.datasets for name in ds.sequences}


def point_of(points: Sequence[SweepPoint], tag: str) -> SweepPoint | None:
    return next((p for p in points if p.tag == tag), None)
