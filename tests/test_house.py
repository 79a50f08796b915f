"""The shape of the package: size limits and one-way imports.

Limits, from the project's design: a module at most 400 lines, a class at most 250, a
function at most 60 lines of code after its docstring; no import cycle between modules.
A module that outgrows them has taken on a second concept: split it, do not raise the limit.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "adaptive_interaction"
LIMITS = {"module": 400, "class": 250, "function": 60}
pytestmark = pytest.mark.skipif(not PACKAGE.is_dir(), reason="needs the source checkout")


def _sources() -> dict[str, ast.Module]:
    return {
        str(path.relative_to(PACKAGE)): ast.parse(path.read_text())
        for path in sorted(PACKAGE.rglob("*.py"))
    }


def _code_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    body = node.body
    has_doc = isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
    start = body[1].lineno if has_doc and len(body) > 1 else body[0].lineno
    assert node.end_lineno is not None
    return node.end_lineno - start + 1


def test_modules_classes_and_functions_stay_within_their_limits():
    over = []
    for name, tree in _sources().items():
        lines = len((PACKAGE / name).read_text().splitlines())
        if lines > LIMITS["module"]:
            over.append(f"module {name}: {lines} lines")
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef):
                assert node.end_lineno is not None
                size = node.end_lineno - node.lineno + 1
                if size > LIMITS["class"]:
                    over.append(f"class {name}:{node.name}: {size} lines")
            elif (
                isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
                and _code_lines(node) > LIMITS["function"]
            ):
                over.append(f"function {name}:{node.name}: {_code_lines(node)} lines")
    assert not over, over


def _module_name(relative: str) -> str:
    parts = ["adaptive_interaction", *Path(relative).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def test_no_import_cycle_between_modules():
    """Imports between modules (``__init__`` re-exports aside) form a DAG."""
    trees = {_module_name(name): (name, tree) for name, tree in _sources().items()}
    graph: dict[str, set[str]] = {module: set() for module in trees}
    for module, (name, tree) in trees.items():
        if name.endswith("__init__.py"):
            continue
        package = module.rsplit(".", 1)[0].split(".")
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = ".".join([*package[: len(package) - node.level + 1], node.module or ""])
                for target in (base.rstrip("."), *(f"{base}.{a.name}" for a in node.names)):
                    if target in trees and not trees[target][0].endswith("__init__.py"):
                        graph[module].add(target)
    state: dict[str, int] = {}

    def visit(module: str, path: list[str]) -> None:
        state[module] = 1
        for target in graph[module]:
            assert state.get(target) != 1, " -> ".join([*path, module, target])
            if target not in state:
                visit(target, [*path, module])
        state[module] = 2

    for module in graph:
        if module not in state:
            visit(module, [])
