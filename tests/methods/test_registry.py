"""Finding a method: registry key, target string, installed entry point, or an error."""

from __future__ import annotations

import pytest

from romeo_harness.core.registry import RegistryError
from romeo_harness.methods.base import MethodError
from romeo_harness.methods.gt_noisy import GtNoisy
from romeo_harness.run import plugins
from romeo_harness.run.plugins import method_class, method_names


class _FakeEntryPoint:
    name = "my_vo"

    def load(self) -> type:
        return GtNoisy


def test_keys_targets_and_entry_points(monkeypatch: pytest.MonkeyPatch) -> None:
    assert method_class("gt_noisy") is GtNoisy
    assert method_class("romeo_harness.methods.gt_noisy:GtNoisy") is GtNoisy
    monkeypatch.setattr(plugins, "_entry_points", lambda: {"my_vo": _FakeEntryPoint()})
    assert "my_vo" in method_names() and method_class("my_vo") is GtNoisy


def test_unknown_names_and_non_methods_fail_clearly() -> None:
    with pytest.raises(RegistryError, match="did you mean gt_noisy"):
        method_class("gt_nosy")
    with pytest.raises(MethodError, match="not a VOMethod subclass"):
        method_class("romeo_harness.run.config_files:deep_merge")
