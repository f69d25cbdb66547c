"""LTL2Action's nested-tuple formula format, both ways.

LTL2Action writes formulas as tuples such as ``('until', ('not', 'a'), 'b')``: an atom is its
name, the constants are ``'True'`` and ``'False'``, and an operator node is
``(name, operand, ...)`` with the names ``not and or next until eventually always``. Formulas
from that code base load unchanged, without its limits (atoms of any length, ``not`` over any
formula). The other operators get the names ``strong_next release weak_until strong_release
xor implies iff``. ``&``/``|`` are written as right-nested binary tuples, ``('and', a, ('and',
b, c))``, as LTL2Action's samplers build them; reading accepts any nesting and also n-ary
``('and', a, b, c)``. An atom literally named ``True`` or ``False`` is written ``('ap', name)``
(accepted for any name). Lists are accepted wherever tuples are (e.g. formulas read from JSON).
Both directions are iterative, so deeply nested formulas convert without recursion.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .formula import FALSE, OPS, TRUE, Atom, Formula, Op

__all__ = ["from_tuple", "to_tuple", "TUPLE_NAMES"]

Tuple = str | tuple

#: tuple operator name of each operator
TUPLE_NAMES: dict[Op, str] = {op: info.word for op, info in OPS.items() if info.arity > 0}

_UNARY: dict[str, Callable[[Formula], Formula]] = {
    info.word: info.builder for info in OPS.values() if info.arity == 1}
_BINARY: dict[str, Callable[[Formula, Formula], Formula]] = {
    info.word: info.builder for info in OPS.values() if info.arity == 2 and info.assoc != "nary"}
_NARY: dict[str, Callable[..., Formula]] = {
    info.word: info.builder for info in OPS.values() if info.assoc == "nary"}
_CONSTANTS = {"True": TRUE, "False": FALSE}
_ALLOWED = ", ".join(repr(n) for n in ("ap", *_UNARY, *_BINARY, *_NARY))


def _show(node: Any, limit: int = 120) -> str:
    text = repr(node)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _bad(node: Any, why: str) -> ValueError:
    return ValueError(f"malformed formula tuple node {_show(node)}: {why}")


def _leaf(node: str) -> Formula:
    """A string leaf: a constant or an atom."""
    if node in _CONSTANTS:
        return _CONSTANTS[node]
    if not node:
        raise _bad(node, "an atom name must be a non-empty string")
    return Atom(node)


def _operands(node: Any) -> tuple[str, list[Any]]:
    """Validate the shape of an operator node; return its name and operands."""
    if not isinstance(node, (tuple, list)):
        raise _bad(node, f"expected a str (atom, 'True', 'False') or a tuple, "
                         f"got {type(node).__name__}")
    if not node or not isinstance(node[0], str):
        raise _bad(node, f"a tuple must start with an operator name ({_ALLOWED})")
    name, operands = node[0], list(node[1:])
    if name == "ap":
        if len(operands) != 1 or not isinstance(operands[0], str) or not operands[0]:
            raise _bad(node, "'ap' takes exactly one non-empty atom name")
        return name, []
    if name in _UNARY:
        arity_ok, wanted = len(operands) == 1, "1 operand"
    elif name in _BINARY:
        arity_ok, wanted = len(operands) == 2, "2 operands"
    elif name in _NARY:
        arity_ok, wanted = len(operands) >= 2, "2 or more operands"
    else:
        raise _bad(node, f"unknown operator {name!r}; allowed: {_ALLOWED}")
    if not arity_ok:
        raise _bad(node, f"{name!r} takes {wanted}, got {len(operands)}")
    return name, operands


def _build(node: Any, name: str, kids: list[Formula]) -> Formula:
    if name == "ap":
        return Atom(node[1])
    if name in _UNARY:
        return _UNARY[name](kids[0])
    if name in _BINARY:
        return _BINARY[name](kids[0], kids[1])
    return _NARY[name](kids)


def from_tuple(t: Tuple) -> Formula:
    """Formula from LTL2Action's tuple format; ``ValueError`` naming a malformed node."""
    done: dict[int, Formula] = {}
    active: set[int] = set()
    stack: list[tuple[Any, bool]] = [(t, False)]
    while stack:
        node, expanded = stack.pop()
        key = id(node)
        if key in done:
            continue
        if isinstance(node, str):
            done[key] = _leaf(node)
            continue
        name, operands = _operands(node)
        if expanded:
            active.discard(key)
            done[key] = _build(node, name, [done[id(c)] for c in operands])
            continue
        active.add(key)
        stack.append((node, True))
        for child in reversed(operands):
            if id(child) in active:
                raise _bad(node, "the tuple contains itself")
            if id(child) not in done:
                stack.append((child, False))
    return done[id(t)]


def _node_tuple(node: Formula, kids: tuple[Tuple, ...]) -> Tuple:
    """One node of ``to_tuple``, given its operands' tuples."""
    if node.op is Op.AP:
        return ("ap", node.name) if node.name in _CONSTANTS else node.name  # type: ignore
    if node.op is Op.TRUE:
        return "True"
    if node.op is Op.FALSE:
        return "False"
    name = TUPLE_NAMES[node.op]
    if node.op in (Op.AND, Op.OR):
        nested = kids[-1]
        for kid in reversed(kids[:-1]):
            nested = (name, kid, nested)
        return nested
    return (name, *kids)


def to_tuple(f: Formula) -> Tuple:
    """LTL2Action tuple of ``f`` (``&``/``|`` right-nested); ``from_tuple`` inverts it."""
    if not isinstance(f, Formula):
        raise TypeError(f"to_tuple() expects a Formula, got {type(f).__name__}")
    return f.fold(_node_tuple)
