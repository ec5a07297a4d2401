"""A partial nested block overrides only the keys it names, on the field's own default."""

from dataclasses import dataclass, field

import pytest

from romeo_harness.core.config import ConfigError, build_config


@dataclass(frozen=True)
class _Inner:
    a: int = 1
    b: int = 2


@dataclass(frozen=True)
class _Middle:
    inner: _Inner = field(default_factory=_Inner)
    c: int = 3


@dataclass(frozen=True)
class _Outer:
    middle: _Middle = field(default_factory=lambda: _Middle(inner=_Inner(a=10, b=20), c=30))


def test_a_partial_block_keeps_the_fields_own_defaults_at_every_depth():
    built = build_config(_Outer, {"middle": {"inner": {"b": 5}}})
    assert built.middle == _Middle(inner=_Inner(a=10, b=5), c=30)
    assert build_config(_Outer, {"middle": {"c": 7}}).middle == _Middle(inner=_Inner(a=10, b=20), c=7)


def test_unknown_keys_in_a_partial_block_are_still_refused():
    with pytest.raises(ConfigError, match=r"middle\.inner: unknown key\(s\) 'z'"):
        build_config(_Outer, {"middle": {"inner": {"z": 1}}})


def test_romeo_vo_engine_block_keeps_two_view_init_off():
    """RoMeO-VO starts at the metric prior, so its engine default has no two-view start;
    a config that only changes the window must not bring it back."""
    from romeo_harness.methods.romeo_vo import RomeoVO

    conf = build_config(RomeoVO.Config, {"engine": {"window": 8}})
    assert conf.engine.window == 8
    assert conf.engine.two_view_init is False
