"""Dataset settings: a dataset's YAML + overrides -> checked adapter options.

A dataset YAML (``configs/datasets/<key>.yaml``, or ``<key>.yaml`` beside an installed
adapter: ``harness.run.plugins``) is flat: ``adapter`` (``module:Class``; read by the
registry), ``data_root`` (default ``data/<key>``, relative to the working directory),
``sequences`` (the paper's list) and the adapter's options (fields of its ``Config``
dataclass). Overrides are a mapping or CLI dotlist strings such as
``["stride=3", "resize=[512,320]", "recordings.office_loop=recording_2020-03-24_17-36-22"]``
(each value parsed with ``yaml.safe_load``). An unknown key or a wrong type is a
``ConfigError`` naming it, with close matches.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from romeo_harness.core.config import ConfigError, build_config, config_to_dict
from romeo_harness.datasets.base import DatasetAdapter
from romeo_harness.run.config_files import deep_merge, load_yaml, parse_dotlist
from romeo_harness.run.plugins import DATASETS

TOP_LEVEL_KEYS = ("adapter", "data_root", "sequences")


@dataclass(frozen=True)
class DatasetConfig:
    """Everything needed to open a dataset: where it is, which sequences, which options."""

    key: str
    data_root: Path
    sequences: tuple[str, ...]
    options: dict[str, Any]  # checked adapter options, as plain YAML values
    source: Path | None = None  # the YAML file read, if any

    def adapter(self) -> DatasetAdapter:
        return DATASETS.get(self.key)(self.data_root, **self.options)


def config_path(key: str) -> Path | None:
    """The dataset's YAML, as the registry finds it; None where it has none.

    Raises:
        RegistryError: unknown dataset key.
    """
    return DATASETS.config_path(key)


def dataset_sequences() -> dict[str, list[str]]:
    """Dataset key -> the sequences its YAML lists (the paper's), for every registered
    dataset that lists some; adapters are not imported."""
    out = {}
    for key in DATASETS.names():
        path = config_path(key)
        if path is not None:
            sequences = _sequences(load_yaml(path).get("sequences"), str(path))
            if sequences:
                out[key] = list(sequences)
    return out


def _sequences(value: Any, where: str) -> tuple[str, ...]:
    """A YAML list of sequence names as strings (YAML reads an unquoted 05 as 5)."""
    items = value or ()
    if isinstance(items, (list, tuple)) and all(isinstance(s, (str, int)) for s in items):
        return tuple(str(s) for s in items)
    raise ConfigError(f"{where}: sequences must be a list of names, got {value!r}")


def load_dataset_config(
    key: str, overrides: Mapping[str, Any] | Sequence[str] | None = None
) -> DatasetConfig:
    """Read the dataset's YAML, apply overrides, and check every option against its adapter.

    Raises:
        RegistryError: unknown dataset key.
        ConfigError: unknown option, wrong type or value (the message names the key).
    """
    adapter_cls = DATASETS.get(key)
    path = config_path(key)
    data: dict[str, Any] = load_yaml(path) if path is not None else {}
    if isinstance(overrides, Mapping):
        extra = dict(overrides)
    else:
        extra = parse_dotlist(list(overrides or ()))
    where = f"{key} dataset options"
    if "adapter" in extra:
        raise ConfigError(f"{where}: the adapter is the dataset's own (its YAML or entry "
                          "point); an override cannot change it")
    data = deep_merge(data, extra)
    data.pop("adapter", None)
    root = data.pop("data_root", f"data/{key}")
    sequences = _sequences(data.pop("sequences", ()), where)
    if not isinstance(root, (str, Path)):
        raise ConfigError(f"{where}: data_root must be a path, got {root!r}")
    config_cls = getattr(adapter_cls, "Config", None)
    if config_cls is not None and dataclasses.is_dataclass(config_cls):
        conf = build_config(config_cls, data, where=where)
        checked = {k: v for k, v in config_to_dict(conf).items() if k in data}
    elif data:
        raise ConfigError(f"{where}: {adapter_cls.__name__} takes no options, got {sorted(data)}")
    else:
        checked = {}
    return DatasetConfig(key, Path(root), sequences, checked, path)
