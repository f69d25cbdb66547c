"""Syntactic classes of the Manna–Pnueli hierarchy: which class a formula's syntax proves.

``classify(f)`` names the lowest class that the syntax proves: ``"safety"``, ``"guarantee"``
(co-safety), ``"obligation"``, ``"recurrence"``, ``"persistence"`` or ``"reactivity"`` (every
LTL formula). The rules are the usual closure properties (in the spirit of Spot's
``is_syntactic_*`` predicates): every class is closed under ``&``, ``|`` and ``X``; negation
swaps safety with guarantee and recurrence with persistence; ``F``/``U``/``M`` build guarantee
(open) properties, ``G``/``R``/``W`` safety (closed) ones. A formula proven both recurrence and
persistence is an obligation (the two classes meet exactly there). The check is syntactic: an
equivalent formula may belong to a lower class than the one reported (``G F true``).

``is_cosafe(f)`` says whether ``f`` is a syntactic guarantee formula: every word satisfying it
has a finite good prefix, so progression along such a word reaches ``true``. For a task that is
not co-safe, progression may never reach ``true`` and a progression reward may never come.
"""

from __future__ import annotations

from .formula import Formula, Op

CLASSES = ("safety", "guarantee", "obligation", "recurrence", "persistence", "reactivity")

_S, _G, _R, _P = 1, 2, 4, 8          # syntactic safety, guarantee, recurrence, persistence
_ALL = _S | _G | _R | _P


def _dual(mask: int) -> int:
    """Classes of ``!f`` from those of ``f``: safety <-> guarantee, recurrence <-> persistence."""
    return ((mask & _S) << 1) | ((mask & _G) >> 1) | ((mask & _R) << 1) | ((mask & _P) >> 1)


def _close(mask: int) -> int:
    """Add the inclusions: safety and guarantee lie in both recurrence and persistence."""
    if mask & (_S | _G):
        mask |= _R | _P
    return mask


def _both(a: int, b: int, cls: int) -> bool:
    return bool(a & b & cls)


def _until(a: int, b: int) -> int:
    """``a U b``: a countable union of finite intersections (open/Σ2 classes are closed under
    it); as ``(a W b) & F b`` it is a recurrence when ``a`` is one and ``b`` a guarantee."""
    mask = (_G if _both(a, b, _G) else 0) | (_P if _both(a, b, _P) else 0)
    if a & _R and b & _G:
        mask |= _R
    return mask


def _weak_until(a: int, b: int) -> int:
    """``a W b``: a countable intersection of finite unions (closed/Π2 classes are closed
    under it); as ``(a U b) | G a`` it is a persistence when ``a`` is safety and ``b`` one."""
    mask = (_S if _both(a, b, _S) else 0) | (_R if _both(a, b, _R) else 0)
    if a & _S and b & _P:
        mask |= _P
    return mask


def _release(a: int, b: int) -> int:
    """``a R b`` is ``b W (a & b)``."""
    return _weak_until(b, a & b)


def _strong_release(a: int, b: int) -> int:
    """``a M b`` is ``b U (a & b)``; as ``(a R b) & F a`` a recurrence when ``a`` is a guarantee
    and ``b`` a recurrence."""
    mask = _until(b, a & b)
    if a & _G and b & _R:
        mask |= _R
    return mask


def _node(f: Formula, kids: list[int]) -> int:
    """The class mask of ``f`` from its children's masks."""
    op = f.op
    if op in (Op.TRUE, Op.FALSE, Op.AP):
        return _ALL
    if op is Op.NOT:
        return _dual(kids[0])
    if op in (Op.NEXT, Op.STRONG_NEXT):
        return kids[0]
    if op is Op.AND or op is Op.OR:
        mask = _ALL
        for k in kids:
            mask &= k
        return mask
    if op is Op.EVENTUALLY:
        return kids[0] & (_G | _P)
    if op is Op.ALWAYS:
        return (kids[0] & (_S | _R)) | (_P if kids[0] & _S else 0)
    a, b = kids
    if op is Op.IMPLIES:
        return _dual(a) & b
    if op in (Op.IFF, Op.XOR):       # (a & b) | (!a & !b): needs a, b and their negations
        return a & b & _dual(a) & _dual(b)
    if op is Op.UNTIL:
        return _until(a, b)
    if op is Op.WEAK_UNTIL:
        return _weak_until(a, b)
    if op is Op.RELEASE:
        return _release(a, b)
    if op is Op.STRONG_RELEASE:
        return _strong_release(a, b)
    raise AssertionError(f"unhandled operator {op!r}")


def _mask(f: Formula) -> int:
    """The class mask of ``f``, computed bottom-up without recursion (deep formulas are fine)."""
    if not isinstance(f, Formula):
        raise TypeError(f"expected a Formula, got {type(f).__name__}: {f!r}")
    done: dict[Formula, int] = {}
    stack: list[tuple[Formula, bool]] = [(f, False)]
    while stack:
        node, expanded = stack.pop()
        if node in done:
            continue
        if expanded or not node.children:
            done[node] = _close(_node(node, [done[k] for k in node.children]))
            continue
        stack.append((node, True))
        stack.extend((k, False) for k in node.children if k not in done)
    return done[f]


def syntactic_classes(f: Formula) -> frozenset[str]:
    """Every class of the hierarchy that the syntax of ``f`` proves (always ``reactivity``)."""
    mask = _mask(f)
    names = {"reactivity"}
    for bit, name in ((_S, "safety"), (_G, "guarantee"), (_R, "recurrence"),
                      (_P, "persistence")):
        if mask & bit:
            names.add(name)
    if mask & _R and mask & _P:
        names.add("obligation")
    return frozenset(names)


def classify(f: Formula) -> str:
    """The lowest class the syntax of ``f`` proves. Formulas in both safety and guarantee
    (``a``, ``X a``, ``true``) are reported as ``"guarantee"``: progression decides them in a
    bounded number of steps, either way."""
    names = syntactic_classes(f)
    for name in ("guarantee", "safety", "obligation", "recurrence", "persistence"):
        if name in names:
            return name
    return "reactivity"


def is_cosafe(f: Formula) -> bool:
    """Whether ``f`` is a syntactic guarantee (co-safe) formula: progression reaches ``true``
    on a finite prefix of every word that satisfies it."""
    return bool(_mask(f) & _G)
