"""Name -> lazily imported class registries for datasets and methods.

A registry maps a key to a ``"module:Class"`` string, so listing plugins never imports
their heavy dependencies. Unknown names fail with close matches as suggestions.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Mapping
from typing import Any

from romeo_harness.core.errors import HarnessError


class RegistryError(HarnessError):
    """Unknown plugin name or a target that does not import."""


class Registry:
    def __init__(self, kind: str, entries: Mapping[str, str]) -> None:
        self.kind = kind
        self._entries = dict(entries)

    def names(self) -> list[str]:
        return sorted(self._entries)

    def register(self, name: str, target: str) -> None:
        if name in self._entries and self._entries[name] != target:
            raise RegistryError(f"{self.kind} {name!r} is already registered as {self._entries[name]}")
        self._entries[name] = target

    def get(self, name: str) -> Any:
        if name not in self._entries:
            close = difflib.get_close_matches(name, self._entries, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise RegistryError(
                f"unknown {self.kind} {name!r}{hint} (known: {', '.join(self.names())})"
            )
        module_name, _, attr = self._entries[name].partition(":")
        module = importlib.import_module(module_name)
        try:
            return getattr(module, attr)
        except AttributeError:
            raise RegistryError(f"{self.kind} {name!r}: {self._entries[name]} does not exist") from None
