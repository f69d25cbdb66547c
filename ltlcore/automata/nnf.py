"""Negation normal form on infinite words: negations only on atoms, no ``xor``/``->``/``<->``.

The tableau of ``ltlcore.automata.buchi`` expands NNF formulas only. ``X[!]`` becomes ``X`` (they
coincide on infinite words); ``xor`` and ``<->`` are expanded into ``&``/``|``, which can
double the size per nesting level (the automaton cap bounds what that costs later).
"""

from __future__ import annotations

from ..formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Eventually,
    Formula,
    Next,
    Not,
    Op,
    Or,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
)

__all__ = ["nnf"]

# (positive builder, negated builder) for the temporal operators: !(a U b) = !a R !b, ...
_TEMPORAL_BINARY = {
    Op.UNTIL: (Until, Release), Op.RELEASE: (Release, Until),
    Op.WEAK_UNTIL: (WeakUntil, StrongRelease), Op.STRONG_RELEASE: (StrongRelease, WeakUntil),
}


def _and(*xs: Formula) -> Formula:
    """``&`` with the constants folded."""
    if any(x is FALSE for x in xs):
        return FALSE
    return And([x for x in xs if x is not TRUE])


def _or(*xs: Formula) -> Formula:
    """``|`` with the constants folded."""
    if any(x is TRUE for x in xs):
        return TRUE
    return Or([x for x in xs if x is not FALSE])


def nnf(f: Formula) -> Formula:
    """An NNF formula equivalent to ``f`` on infinite words (iterative over the DAG)."""
    done: dict[tuple[int, bool], Formula] = {}
    stack: list[tuple[Formula, bool, bool]] = [(f, True, False)]
    while stack:
        node, positive, ready = stack.pop()
        key = (id(node), positive)
        if key in done:
            continue
        deps = _deps(node, positive)
        if ready or not deps:
            done[key] = _one(node, positive, lambda c, p: done[(id(c), p)])
        else:
            stack.append((node, positive, True))
            stack.extend((c, p, False) for c, p in deps if (id(c), p) not in done)
    return done[(id(f), True)]


def _deps(node: Formula, positive: bool) -> list[tuple[Formula, bool]]:
    """The (subformula, polarity) pairs whose NNF the NNF of ``node`` is built from."""
    op = node.op
    if op is Op.NOT:
        return [(node.children[0], not positive)]
    if op in (Op.XOR, Op.IFF):
        return [(c, p) for c in node.children for p in (True, False)]
    if op is Op.IMPLIES:
        a, b = node.children
        return [(a, not positive), (b, positive)]
    return [(c, positive) for c in node.children]


def _one(node: Formula, positive: bool, get) -> Formula:
    """NNF of ``node`` (``positive``) or of ``!node``, from its operands' NNFs."""
    op = node.op
    kids = node.children
    if op is Op.TRUE or op is Op.FALSE:
        return node if positive else (FALSE if node is TRUE else TRUE)
    if op is Op.AP:
        return node if positive else Not(node)
    if op is Op.NOT:
        return get(kids[0], not positive)
    if op is Op.AND or op is Op.OR:
        parts = [get(c, positive) for c in kids]
        return (_and if (op is Op.AND) == positive else _or)(*parts)
    if op is Op.NEXT or op is Op.STRONG_NEXT:
        x = get(kids[0], positive)
        return x if x.is_constant else Next(x)
    if op is Op.EVENTUALLY or op is Op.ALWAYS:
        x = get(kids[0], positive)
        if x.is_constant:
            return x
        return (Eventually if (op is Op.EVENTUALLY) == positive else Always)(x)
    if op is Op.IMPLIES:
        a, b = get(kids[0], not positive), get(kids[1], positive)
        return _or(a, b) if positive else _and(a, b)
    if op is Op.XOR or op is Op.IFF:
        a, b = kids
        differ = (op is Op.XOR) == positive
        if differ:
            return _or(_and(get(a, True), get(b, False)), _and(get(a, False), get(b, True)))
        return _or(_and(get(a, True), get(b, True)), _and(get(a, False), get(b, False)))
    pos_build, neg_build = _TEMPORAL_BINARY[op]
    return (pos_build if positive else neg_build)(get(kids[0], positive), get(kids[1], positive))
