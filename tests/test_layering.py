"""The package's layers, checked by walking every module's imports.

Each module under ``src/freegait`` is parsed; every ``import`` and ``from ... import`` it
executes (at module level or inside functions; ``if TYPE_CHECKING:`` blocks excluded) is
resolved to the freegait module it loads, relative imports and ``from package import
module`` included.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "freegait"

#: What the controller may import: the neutral interface and the robot's own description
#: (and the field readers that check its configuration, which load nothing but the errors).
CONTROLLER_MAY_IMPORT = (
    "freegait.interface",
    "freegait.robot",
    "freegait.command",
    "freegait.geometry",
    "freegait.stability",
    "freegait.errors",
    "freegait.validation",
    "freegait.controller",
)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _executed_imports(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    found: list[ast.Import | ast.ImportFrom] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.append(node)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def _resolve(base: str, name: str | None, level: int, is_package: bool) -> str:
    if level == 0:
        return name or ""
    parts = base.split(".")
    if not is_package:
        parts = parts[:-1]
    parts = parts[: len(parts) - (level - 1)]
    return ".".join(parts + ([name] if name else []))


@cache
def imports_of(module: str) -> frozenset[str]:
    """The freegait modules that ``module`` imports when it runs."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in _executed_imports(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        else:
            target = _resolve(module, node.module, node.level, path.name == "__init__.py")
            # `from pkg import mod` loads pkg.mod when it is a module of its own.
            targets = [
                f"{target}.{alias.name}" if f"{target}.{alias.name}" in MODULES else target
                for alias in node.names
            ]
        out.update(t for t in targets if t == "freegait" or t.startswith("freegait."))
    return frozenset(out)


def reachable(module: str) -> set[str]:
    """Every freegait module loaded by importing ``module`` (packages' ``__init__`` included)."""
    seen: set[str] = set()
    todo = [module]
    while todo:
        current = todo.pop()
        if current in seen or current not in MODULES:
            continue
        seen.add(current)
        for target in imports_of(current):
            parts = target.split(".")
            todo.extend(".".join(parts[: k + 1]) for k in range(1, len(parts)))
    return seen


def _within(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


CONTROLLER_MODULES = [m for m in MODULES if _within(m, "freegait.controller")]
SIM_MODULES = [m for m in MODULES if _within(m, "freegait.sim")]


def test_the_walk_finds_the_package() -> None:
    assert "freegait.controller.controller" in MODULES
    assert "freegait.interface" in imports_of("freegait.controller.controller")
    # A relative import and a function-level import are both seen.
    assert _resolve("freegait.sim.kinematic", "interface", 2, False) == "freegait.interface"


@pytest.mark.parametrize("module", CONTROLLER_MODULES)
def test_controller_imports_only_the_interface_and_the_robot(module: str) -> None:
    bad = sorted(
        t for t in imports_of(module) if not any(_within(t, a) for a in CONTROLLER_MAY_IMPORT)
    )
    assert not bad, f"{module} imports {bad}"


@pytest.mark.parametrize("module", CONTROLLER_MODULES)
def test_controller_never_reaches_terrain_or_simulators(module: str) -> None:
    bad = sorted(
        m for m in reachable(module)
        if _within(m, "freegait.terrain") or _within(m, "freegait.sim")
    )
    assert not bad, f"importing {module} loads {bad}"


@pytest.mark.parametrize("module", SIM_MODULES)
def test_simulators_never_reach_the_controller(module: str) -> None:
    bad = sorted(m for m in reachable(module) if _within(m, "freegait.controller"))
    assert not bad, f"importing {module} loads {bad}"


def test_interface_depends_on_neither_side() -> None:
    loaded = reachable("freegait.interface")
    assert not [m for m in loaded if _within(m, "freegait.controller")]
    assert not [m for m in loaded if _within(m, "freegait.sim")]


def test_the_validation_toolkit_loads_only_the_errors() -> None:
    assert reachable("freegait.validation") - {"freegait"} == {
        "freegait.validation", "freegait.errors"
    }
