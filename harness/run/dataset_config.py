"""Dataset settings: ``configs/datasets/<key>.yaml`` + overrides -> checked adapter options.

A dataset YAML is flat: ``data_root`` (default ``data/<key>``, relative to the working
directory), ``sequences`` (the paper's list) and the adapter's options (fields of its
``Config`` dataclass). Overrides are a mapping or CLI dotlist strings such as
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
from romeo_harness.run.config_files import config_dirs, deep_merge, load_yaml, parse_dotlist
from romeo_harness.run.plugins import DATASETS

TOP_LEVEL_KEYS = ("data_root", "sequences")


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
    """``configs/datasets/<key>.yaml`` in the first config dir that has it."""
    for folder in config_dirs():
        path = folder / "datasets" / f"{key}.yaml"
        if path.is_file():
            return path
    return None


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
    data = deep_merge(data, extra)
    where = f"{key} dataset options"
    root = data.pop("data_root", f"data/{key}")
    sequences = data.pop("sequences", ()) or ()
    if not isinstance(root, (str, Path)):
        raise ConfigError(f"{where}: data_root must be a path, got {root!r}")
    if isinstance(sequences, str) or not all(isinstance(s, (str, int)) for s in sequences):
        raise ConfigError(f"{where}: sequences must be a list of names, got {sequences!r}")
    config_cls = getattr(adapter_cls, "Config", None)
    if config_cls is not None and dataclasses.is_dataclass(config_cls):
        conf = build_config(config_cls, data, where=where)
        checked = {k: v for k, v in config_to_dict(conf).items() if k in data}
    elif data:
        raise ConfigError(f"{where}: {adapter_cls.__name__} takes no options, got {sorted(data)}")
    else:
        checked = {}
    return DatasetConfig(key, Path(root), tuple(str(s) for s in sequences), checked, path)
