"""Typed frozen config dataclasses built from plain mappings, config hashes, import targets.

Defaults live in each plugin's ``Config`` dataclass; YAML files hold only what differs.
A key the dataclass lacks is an error (glue-factory's struct mode), so a typo never
passes silently. Where the shipped configs live (checkout or installed package) is
decided in ``romeo_harness.core.resources`` and nowhere else.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import importlib
import importlib.util
import json
import os
import sys
import types
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from romeo_harness.core.errors import HarnessError
from romeo_harness.core.resources import checkout_root, package_dir

# The source checkout (for an installed wheel: the folder holding the package). Kept for
# tests and scripts of the checkout; the shipped configs are
# romeo_harness.core.resources.configs_dir(), never REPO_ROOT / "configs".
REPO_ROOT = checkout_root() or package_dir().parent


class ConfigError(HarnessError):
    """A config file or override is malformed, has unknown keys or wrong types."""


def expand_env_path(value: Path | str, what: str, example: str) -> Path:
    """``value`` with its environment variables expanded (``${DATA_ROOT}/kitti``), so one
    config file serves every machine. Raises ConfigError naming ``what`` (and ``example``,
    a setting that would do) when a variable it uses is not set."""
    expanded = os.path.expandvars(str(value))
    if "$" in expanded:
        raise ConfigError(f"{what} {str(value)!r} uses an environment variable that is not set "
                          f"(e.g. {example})")
    return Path(expanded)


def build_config(cls: type, data: Mapping[str, Any] | None, where: str = "config") -> Any:
    """Instantiate the (frozen) dataclass ``cls`` from ``data``, checking keys and types.

    Raises:
        ConfigError: unknown key (with suggestions), missing required key, wrong type.
    """
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    data = {} if data is None else data
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: expected a mapping for {cls.__name__}, got {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = [k for k in data if k not in fields]
    if unknown:
        hints = []
        for key in unknown:
            close = difflib.get_close_matches(str(key), fields, n=1)
            hints.append(f"{key!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        raise ConfigError(
            f"{where}: unknown key(s) {', '.join(hints)} for {cls.__qualname__}; "
            f"known keys: {', '.join(fields) or '(none)'}"
        )
    hints_by_name = typing.get_type_hints(cls)
    kwargs = {}
    for name, field in fields.items():
        if name in data:
            value = data[name]
            default = _default_of(field)
            if dataclasses.is_dataclass(default) and isinstance(value, Mapping):
                # a partial block overrides the keys it names on the field's own default
                # (RoMeO's engine default turns two_view_init off; `engine: {window: 8}`
                # must not turn it back on by starting from EngineConfig's defaults)
                value = _merged_onto(default, value)
            kwargs[name] = _coerce(value, hints_by_name[name], f"{where}.{name}")
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(f"{where}: missing required key {name!r} for {cls.__qualname__}")
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _default_of(field: dataclasses.Field) -> Any:
    """A dataclass field's default value (made by its factory), or MISSING."""
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return field.default


def _merged_onto(instance: Any, override: Mapping[str, Any]) -> dict[str, Any]:
    """``instance``'s init fields as a mapping with ``override`` applied, nested blocks
    merged onto the instance's own nested values (unknown keys kept, for the error)."""
    merged: dict[str, Any] = {f.name: getattr(instance, f.name) for f in dataclasses.fields(instance) if f.init}
    for key, value in override.items():
        current = merged.get(key)
        if dataclasses.is_dataclass(current) and isinstance(value, Mapping):
            value = _merged_onto(current, value)
        merged[key] = value
    return merged


def _coerce(value: Any, hint: Any, where: str) -> Any:
    """Check ``value`` against a type hint, converting YAML types (str -> Path, list -> tuple)."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if hint is Any or hint is object:
        return value
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in (a for a in args if a is not type(None)):
            try:
                return _coerce(value, arg, where)
            except ConfigError as exc:
                errors.append(str(exc))
        if len(errors) == 1:
            raise ConfigError(errors[0])
        raise ConfigError(f"{where}: {value!r} matches none of {hint}")
    if origin is typing.Literal:
        if value not in args:
            raise ConfigError(f"{where}: {value!r} is not one of {', '.join(map(repr, args))}")
        return value
    if dataclasses.is_dataclass(hint):
        return value if isinstance(value, hint) else build_config(hint, value, where)
    if origin in (tuple, Sequence, list) or hint in (tuple, list):
        if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(args) != len(value):
                raise ConfigError(f"{where}: expected {len(args)} values, got {len(value)}")
            pairs = enumerate(zip(args, value))
            return tuple(_coerce(v, a, f"{where}[{i}]") for i, (a, v) in pairs)
        item = args[0] if args else Any
        return tuple(_coerce(v, item, f"{where}[{i}]") for i, v in enumerate(value))
    if origin in (dict, Mapping) or hint in (dict, Mapping):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping, got {value!r}")
        val_hint = args[1] if len(args) == 2 else Any
        return {str(k): _coerce(v, val_hint, f"{where}.{k}") for k, v in value.items()}
    if hint is Path:
        if isinstance(value, (str, Path)):
            return Path(value)
        raise ConfigError(f"{where}: expected a path, got {value!r}")
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(f"{where}: expected true or false, got {value!r}")
    if hint is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ConfigError(f"{where}: expected an integer, got {value!r}")
    if hint is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise ConfigError(f"{where}: expected a number, got {value!r}")
    if hint is str:
        if isinstance(value, str):
            return value
        raise ConfigError(f"{where}: expected a string, got {value!r}")
    if isinstance(hint, type) and not isinstance(value, hint):
        raise ConfigError(f"{where}: expected {hint.__name__}, got {value!r}")
    return value


def config_to_dict(conf: Any) -> Any:
    """A JSON-ready copy of a config dataclass (Path -> str, tuple -> list), recursively."""
    if dataclasses.is_dataclass(conf) and not isinstance(conf, type):
        return {f.name: config_to_dict(getattr(conf, f.name)) for f in dataclasses.fields(conf)}
    if isinstance(conf, Mapping):
        return {str(k): config_to_dict(v) for k, v in conf.items()}
    if isinstance(conf, (list, tuple)):
        return [config_to_dict(v) for v in conf]
    if isinstance(conf, Path):
        return str(conf)
    return conf


def config_hash(payload: Any) -> str:
    """16 hex digits of the SHA-256 of a canonical JSON dump (key order irrelevant)."""
    text = json.dumps(config_to_dict(payload), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --------------------------------------------------------------------------- plugins


def import_target(target: str) -> Any:
    """Load ``"package.module:Attr"`` or ``"path/to/file.py:Attr"``.

    The file form lets a user try a plugin without packaging it; the module is named
    after the file's resolved path so that two files with one stem do not collide.
    """
    module_name, sep, attr = target.rpartition(":")
    if not sep or not module_name or not attr:
        raise ConfigError(
            f"plugin target {target!r} must look like 'module:Class' or 'file.py:Class'"
        )
    if module_name.endswith(".py"):
        path = Path(module_name).resolve()
        if not path.is_file():
            raise ConfigError(f"plugin file {path} not found (from {target!r})")
        unique = "harness_plugin_" + hashlib.sha1(str(path).encode()).hexdigest()[:10]
        module = _import_file(unique, path)
    else:
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            raise ConfigError(f"cannot import {module_name!r} for {target!r}: {exc}") from None
    try:
        return getattr(module, attr)
    except AttributeError:
        raise ConfigError(f"{module_name} has no attribute {attr!r} (from {target!r})") from None


def _import_file(name: str, path: Path) -> types.ModuleType:
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ConfigError(f"cannot load {path} as a Python module")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the file executes
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module
