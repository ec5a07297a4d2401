"""YAML include, typed dataclass configs (unknown keys are errors) and dotlist overrides."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest

from romeo_harness.core.config import (
    ConfigError,
    build_config,
    config_hash,
    config_to_dict,
    import_target,
)
from romeo_harness.run.config_files import deep_merge, load_yaml, parse_dotlist


@dataclass(frozen=True)
class Inner:
    sigma_m: float = 0.1
    mode: Literal["a", "b"] = "a"


@dataclass(frozen=True)
class Outer:
    name: str
    root: Path = Path("data")
    sizes: tuple[int, ...] = (1, 2)
    inner: Inner = field(default_factory=Inner)
    limit: float | None = None
    extra: dict[str, int] = field(default_factory=dict)


def test_include_merges_parents_first(tmp_path: Path) -> None:
    (tmp_path / "base.yaml").write_text("method: m\nconf: {a: 1, b: {c: 2, d: 3}}\n")
    (tmp_path / "child.yaml").write_text("include: base.yaml\nconf: {b: {d: 4}, e: 5}\n")
    expected = {"method": "m", "conf": {"a": 1, "b": {"c": 2, "d": 4}, "e": 5}}
    assert load_yaml(tmp_path / "child.yaml") == expected


def test_include_cycle_and_missing_file(tmp_path: Path) -> None:
    (tmp_path / "a.yaml").write_text("include: b.yaml\n")
    (tmp_path / "b.yaml").write_text("include: a.yaml\n")
    with pytest.raises(ConfigError, match="include cycle"):
        load_yaml(tmp_path / "a.yaml")
    (tmp_path / "c.yaml").write_text("include: nope.yaml\n")
    with pytest.raises(ConfigError, match=r"nope.yaml: config file not found \(included from"):
        load_yaml(tmp_path / "c.yaml")


def test_build_config_converts_and_checks_types() -> None:
    data = {"name": "x", "root": "r", "sizes": [3], "inner": {"sigma_m": 1}, "limit": 2}
    conf = build_config(Outer, data)
    assert conf == Outer("x", Path("r"), (3,), Inner(1.0, "a"), 2.0)
    assert config_to_dict(conf) == {**data, "inner": {"sigma_m": 1.0, "mode": "a"},
                                    "limit": 2.0, "extra": {}}
    for bad, message in [
        ({"name": 1}, r"Outer.name|\.name: expected a string"),
        ({"name": "x", "inner": {"mode": "c"}}, r"'c' is not one of 'a', 'b'"),
        ({"name": "x", "sizes": "12"}, "expected a list"),
        ({"name": "x", "limit": True}, "matches none of|expected a number"),
        ({}, "missing required key 'name'"),
    ]:
        with pytest.raises(ConfigError, match=message):
            build_config(Outer, bad)


def test_unknown_key_is_an_error_with_a_suggestion() -> None:
    message = r"exp.yaml.inner: unknown key\(s\) 'sigma' \(did you mean 'sigma_m'\?\)"
    with pytest.raises(ConfigError, match=message):
        build_config(Outer, {"name": "x", "inner": {"sigma": 1.0}}, where="exp.yaml")


def test_dotlist_overrides() -> None:
    over = parse_dotlist(["inner.sigma_m=0.5", "sizes=[4, 5]", "name=abc", "limit=null"])
    assert over == {"inner": {"sigma_m": 0.5}, "sizes": [4, 5], "name": "abc", "limit": None}
    merged = deep_merge({"name": "x", "inner": {"mode": "b"}}, over)
    assert build_config(Outer, merged).inner == Inner(0.5, "b")
    with pytest.raises(ConfigError, match="key=value"):
        parse_dotlist(["novalue"])


def test_config_hash_ignores_key_order() -> None:
    assert config_hash({"a": 1, "b": [1, 2]}) == config_hash({"b": [1, 2], "a": 1})
    assert config_hash({"a": 1}) != config_hash({"a": 2})


def test_import_target_forms(tmp_path: Path) -> None:
    assert import_target("romeo_harness.run.config_files:deep_merge") is deep_merge
    (tmp_path / "plug.py").write_text("VALUE = 42\n")
    assert import_target(f"{tmp_path / 'plug.py'}:VALUE") == 42
    with pytest.raises(ConfigError, match="has no attribute 'NOPE'"):
        import_target("romeo_harness.core.config:NOPE")
    with pytest.raises(ConfigError, match="must look like"):
        import_target("romeo_harness.core.config")
