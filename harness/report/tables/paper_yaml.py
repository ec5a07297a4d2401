"""YAML with the line of every key, and checks whose errors name file, line and key path.

Every reader of configs/paper uses these, so a bad value is reported as
``configs/paper/vo_main.yaml:31: rows[8].cells[0]: expected ...``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from romeo_harness.report.tables.paper_model import METRICS, PaperTableError

_KEY = re.compile(r"[a-z0-9][a-z0-9_]*")


class YamlDocument:
    """A YAML file with the line of every key path, for errors that point at the line."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise PaperTableError(f"{path}: missing") from None
        try:
            node = yaml.compose(text, Loader=yaml.SafeLoader)
            self.data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f"{path}:{mark.line + 1}" if mark is not None else f"{path}"
            raise PaperTableError(f"{where}: not valid YAML ({exc})") from None
        self.lines: dict[tuple, int] = {}
        if node is not None:
            self._index(node, ())

    def _index(self, node: yaml.Node, path: tuple) -> None:
        self.lines[path] = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            seen: set[str] = set()
            for key_node, value_node in node.value:
                key = str(key_node.value)
                if key in seen:
                    raise PaperTableError(
                        f"{self.path}:{key_node.start_mark.line + 1}: {dotted((*path, key))}: "
                        "duplicate key; each key may appear once"
                    )
                seen.add(key)
                self._index(value_node, (*path, key))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                self._index(item, (*path, i))

    def line(self, path: tuple) -> int | None:
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path)

    def error(self, path: tuple, message: str) -> PaperTableError:
        line = self.line(path)
        where = f"{self.path}:{line}" if line is not None else str(self.path)
        return PaperTableError(f"{where}: {dotted(path) or '<top level>'}: {message}")


def dotted(path: Iterable) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def expect_mapping(doc: YamlDocument, value: Any, path: tuple, required: Sequence[str],
                   optional: Sequence[str] = ()) -> Mapping[str, Any]:
    """``value`` if it is a mapping with all ``required`` keys and no others than
    ``optional``; else an error naming the file, line and key path."""
    if not isinstance(value, Mapping):
        raise doc.error(path, f"expected a mapping with keys {list(required)}, got {value!r}")
    missing = [k for k in required if k not in value]
    if missing:
        raise doc.error(path, f"missing key(s) {missing}; expected {list(required)}"
                        + (f" and optionally {list(optional)}" if optional else ""))
    unknown = [k for k in value if k not in (*required, *optional)]
    if unknown:
        raise doc.error((*path, unknown[0]), f"unknown key {unknown[0]!r}; expected only "
                        f"{list(required) + list(optional)}")
    return value


def check_text(doc: YamlDocument, value: Any, path: tuple, nullable: bool = False) -> str | None:
    if value is None and nullable:
        return None
    if not isinstance(value, str) or not value.strip():
        raise doc.error(path, f"expected a non-empty string{' or null' if nullable else ''}, "
                        f"got {value!r}")
    return value


def check_key(doc: YamlDocument, value: Any, path: tuple) -> str:
    if not isinstance(value, str) or not _KEY.fullmatch(value):
        raise doc.error(path, f"expected a lowercase snake_case key, got {value!r}")
    return value


def check_list(doc: YamlDocument, value: Any, path: tuple, what: str) -> list:
    if not isinstance(value, list) or not value:
        raise doc.error(path, f"expected a non-empty list of {what}, got {value!r}")
    return value


def check_metrics(doc: YamlDocument, value: Any, path: tuple) -> tuple[str, ...]:
    items = check_list(doc, value, path, f"metrics from {list(METRICS)}")
    for i, m in enumerate(items):
        if m not in METRICS:
            raise doc.error((*path, i), f"expected a metric from {list(METRICS)}, got {m!r}")
    if len(set(items)) != len(items):
        raise doc.error(path, f"metrics repeat in {items}")
    return tuple(items)

