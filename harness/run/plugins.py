"""The plugin registries of the run layer: methods and datasets by key, loaded lazily.

A method is found, in this order, as: a built-in key of ``METHODS``; a ``"module:Class"``
or ``"path/to/file.py:Class"`` target; or an entry point of an installed package in the
group ``romeo_harness.methods``.

A dataset is one adapter class plus one YAML, found as either

- a built-in: ``configs/datasets/<key>.yaml`` whose ``adapter: module:Class`` line names
  its adapter (in the repository's ``configs/`` or the working directory's); or
- an entry point of an installed package in the group ``romeo_harness.datasets``
  (``<key> = package.module:Class``), whose YAML is ``<key>.yaml`` beside that module.

A ``configs/datasets/<key>.yaml`` without an ``adapter:`` line is only settings: it
replaces the YAML of the dataset ``<key>`` registered otherwise. Facts that tables print
(display name, indoor/outdoor) are ClassVars of the adapter. Listing never imports a
plugin's module (datasets/README.md).
"""

from __future__ import annotations

import difflib
import importlib.util
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path

from romeo_harness.core.registry import Registry, RegistryError
from romeo_harness.run.config_files import config_dirs, load_yaml

METHOD_ENTRY_POINTS = "romeo_harness.methods"
# The plugin that reads a trajectory computed elsewhere: its run times the file's reading,
# not the method, so tables show no FPS for it.
PRECOMPUTED = "precomputed"

METHODS = Registry(
    "method",
    {
        "constant_velocity": "romeo_harness.methods.constant_velocity:ConstantVelocity",
        "droid_vo": "romeo_harness.methods.droid_vo:DroidVO",
        "romeo_vo": "romeo_harness.methods.romeo_vo:RomeoVO",
        "external": "romeo_harness.methods.external:External",
        "gt_noisy": "romeo_harness.methods.gt_noisy:GtNoisy",
        PRECOMPUTED: "romeo_harness.methods.precomputed:Precomputed",
    },
)


def _entry_points() -> dict[str, object]:
    return {ep.name: ep for ep in entry_points(group=METHOD_ENTRY_POINTS)}


def method_names() -> list[str]:
    """Built-in keys plus the names installed packages register as entry points."""
    return sorted(set(METHODS.names()) | set(_entry_points()))


def method_class(name: str) -> type:
    """The VOMethod subclass for a key, target string or entry-point name.

    Raises:
        RegistryError: unknown name (with suggestions); ConfigError: bad target.
    """
    from romeo_harness.core.config import import_target
    from romeo_harness.methods.base import MethodError, VOMethod

    if ":" in name:
        cls = import_target(name)
    elif name in METHODS.names():
        cls = METHODS.get(name)
    elif name in (eps := _entry_points()):
        cls = eps[name].load()
    else:
        cls = METHODS.get(name)  # raises with close matches
    if not (isinstance(cls, type) and issubclass(cls, VOMethod)):
        raise MethodError(f"method {name!r} resolves to {cls!r}, which is not a VOMethod subclass")
    if not hasattr(cls, "Config"):
        raise MethodError(f"method {name!r} ({cls.__qualname__}) has no Config dataclass")
    return cls


# --------------------------------------------------------------------------- datasets

DATASET_ENTRY_POINTS = "romeo_harness.datasets"


@dataclass(frozen=True)
class DatasetEntry:
    """Where a dataset key comes from, found without importing its adapter."""

    key: str
    target: str  # the adapter, "module:Class"
    config: Path | None  # its YAML (settings, the paper's sequences), if it has one
    origin: str  # the YAML or entry point that registers it, for messages


@dataclass(frozen=True)
class DatasetInfo:
    """The facts of a dataset that tables print, read from its adapter's ClassVars."""

    key: str
    display_name: str
    environment: str | None  # "indoor", "outdoor", or None where the adapter does not say


def _dataset_yamls() -> dict[str, list[Path]]:
    """Key -> its ``configs/datasets/<key>.yaml`` files, the working directory's first."""
    found: dict[str, list[Path]] = {}
    for folder in config_dirs():
        for path in sorted((folder / "datasets").glob("*.yaml")):
            found.setdefault(path.stem, []).append(path)
    return found


def _adapter_line(path: Path) -> str | None:
    """The ``adapter:`` of a dataset YAML, checked to look like ``module:Class``."""
    target = load_yaml(path).get("adapter")
    if target is not None and (not isinstance(target, str) or ":" not in target):
        raise RegistryError(f"{path}: adapter must be 'module:Class', got {target!r}")
    return target


def _dataset_entry_points() -> dict[str, object]:
    return {ep.name: ep for ep in entry_points(group=DATASET_ENTRY_POINTS)}


def _yaml_beside(target: str, key: str) -> Path | None:
    """``<key>.yaml`` in the folder of the target's module, located without importing it
    (only its parent packages are imported, as Python needs them to find it)."""
    module = target.partition(":")[0]
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.origin:
        return None
    path = Path(spec.origin).parent / f"{key}.yaml"
    return path if path.is_file() else None


class DatasetRegistry:
    """Dataset key -> adapter class, YAML and facts; a lookup reads the YAMLs and entry
    points afresh, so a working directory's ``configs/`` and new installs count at once."""

    def names(self) -> list[str]:
        """Every registered key, sorted: built-in YAMLs with an adapter, and entry points."""
        built_in = {key for key, paths in _dataset_yamls().items()
                    if any(_adapter_line(p) for p in paths)}
        return sorted(built_in | set(_dataset_entry_points()))

    def entry(self, key: str) -> DatasetEntry:
        """Where ``key`` is registered (its adapter target and its YAML), without importing
        the adapter.

        Raises:
            RegistryError: unknown key, with close matches.
        """
        paths = _dataset_yamls().get(key, [])
        settings = paths[0] if paths else None
        for path in paths:
            target = _adapter_line(path)
            if target:
                return DatasetEntry(key, target, settings, str(path))
        point = _dataset_entry_points().get(key)
        if point is not None:
            target = f"{point.module}:{point.attr}"
            dist = getattr(getattr(point, "dist", None), "name", None) or "an installed package"
            config = settings or _yaml_beside(target, key)
            return DatasetEntry(key, target, config, f"entry point {key} = {target} of {dist}")
        raise self._unknown(key, settings)

    def get(self, key: str) -> type:
        """The adapter class of ``key``, imported now and checked.

        Raises:
            RegistryError: unknown key; a target that does not import, is not a
                DatasetAdapter subclass, or whose ``name`` is not the key.
        """
        from romeo_harness.core.config import ConfigError, import_target
        from romeo_harness.datasets.base import DatasetAdapter

        entry = self.entry(key)
        try:
            cls = import_target(entry.target)
        except ConfigError as exc:
            raise RegistryError(f"dataset {key!r} ({entry.origin}): {exc}") from None
        if not (isinstance(cls, type) and issubclass(cls, DatasetAdapter)):
            raise RegistryError(f"dataset {key!r} ({entry.origin}): {entry.target} is not a "
                                "DatasetAdapter subclass")
        if cls.name != key:
            raise RegistryError(f"dataset {key!r} ({entry.origin}): {entry.target} has name "
                                f"{cls.name!r}; an adapter's name must be its registry key")
        return cls

    def config_path(self, key: str) -> Path | None:
        """The YAML of ``key`` (see the module docstring), None where it has none."""
        return self.entry(key).config

    def info(self, key: str) -> DatasetInfo:
        """Display name and indoor/outdoor of ``key`` (imports its adapter)."""
        cls = self.get(key)
        return DatasetInfo(key, getattr(cls, "display_name", "") or key,
                           getattr(cls, "environment", None))

    def _unknown(self, key: str, settings: Path | None) -> RegistryError:
        names = self.names()
        close = difflib.get_close_matches(key, names, n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        lacking = (f"; {settings} names no adapter (add a line `adapter: module:Class`)"
                   if settings is not None else "")
        return RegistryError(f"unknown dataset {key!r}{hint}{lacking} (known: {', '.join(names)})")


DATASETS = DatasetRegistry()
