"""Hash-consed LTL formulas: one immutable object per distinct formula.

Every constructor interns its result, so structurally equal formulas are the same
object (``is``), equality is identity and hashing is O(1). Per-node data (size,
height, atoms, a run-independent digest) is computed once at construction.
Constructors build exactly what they are given (no simplification) except that
``&`` and ``|`` are n-ary and flattened: ``a & (b & c)`` is ``And(a, b, c)``.

``OPS`` is the one operator table: arity, spellings, precedence, dual and builder of each
operator. The printer, the parser, the graph export and the simplifier derive theirs from it.
This module imports nothing else of ltlcore; ``str(f)`` uses the Spot printer that
``ltlcore.printer`` installs when the package is imported.
"""

from __future__ import annotations

import hashlib
import weakref
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from enum import IntEnum
from typing import Literal, TypeVar

T = TypeVar("T")


class Op(IntEnum):
    """Operators; the value order is part of the canonical sort order."""

    TRUE = 0
    FALSE = 1
    AP = 2
    NOT = 3
    NEXT = 4
    STRONG_NEXT = 5
    EVENTUALLY = 6
    ALWAYS = 7
    AND = 8
    OR = 9
    XOR = 10
    IMPLIES = 11
    IFF = 12
    UNTIL = 13
    RELEASE = 14
    WEAK_UNTIL = 15
    STRONG_RELEASE = 16


CONSTANTS = frozenset({Op.TRUE, Op.FALSE})
UNARY = frozenset({Op.NOT, Op.NEXT, Op.STRONG_NEXT, Op.EVENTUALLY, Op.ALWAYS})
BINARY = frozenset(
    {Op.XOR, Op.IMPLIES, Op.IFF, Op.UNTIL, Op.RELEASE, Op.WEAK_UNTIL, Op.STRONG_RELEASE}
)
NARY = frozenset({Op.AND, Op.OR})
TEMPORAL = frozenset(
    {Op.NEXT, Op.STRONG_NEXT, Op.EVENTUALLY, Op.ALWAYS,
     Op.UNTIL, Op.RELEASE, Op.WEAK_UNTIL, Op.STRONG_RELEASE}
)

_EMPTY: frozenset[str] = frozenset()
_EAGER_ATOMS_HEIGHT = 64


def _name_digest(name: str) -> int:
    return int.from_bytes(hashlib.blake2b(name.encode("utf-8"), digest_size=8).digest(), "big")


class Formula:
    """An interned LTL formula node. Build with the constructors, never directly."""

    __slots__ = ("op", "children", "name", "size", "height", "_atoms", "digest", "__weakref__")

    op: Op
    children: tuple[Formula, ...]
    name: str | None
    size: int
    height: int
    _atoms: frozenset[str] | None
    digest: int

    def __init__(self, *_args: object) -> None:
        raise TypeError("build formulas with ltlcore constructors (Atom, And, ...) or parse()")

    # identity is equality: the default __eq__ is kept on purpose
    def __hash__(self) -> int:
        return self.digest

    def __reduce__(self):  # pickling re-interns on load
        return (_rebuild, (int(self.op), self.name, self.children))

    def __copy__(self) -> Formula:
        return self

    def __deepcopy__(self, memo: dict) -> Formula:
        return self

    # --- convenience operators -------------------------------------------------
    def __and__(self, other: Formula) -> Formula:
        return And(self, other)

    def __or__(self, other: Formula) -> Formula:
        return Or(self, other)

    def __invert__(self) -> Formula:
        return Not(self)

    def __xor__(self, other: Formula) -> Formula:
        return Xor(self, other)

    def __rshift__(self, other: Formula) -> Formula:
        return Implies(self, other)

    # --- queries -------------------------------------------------------------
    @property
    def atoms(self) -> frozenset[str]:
        """The atomic propositions occurring in the formula (computed once, on first use).

        Lazy so that long chains over distinct atoms cost linear, not quadratic, memory.
        """
        atoms = self._atoms
        if atoms is None:
            atoms = self._atoms = _collect_atoms(self)
        return atoms

    @property
    def atoms_known(self) -> bool:
        """Whether ``atoms`` is already computed (always below height 64; see ``atoms``)."""
        return self._atoms is not None

    @property
    def is_constant(self) -> bool:
        return self.op in CONSTANTS

    @property
    def is_atom(self) -> bool:
        return self.op is Op.AP

    @property
    def is_temporal(self) -> bool:
        return self.op in TEMPORAL

    def sort_key(self) -> tuple[int, int, str, int]:
        """Run-independent total order used to sort the operands of ``&`` and ``|``."""
        return (self.size, int(self.op), self.name or "", self.digest)

    def subformulas(self) -> Iterator[Formula]:
        """Each distinct subformula once, children before parents (iterative)."""
        seen: set[int] = set()
        stack: list[tuple[Formula, bool]] = [(self, False)]
        while stack:
            node, expanded = stack.pop()
            if id(node) in seen:
                continue
            if expanded or not node.children:
                seen.add(id(node))
                yield node
            else:
                stack.append((node, True))
                for child in reversed(node.children):
                    if id(child) not in seen:
                        stack.append((child, False))

    def fold(self, fn: Callable[[Formula, tuple[T, ...]], T]) -> T:
        """Bottom-up fold over the DAG without recursion: ``fn(node, child_results)``.

        Each distinct subformula is visited once, so shared subterms cost nothing extra.
        """
        results: dict[int, T] = {}
        for node in self.subformulas():
            results[id(node)] = fn(node, tuple(results[id(c)] for c in node.children))
        return results[id(self)]

    def substitute(self, mapping: Mapping[Formula, Formula]) -> Formula:
        """Replace subformulas (e.g. atoms) by formulas, simultaneously."""
        return self.fold(lambda node, kids: mapping.get(node) or rebuild(node, kids))

    @property
    def temporal_depth(self) -> int:
        """Nesting depth of temporal operators."""
        return self.fold(lambda n, k: max(k, default=0) + (1 if n.op in TEMPORAL else 0))

    def __str__(self) -> str:
        """Spot syntax (``ltlcore.printer.to_spot``); ``parse(str(f)) is f``."""
        if _spot_printer is None:
            raise RuntimeError("import ltlcore (it installs the Spot printer) to print formulas")
        return _spot_printer(self)

    def __repr__(self) -> str:
        return f"parse({str(self)!r})"


_spot_printer: Callable[[Formula], str] | None = None


def install_spot_printer(printer: Callable[[Formula], str]) -> None:
    """Set the function behind ``str(formula)``; ``ltlcore.printer`` calls it on import.

    Printing lives in printer.py so that this module depends on nothing else of ltlcore.
    """
    global _spot_printer
    _spot_printer = printer


_table: weakref.WeakValueDictionary[tuple, Formula] = weakref.WeakValueDictionary()


def _make(op: Op, name: str | None, children: tuple[Formula, ...]) -> Formula:
    key = (op, name, children)
    node = _table.get(key)
    if node is not None:
        return node
    node = object.__new__(Formula)
    node.op = op
    node.name = name
    node.children = children
    if name is not None:  # an atom: the only node with a name
        node.size, node.height, node._atoms = 1, 1, frozenset((name,))
        node.digest = _name_digest(name)
    elif not children:
        node.size, node.height, node._atoms = 1, 1, _EMPTY
        node.digest = hash((int(op), 0x5EED))
    else:
        node.size = 1 + sum(c.size for c in children)
        node.height = 1 + max(c.height for c in children)
        # eager below a height bound; deeper nodes compute theirs on first use (see atoms)
        node._atoms = _union_atoms(children) if node.height <= _EAGER_ATOMS_HEIGHT else None
        node.digest = hash((int(op), *(c.digest for c in children)))
    _table[key] = node
    return node


def _collect_atoms(f: Formula) -> frozenset[str]:
    """Atoms of ``f`` by an iterative walk that stops at subformulas whose atoms are known."""
    names: set[str] = set()
    seen: set[int] = set()
    stack = [f]
    while stack:
        node = stack.pop()
        known = node._atoms
        if known is not None:
            names.update(known)
        elif id(node) not in seen:
            seen.add(id(node))
            stack.extend(node.children)
    return frozenset(names)


def _union_atoms(children: tuple[Formula, ...]) -> frozenset[str]:
    """Union of the children's atoms, sharing a child's set when it already covers all."""
    widest = max(children, key=lambda c: len(c.atoms)).atoms
    if all(c.atoms <= widest for c in children):
        return widest
    merged: set[str] = set()
    for c in children:
        merged.update(c.atoms)
    return frozenset(merged)


def _rebuild(op: int, name: str | None, children: tuple[Formula, ...]) -> Formula:
    return rebuild_op(Op(op), name, children)


TRUE: Formula = _make(Op.TRUE, None, ())
FALSE: Formula = _make(Op.FALSE, None, ())


def _check(f: object) -> Formula:
    if not isinstance(f, Formula):
        raise TypeError(f"expected a Formula, got {type(f).__name__}: {f!r}")
    return f


def Atom(name: str) -> Formula:
    """Atomic proposition ``name`` (any non-empty string)."""
    if not isinstance(name, str):
        raise TypeError(f"atom name must be a str, got {type(name).__name__}: {name!r}")
    if not name:
        raise ValueError("atom name must be non-empty")
    return _make(Op.AP, name, ())


def _unary(op: Op) -> Callable[[Formula], Formula]:
    def build(f: Formula) -> Formula:
        return _make(op, None, (_check(f),))

    return build


def _binary(op: Op) -> Callable[[Formula, Formula], Formula]:
    def build(left: Formula, right: Formula) -> Formula:
        return _make(op, None, (_check(left), _check(right)))

    return build


def _nary(op: Op, unit: Formula) -> Callable[..., Formula]:
    def build(*operands: Formula | Iterable[Formula]) -> Formula:
        items: tuple[Formula, ...] = operands  # type: ignore[assignment]
        if len(operands) == 1 and not isinstance(operands[0], Formula):
            items = tuple(operands[0])
        flat: list[Formula] = []
        for f in items:
            if _check(f).op is op:
                flat.extend(f.children)
            else:
                flat.append(f)
        if not flat:
            return unit
        if len(flat) == 1:
            return flat[0]
        return _make(op, None, tuple(flat))

    return build


Not = _unary(Op.NOT)
Next = _unary(Op.NEXT)
StrongNext = _unary(Op.STRONG_NEXT)
Eventually = _unary(Op.EVENTUALLY)
Always = _unary(Op.ALWAYS)
Xor = _binary(Op.XOR)
Implies = _binary(Op.IMPLIES)
Iff = _binary(Op.IFF)
Until = _binary(Op.UNTIL)
Release = _binary(Op.RELEASE)
WeakUntil = _binary(Op.WEAK_UNTIL)
StrongRelease = _binary(Op.STRONG_RELEASE)
And = _nary(Op.AND, TRUE)
Or = _nary(Op.OR, FALSE)

F, G, X, U, R, W, M = Eventually, Always, Next, Until, Release, WeakUntil, StrongRelease


# --- the operator table ----------------------------------------------------------------------
# binding strength, loosest first; equal to the grammar's levels (grammars/ltl.lark)
PREC_IMPLIES, PREC_OR, PREC_XOR, PREC_AND, PREC_TEMPORAL, PREC_UNARY, PREC_ATOMIC = range(1, 8)

Assoc = Literal["none", "nary", "left", "right"]


@dataclass(frozen=True)
class OpInfo:
    """One operator's syntax and algebra, as every printer, parser and rewriter reads it."""

    word: str
    """Lower-case name: LTL2Action's tuple format and the encoders' token (``"until"``)."""
    arity: int
    """Number of operands: 0 (constants, atoms), 1, 2; n-ary ``&``/``|`` say 2."""
    spot: str
    """Spot spelling (``"U"``, ``"X[!]"``, ``"1"``); empty for atoms."""
    unicode: str
    """Unicode spelling (``"𝖴"``, ``"⊤"``), which the parser also reads."""
    latex: str
    """LaTeX math-mode spelling (``r"\\Box"``)."""
    precedence: int
    """Binding strength: ``PREC_IMPLIES`` (loosest) to ``PREC_ATOMIC``."""
    assoc: Assoc
    """How a chain of the operator groups: n-ary, left- or right-associative."""
    dual: Op | None
    """The operator that negation turns it into (``!(a U b) = !a R !b``), if one exists."""
    builder: Callable[..., Formula]
    """The constructor: operands in, interned node out (``Atom`` takes the name)."""

    @property
    def terminal(self) -> str:
        """The grammar terminal of the operator, e.g. ``_UNTIL``."""
        return "_" + self.word.upper()


def _constant(value: Formula) -> Callable[[], Formula]:
    return lambda: value


OPS: dict[Op, OpInfo] = {
    Op.TRUE: OpInfo("true", 0, "1", "⊤", r"\top", PREC_ATOMIC, "none", Op.FALSE,
                    _constant(TRUE)),
    Op.FALSE: OpInfo("false", 0, "0", "⊥", r"\bot", PREC_ATOMIC, "none", Op.TRUE,
                     _constant(FALSE)),
    Op.AP: OpInfo("ap", 0, "", "", "", PREC_ATOMIC, "none", None, Atom),
    Op.NOT: OpInfo("not", 1, "!", "¬", r"\lnot", PREC_UNARY, "none", None, Not),
    Op.NEXT: OpInfo("next", 1, "X", "◯", r"\bigcirc", PREC_UNARY, "none", Op.NEXT, Next),
    Op.STRONG_NEXT: OpInfo("strong_next", 1, "X[!]", "Ⓧ", r"\bigcirc^{!}", PREC_UNARY, "none",
                           Op.NEXT, StrongNext),
    Op.EVENTUALLY: OpInfo("eventually", 1, "F", "◇", r"\Diamond", PREC_UNARY, "none",
                          Op.ALWAYS, Eventually),
    Op.ALWAYS: OpInfo("always", 1, "G", "□", r"\Box", PREC_UNARY, "none", Op.EVENTUALLY,
                      Always),
    Op.AND: OpInfo("and", 2, "&", "∧", r"\land", PREC_AND, "nary", Op.OR, And),
    Op.OR: OpInfo("or", 2, "|", "∨", r"\lor", PREC_OR, "nary", Op.AND, Or),
    Op.XOR: OpInfo("xor", 2, "xor", "⊕", r"\oplus", PREC_XOR, "left", Op.IFF, Xor),
    Op.IMPLIES: OpInfo("implies", 2, "->", "→", r"\rightarrow", PREC_IMPLIES, "right", None,
                       Implies),
    Op.IFF: OpInfo("iff", 2, "<->", "↔", r"\leftrightarrow", PREC_IMPLIES, "right", Op.XOR,
                   Iff),
    Op.UNTIL: OpInfo("until", 2, "U", "𝖴", r"\mathbin{\mathsf{U}}", PREC_TEMPORAL, "right",
                     Op.RELEASE, Until),
    Op.RELEASE: OpInfo("release", 2, "R", "𝖱", r"\mathbin{\mathsf{R}}", PREC_TEMPORAL, "right",
                       Op.UNTIL, Release),
    Op.WEAK_UNTIL: OpInfo("weak_until", 2, "W", "𝖶", r"\mathbin{\mathsf{W}}", PREC_TEMPORAL,
                          "right", Op.STRONG_RELEASE, WeakUntil),
    Op.STRONG_RELEASE: OpInfo("strong_release", 2, "M", "𝖬", r"\mathbin{\mathsf{M}}",
                              PREC_TEMPORAL, "right", Op.WEAK_UNTIL, StrongRelease),
}
"""Every operator's ``OpInfo``; the one place an operator's syntax and dual are written.

A dual satisfies ``!op(a, ...) = dual(!a, ...)``. The dual of ``X`` is ``X`` on infinite words
and ``X[!]`` on finite traces; the table holds the infinite-word one.
"""


def rebuild_op(op: Op, name: str | None, children: tuple[Formula, ...]) -> Formula:
    """Build a node of operator ``op`` over ``children`` (flattening ``&``/``|``)."""
    if op is Op.AP:
        return Atom(name)  # type: ignore[arg-type]
    return OPS[op].builder(*children)


NESTINGS = ("left", "right")


def binary_children(node: Formula, nesting: str = "left") -> tuple[Formula, ...]:
    """The node's children in the binarised syntax tree: an n-ary ``&``/``|`` nested to the left
    (``(c1 & ... & cn-1) & cn``, how Spot's prefix output ``& & a b c`` reads back) or to the
    right (``c1 & (c2 & ... & cn)``); other nodes' children as they are. The n-1 operands form
    an interned formula, so they are shared like any other subformula."""
    kids = node.children
    if node.op in NARY and len(kids) > 2:
        if nesting == "left":
            return (rebuild_op(node.op, None, kids[:-1]), kids[-1])
        return (kids[0], rebuild_op(node.op, None, kids[1:]))
    return kids


def rebuild(node: Formula, children: tuple[Formula, ...]) -> Formula:
    """``node``'s operator over new children; returns ``node`` itself if unchanged."""
    if children == node.children:
        return node
    return rebuild_op(node.op, node.name, children)


def interned_count() -> int:
    """Number of live formula nodes (for memory diagnostics)."""
    return len(_table)
