"""The ``ltlcore`` modules import each other without a cycle, and the moved automata modules
stay importable from their old paths (with a DeprecationWarning).

The graph is read from the source with ``ast``: every ``import``/``from ... import`` of an
``ltlcore`` module counts, at module level or inside a function, except those under
``if TYPE_CHECKING:`` (they never run). A name imported from a package counts as an import
of its submodule when there is one (``from .automata import buchi``).
"""

from __future__ import annotations

import ast
import importlib
import warnings
from pathlib import Path

import pytest

import ltlcore

PACKAGE = Path(ltlcore.__file__).resolve().parent
MOVED = ("buchi", "decide", "dfa", "emptiness", "guards", "hoa", "nnf")


def module_names() -> dict[str, Path]:
    """Every module of ``ltlcore`` by dotted name (packages by their ``__init__``)."""
    names = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        names[".".join(["ltlcore", *parts])] = path
    return names


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _runtime_imports(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    """The import statements that can run (those under ``if TYPE_CHECKING:`` skipped)."""
    found: list[ast.Import | ast.ImportFrom] = []
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.append(node)
        stack.extend(ast.iter_child_nodes(node))
    return found


def imports_of(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """The ``ltlcore`` modules that module ``name`` imports."""
    is_package = path.name == "__init__.py"
    here = name.split(".") if is_package else name.split(".")[:-1]
    out: set[str] = set()
    for node in _runtime_imports(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in modules}
            continue
        base = here[:len(here) - node.level + 1] if node.level else []
        target = ".".join(base + (node.module.split(".") if node.module else []))
        for alias in node.names:
            sub = f"{target}.{alias.name}"
            if sub in modules:
                out.add(sub)
            elif target in modules:
                out.add(target)
    out.discard(name)
    return out


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the directed graph as a list of nodes (first repeated last), or None."""
    colour: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(u: str) -> list[str] | None:
        colour[u] = 1
        path.append(u)
        for v in sorted(graph.get(u, ())):
            if colour.get(v) == 1:
                return path[path.index(v):] + [v]
            if v not in colour and (cycle := visit(v)) is not None:
                return cycle
        path.pop()
        colour[u] = 2
        return None

    for node in sorted(graph):
        if node not in colour and (cycle := visit(node)) is not None:
            return cycle
    return None


def test_ltlcore_has_no_import_cycle():
    modules = module_names()
    graph = {name: imports_of(name, path, modules) for name, path in modules.items()}
    assert "ltlcore.automata.buchi" in graph["ltlcore.automata.decide"]  # the walk sees imports
    assert find_cycle(graph) is None, f"import cycle: {' -> '.join(find_cycle(graph) or [])}"


def test_the_cycle_finder_finds_a_planted_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert find_cycle(graph) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_imports_under_type_checking_do_not_count(tmp_path):
    source = tmp_path / "m.py"
    source.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                      "    from .formula import Formula\ndef f():\n    from .parser import parse\n")
    modules = {"ltlcore.m": source, "ltlcore.formula": source, "ltlcore.parser": source}
    assert imports_of("ltlcore.m", source, modules) == {"ltlcore.parser"}


@pytest.mark.parametrize("name", MOVED)
def test_old_module_paths_still_work_with_a_deprecation_warning(name):
    import sys

    sys.modules.pop(f"ltlcore.{name}", None)
    with pytest.warns(DeprecationWarning, match=f"ltlcore.automata.{name}"):
        old = importlib.import_module(f"ltlcore.{name}")
    assert old is importlib.import_module(f"ltlcore.automata.{name}")


def test_public_automata_names_are_importable_from_ltlcore():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        from ltlcore import (  # noqa: F401
            DFA,
            AutomatonTooLarge,
            Buchi,
            equivalent,
            is_satisfiable,
            to_buchi,
            to_dfa,
        )
