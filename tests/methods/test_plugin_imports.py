"""No method plugin imports another: shared code lives in libraries (``methods/vo``,
``methods/priors``), and a plugin's own internals (``methods/romeo`` for RoMeO-VO) are
imported by that plugin alone. Read from the source, so a violation names file and line."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

METHODS = Path(__file__).resolve().parents[2] / "methods"
PACKAGE = "romeo_harness.methods"
PLUGINS = sorted(p.stem for p in METHODS.glob("*.py") if p.stem not in ("__init__", "base"))
LIBRARIES = ("vo", "priors")
INTERNALS = {"romeo": "romeo_vo"}  # internals package -> the one plugin that may use it


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, module) of every absolute import in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
            found += [(node.lineno, f"{node.module}.{alias.name}") for alias in node.names]
    return found


def _method_part(module: str) -> str | None:
    """The top-level part of ``romeo_harness.methods`` a module belongs to, if any."""
    if not module.startswith(PACKAGE + "."):
        return None
    return module[len(PACKAGE) + 1:].split(".")[0]


def _violations(path: Path, allowed: set[str]) -> list[str]:
    bad = []
    for line, module in _imports(path):
        part = _method_part(module)
        forbidden = part in PLUGINS or part in INTERNALS
        if forbidden and part not in allowed and part != path.stem:
            bad.append(f"{path.relative_to(METHODS.parent)}:{line} imports {module}")
    return bad


def test_the_plugins_are_found() -> None:
    assert {"droid_vo", "romeo_vo", "constant_velocity"} <= set(PLUGINS)


@pytest.mark.parametrize("plugin", PLUGINS)
def test_a_plugin_imports_no_other_plugin_and_only_its_own_internals(plugin: str) -> None:
    own = {package for package, owner in INTERNALS.items() if owner == plugin}
    assert _violations(METHODS / f"{plugin}.py", own) == []


@pytest.mark.parametrize("package", [*LIBRARIES, *INTERNALS])
def test_libraries_and_internals_import_no_plugin(package: str) -> None:
    allowed = {package} if package in INTERNALS else set()
    bad = [v for path in sorted((METHODS / package).rglob("*.py")) for v in _violations(path, allowed)]
    assert bad == []
