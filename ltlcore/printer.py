"""Printers: Spot syntax (re-parses to the same formula, minimal parentheses), Unicode, LaTeX.

All three share one iterative renderer driven by an explicit stack, so formulas nested tens of
thousands of levels deep print without recursion and in linear time. Symbols, precedence and
associativity come from ``formula.OPS``, whose levels are the grammar's (grammars/ltl.lark).
Importing this module installs ``to_spot`` as ``str(formula)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .formula import OPS, PREC_AND, PREC_OR, PREC_UNARY, Formula, Op, install_spot_printer
from .lexer import is_plain_name

__all__ = ["to_spot", "to_unicode", "to_latex", "quote_atom"]

_LEVEL = {op: info.precedence for op, info in OPS.items()}
_RIGHT_ASSOC = frozenset(info.precedence for info in OPS.values() if info.assoc == "right")
_UNARY_OPS = [op for op, info in OPS.items() if info.arity == 1]
_BINARY_OPS = [op for op, info in OPS.items() if info.arity == 2]


def _level(f: Formula) -> int:
    return _LEVEL[f.op]


def _needs_parens(parent: Formula, child: Formula, index: int) -> bool:
    """Whether ``child`` (operand ``index`` of ``parent``) must be parenthesised to re-parse."""
    outer, inner = _level(parent), _level(child)
    if outer == PREC_UNARY:
        return inner < PREC_UNARY
    if outer in (PREC_AND, PREC_OR):  # n-ary: an equal level can only be the other n-ary operator
        return inner <= outer
    left = index == 0
    if outer in _RIGHT_ASSOC:
        return inner <= outer if left else inner < outer
    return inner < outer if left else inner <= outer  # xor: left-associative


def quote_atom(name: str) -> str:
    """An atom in Spot syntax: bare when it lexes back as itself, else double-quoted."""
    if is_plain_name(name):
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


@dataclass(frozen=True)
class _Style:
    """The symbols of one output syntax."""

    unary: dict[Op, str]
    binary: dict[Op, str]  # including surrounding spaces
    true: str
    false: str
    atom: Callable[[str], str]
    gap: Callable[[Op, Formula, bool], str]  # text between a unary operator and its operand

    @classmethod
    def from_table(cls, spelling: Callable[[Op], str], atom: Callable[[str], str],
                   gap: Callable[[Op, Formula, bool], str]) -> _Style:
        """The style that writes each operator as ``spelling(op)`` (binary ones spaced)."""
        return cls(unary={op: spelling(op) for op in _UNARY_OPS},
                   binary={op: f" {spelling(op)} " for op in _BINARY_OPS},
                   true=spelling(Op.TRUE), false=spelling(Op.FALSE), atom=atom, gap=gap)


def _render(f: Formula, style: _Style) -> str:
    """Render ``f`` in ``style`` with minimal parentheses, iteratively."""
    out: list[str] = []
    stack: list[object] = [(f, False)]
    push, pop, emit = stack.append, stack.pop, out.append
    while stack:
        item = pop()
        if isinstance(item, str):
            emit(item)
            continue
        node: Formula
        paren: bool
        node, paren = item  # type: ignore[misc]
        if paren:
            emit("(")
            push(")")
        op = node.op
        if op is Op.AP:
            emit(style.atom(node.name))  # type: ignore[arg-type]  # atoms have names
        elif op is Op.TRUE:
            emit(style.true)
        elif op is Op.FALSE:
            emit(style.false)
        elif len(node.children) == 1:
            child = node.children[0]
            inner = _needs_parens(node, child, 0)
            emit(style.unary[op] + style.gap(op, child, inner))
            push((child, inner))
        else:
            sep = style.binary[op]
            kids = node.children
            for i in range(len(kids) - 1, -1, -1):
                push((kids[i], _needs_parens(node, kids[i], i)))
                if i:
                    push(sep)
    return "".join(out)


def _spot_gap(op: Op, child: Formula, parenthesised: bool) -> str:
    # `F a` keeps letter operators apart from atoms and constants (`F1` would be an atom);
    # `GF a`, `F!a`, `F(a U b)`, `!a` need no space.
    if op is Op.NOT or parenthesised or _level(child) == PREC_UNARY:
        return ""
    return " "


_SPOT = _Style.from_table(lambda op: OPS[op].spot, quote_atom, _spot_gap)
_UNICODE = _Style.from_table(lambda op: OPS[op].unicode, quote_atom,
                             lambda op, child, paren: "")

_LATEX_ESCAPES = {
    "\\": r"\backslash{}", "{": r"\{", "}": r"\}", "_": r"\_", "#": r"\#", "$": r"\$",
    "%": r"\%", "&": r"\&", "^": r"\hat{}", "~": r"\sim{}", " ": r"\ ",
}


def _latex_atom(name: str) -> str:
    """An atom in math mode: single letters as is, longer names in ``\\mathit{}``, escaped."""
    if len(name) == 1 and name.isascii() and name.isalpha():
        return name
    return r"\mathit{" + "".join(_LATEX_ESCAPES.get(c, c) for c in name) + "}"


_LATEX = _Style.from_table(lambda op: OPS[op].latex, _latex_atom,
                           lambda op, child, paren: "" if paren else " ")


def to_spot(f: Formula) -> str:
    """Spot syntax, e.g. ``G(a -> F b)``; ``parse(to_spot(f)) is f`` for every formula."""
    return _render(f, _SPOT)


def to_unicode(f: Formula) -> str:
    """Unicode rendering, e.g. ``□(a → ◇b)``; ``parse`` reads it back to the same formula."""
    return _render(f, _UNICODE)


def to_latex(f: Formula) -> str:
    """LaTeX math-mode rendering, e.g. ``\\Box (a \\rightarrow \\Diamond b)``."""
    return _render(f, _LATEX)


install_spot_printer(to_spot)
