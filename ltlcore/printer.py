"""Printers: Spot syntax (re-parses to the same formula, minimal parentheses), Unicode, LaTeX.

All three share one iterative renderer driven by an explicit stack, so formulas nested tens of
thousands of levels deep print without recursion and in linear time. The precedence table
mirrors the grammar (grammars/ltl.lark) exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .formula import Formula, Op
from .parser import is_plain_name

__all__ = ["to_spot", "to_unicode", "to_latex", "quote_atom"]

# binding strength, loosest first; equal to the grammar's levels
_ATOMIC, _UNARY, _TEMPORAL, _AND, _XOR, _OR, _IMPLIES = 7, 6, 5, 4, 3, 2, 1
_LEVEL = {
    Op.IMPLIES: _IMPLIES, Op.IFF: _IMPLIES, Op.OR: _OR, Op.XOR: _XOR, Op.AND: _AND,
    Op.UNTIL: _TEMPORAL, Op.RELEASE: _TEMPORAL, Op.WEAK_UNTIL: _TEMPORAL,
    Op.STRONG_RELEASE: _TEMPORAL,
    Op.NOT: _UNARY, Op.NEXT: _UNARY, Op.STRONG_NEXT: _UNARY, Op.EVENTUALLY: _UNARY,
    Op.ALWAYS: _UNARY,
}
_RIGHT_ASSOC = frozenset({_IMPLIES, _TEMPORAL})


def _level(f: Formula) -> int:
    return _LEVEL.get(f.op, _ATOMIC)


def _needs_parens(parent: Formula, child: Formula, index: int) -> bool:
    """Whether ``child`` (operand ``index`` of ``parent``) must be parenthesised to re-parse."""
    outer, inner = _level(parent), _level(child)
    if outer == _UNARY:
        return inner < _UNARY
    if outer in (_AND, _OR):  # n-ary: an equal level can only be the other n-ary operator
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
        node, paren = item  # type: ignore[misc]
        if paren:
            emit("(")
            push(")")
        op = node.op
        if op is Op.AP:
            emit(style.atom(node.name))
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
    if op is Op.NOT or parenthesised or _level(child) == _UNARY:
        return ""
    return " "


_SPOT = _Style(
    unary={Op.NOT: "!", Op.NEXT: "X", Op.STRONG_NEXT: "X[!]", Op.EVENTUALLY: "F",
           Op.ALWAYS: "G"},
    binary={Op.AND: " & ", Op.OR: " | ", Op.XOR: " xor ", Op.IMPLIES: " -> ",
            Op.IFF: " <-> ", Op.UNTIL: " U ", Op.RELEASE: " R ", Op.WEAK_UNTIL: " W ",
            Op.STRONG_RELEASE: " M "},
    true="1", false="0", atom=quote_atom, gap=_spot_gap,
)

_UNICODE = _Style(
    unary={Op.NOT: "¬", Op.NEXT: "◯", Op.STRONG_NEXT: "Ⓧ", Op.EVENTUALLY: "◇",
           Op.ALWAYS: "□"},
    binary={Op.AND: " ∧ ", Op.OR: " ∨ ", Op.XOR: " ⊕ ", Op.IMPLIES: " → ", Op.IFF: " ↔ ",
            Op.UNTIL: " 𝖴 ", Op.RELEASE: " 𝖱 ", Op.WEAK_UNTIL: " 𝖶 ",
            Op.STRONG_RELEASE: " 𝖬 "},
    true="⊤", false="⊥", atom=quote_atom, gap=lambda op, child, paren: "",
)

_LATEX_ESCAPES = {
    "\\": r"\backslash{}", "{": r"\{", "}": r"\}", "_": r"\_", "#": r"\#", "$": r"\$",
    "%": r"\%", "&": r"\&", "^": r"\hat{}", "~": r"\sim{}", " ": r"\ ",
}


def _latex_atom(name: str) -> str:
    """An atom in math mode: single letters as is, longer names in ``\\mathit{}``, escaped."""
    if len(name) == 1 and name.isascii() and name.isalpha():
        return name
    return r"\mathit{" + "".join(_LATEX_ESCAPES.get(c, c) for c in name) + "}"


_LATEX = _Style(
    unary={Op.NOT: r"\lnot", Op.NEXT: r"\bigcirc", Op.STRONG_NEXT: r"\bigcirc^{!}",
           Op.EVENTUALLY: r"\Diamond", Op.ALWAYS: r"\Box"},
    binary={Op.AND: r" \land ", Op.OR: r" \lor ", Op.XOR: r" \oplus ",
            Op.IMPLIES: r" \rightarrow ", Op.IFF: r" \leftrightarrow ",
            Op.UNTIL: r" \mathbin{\mathsf{U}} ", Op.RELEASE: r" \mathbin{\mathsf{R}} ",
            Op.WEAK_UNTIL: r" \mathbin{\mathsf{W}} ",
            Op.STRONG_RELEASE: r" \mathbin{\mathsf{M}} "},
    true=r"\top", false=r"\bot", atom=_latex_atom,
    gap=lambda op, child, paren: "" if paren else " ",
)


def to_spot(f: Formula) -> str:
    """Spot syntax, e.g. ``G(a -> F b)``; ``parse(to_spot(f)) is f`` for every formula."""
    return _render(f, _SPOT)


def to_unicode(f: Formula) -> str:
    """Unicode rendering, e.g. ``□(a → ◇b)``; ``parse`` reads it back to the same formula."""
    return _render(f, _UNICODE)


def to_latex(f: Formula) -> str:
    """LaTeX math-mode rendering, e.g. ``\\Box (a \\rightarrow \\Diamond b)``."""
    return _render(f, _LATEX)
