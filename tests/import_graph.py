"""A package's import graph read with ``ast`` (no module is imported), and its cycles.

The rule: an edge A -> B for every ``import`` or ``from ... import`` statement in A that names B,
wherever it stands (module level or inside a function: a lazy import hides a cycle from the
interpreter, not from the design); statements under ``if TYPE_CHECKING:`` are left out, since
they exist only for annotations. ``from P import x`` is an edge to ``P.x`` when that is a module
of the package, else to ``P``. Importing ``P.x`` also runs ``P/__init__.py``, but that is the
order of execution, not a dependency the code chose, so no edge to the parent is added for it.
Only edges between modules of the package itself are kept.
"""

from __future__ import annotations

import ast
import importlib.util
from collections.abc import Iterator
from pathlib import Path


def package_modules(package: str) -> dict[str, Path]:
    """Every module of ``package`` (found on sys.path, not imported) by dotted name."""
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise ValueError(f"{package!r} is not a package")
    root = Path(next(iter(spec.submodule_search_locations)))
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join((package, *parts))] = path
    return modules


def _is_type_checking(test: ast.expr) -> bool:
    """Whether an ``if`` test is ``TYPE_CHECKING`` or ``typing.TYPE_CHECKING``."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """The import statements of a module, those under ``if TYPE_CHECKING:`` skipped."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
            continue
        children = list(ast.iter_child_nodes(node))
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            children = node.orelse
        stack.extend(children)


def _base(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """The absolute module a ``from`` statement imports from."""
    if not node.level:
        return node.module or ""
    parts = module.split(".")
    anchor = parts if is_package else parts[:-1]
    anchor = anchor[: len(anchor) - node.level + 1]
    return ".".join([*anchor, *([node.module] if node.module else [])])


def import_graph(package: str) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports, under the rule above."""
    modules = package_modules(package)
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        targets: set[str] = set()
        for node in _imports(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets.update(alias.name for alias in node.names)
                continue
            base = _base(name, path.name == "__init__.py", node)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                targets.add(sub if sub in modules else base)
        graph[name] = {t for t in targets if t in modules and t != name}
    return graph


def reachable(graph: dict[str, set[str]], start: str) -> set[str]:
    """Every module that ``start`` imports, directly or through others."""
    seen: set[str] = set()
    todo = list(graph.get(start, ()))
    while todo:
        module = todo.pop()
        if module not in seen:
            seen.add(module)
            todo.extend(graph.get(module, ()))
    return seen


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import cycles: groups of modules that each import every other (through others),
    each group sorted."""
    reach = {module: reachable(graph, module) for module in graph}
    groups = {tuple(sorted({m, *(n for n in reach[m] if m in reach[n])}))
              for m in graph if m in reach[m]}
    return sorted(list(group) for group in groups)
