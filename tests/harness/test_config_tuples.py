"""Regression: fixed-length tuple hints coerce each value with its own type."""

from dataclasses import dataclass

import pytest

from romeo_harness.core.config import ConfigError, build_config


@dataclass(frozen=True)
class _Conf:
    size: tuple[int, float] = (1, 2.0)


def test_fixed_length_tuple_coerces_each_position():
    assert build_config(_Conf, {"size": [3, 4]}, where="t").size == (3, 4.0)
    with pytest.raises(ConfigError, match="expected 2 values"):
        build_config(_Conf, {"size": [1, 2, 3]}, where="t")
