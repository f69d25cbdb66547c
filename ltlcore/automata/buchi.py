"""LTL to transition-based generalised Büchi automata by a tableau over NNF obligations.

The construction follows Couvreur's (FM'99) idea: a state is a set of NNF formulas (their
conjunction) and its outgoing edges are the terms of its one-step expansion
``state ≡ ⋁ (cube ∧ X next)``. Each eventuality ``a U b``, ``F b``, ``a M b`` of the formula
owns one acceptance set; an edge is in that set unless it *postpones* the eventuality (it
took the ``a & X(a U b)`` branch). A run from a state accepts exactly the words satisfying the
state's conjunction, so the automaton of ``f`` accepts exactly the models of ``f``.
``degeneralize()`` gives a state-based Büchi automaton with one acceptance set.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from ..formula import FALSE, TRUE, Formula, Op
from ..semantics import Lasso
from ..simplifier import simplify
from .emptiness import accepting_lasso
from .errors import AutomatonTooLarge, abbreviate
from .guards import Cube, cube_holds, letter_of, mask_of
from .hoa import buchi_to_hoa
from .nnf import nnf

__all__ = ["AutomatonTooLarge", "Buchi", "to_buchi", "MAX_STATES"]

MAX_STATES = 20_000  # default cap on tableau states
MAX_TERMS = 200_000  # default cap on expansion terms kept per automaton
_PRUNE_LIMIT = 64  # subsumption pruning is quadratic: only on term lists this short

# a term: (positive atoms, negative atoms, next obligations, postponed eventualities)
Term = tuple[int, int, frozenset, int]
_NONE: frozenset = frozenset()


@dataclass
class Buchi:
    """A transition-based generalised Büchi automaton over the letters ``2^atoms``.

    ``edges[q]`` lists ``(target, marks, cube)``: bit ``i`` of ``marks`` puts the edge in
    acceptance set ``i`` (the set of eventuality ``acceptance[i]``). With ``state_based``
    (after :meth:`degeneralize`), a state's outgoing edges all carry its one mark.
    """

    formula: Formula
    atoms: tuple[str, ...]
    labels: list[object]
    initial: int
    edges: list[list[tuple[int, int, Cube]]]
    acceptance: tuple[object, ...]
    state_based: bool = False
    _index: dict[str, int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self._index = {a: i for i, a in enumerate(self.atoms)}

    @property
    def states(self) -> tuple[int, ...]:
        return tuple(range(len(self.labels)))

    @property
    def all_marks(self) -> int:
        return (1 << len(self.acceptance)) - 1

    def accepting_states(self) -> frozenset[int]:
        """For a state-based automaton, the accepting states (empty otherwise)."""
        if not self.state_based:
            return frozenset()
        return frozenset(q for q, out in enumerate(self.edges) if out and out[0][1])

    def accepting_word(self) -> tuple[list[frozenset[str]], list[frozenset[str]]] | None:
        """An accepted lasso ``(prefix, loop)`` (atoms not in a cube are false), or None."""
        found = accepting_lasso(self.edges, self.initial, self.all_marks)
        if found is None:
            return None
        prefix, loop = found
        return ([letter_of(c[0], self.atoms) for c in prefix],
                [letter_of(c[0], self.atoms) for c in loop])

    def is_empty(self) -> bool:
        return accepting_lasso(self.edges, self.initial, self.all_marks) is None

    def accepts(self, prefix: Iterable = (), loop: Iterable | None = None) -> bool:
        """Whether the lasso ``prefix · loop^ω`` has an accepting run (product + SCCs)."""
        word = prefix if isinstance(prefix, Lasso) else Lasso(prefix, loop or ())
        letters = [mask_of(x, self._index) for x in word.prefix + word.loop]
        n, start = len(letters), len(word.prefix)
        ids: dict[tuple[int, int], int] = {(self.initial, 0): 0}
        order = [(self.initial, 0)]
        succ: list[list[tuple[int, int, None]]] = []
        for q, i in order:  # grows while iterating: a breadth-first build of the product
            j = i + 1 if i + 1 < n else start
            out = []
            for target, marks, cube in self.edges[q]:
                if cube_holds(cube, letters[i]):
                    node = (target, j)
                    if node not in ids:
                        ids[node] = len(order)
                        order.append(node)
                    out.append((ids[node], marks, None))
            succ.append(out)
        return accepting_lasso(succ, 0, self.all_marks) is not None

    def degeneralize(self) -> Buchi:
        """An equivalent state-based Büchi automaton (one set; a level counter per state)."""
        m = len(self.acceptance)
        ids = {(self.initial, 0): 0}
        order = [(self.initial, 0)]
        edges: list[list[tuple[int, int, Cube]]] = []
        for q, level in order:
            start = 0 if level == m else level
            mark = 1 if level == m else 0
            out = []
            for target, marks, cube in self.edges[q]:
                j = start
                while j < m and marks >> j & 1:
                    j += 1
                node = (target, j)
                if node not in ids:
                    ids[node] = len(order)
                    order.append(node)
                out.append((ids[node], mark, cube))
            edges.append(out)
        labels: list[object] = [(self.labels[q], level) for q, level in order]
        return Buchi(self.formula, self.atoms, labels, 0, edges, ("accepting",), True)

    def to_hoa(self, name: str | None = None) -> str:
        """The automaton in the HOA format (see ``ltlcore.automata.hoa``)."""
        return buchi_to_hoa(self, name)


class _Tableau:
    """Expansion of NNF formulas into terms, memoized per formula."""

    def __init__(self, atoms: Sequence[str], eventualities: dict[Formula, int]) -> None:
        self.index = {a: i for i, a in enumerate(atoms)}
        self.ev = eventualities
        self.memo: dict[Formula, list[Term]] = {}

    def expand(self, f: Formula) -> list[Term]:
        hit = self.memo.get(f)
        if hit is None:
            hit = self.memo[f] = _prune(self._expand(f))
        return hit

    def _expand(self, f: Formula) -> list[Term]:
        op = f.op
        if op is Op.TRUE:
            return [(0, 0, _NONE, 0)]
        if op is Op.FALSE:
            return []
        if op is Op.AP:
            assert f.name is not None  # atoms are the nodes with a name
            return [(1 << self.index[f.name], 0, _NONE, 0)]
        if op is Op.NOT:  # NNF: the operand is an atom
            name = f.children[0].name
            assert name is not None
            return [(0, 1 << self.index[name], _NONE, 0)]
        if op is Op.AND:
            terms = self.expand(f.children[0])
            for c in f.children[1:]:
                terms = _product(terms, self.expand(c))
            return terms
        if op is Op.OR:
            return [t for c in f.children for t in self.expand(c)]
        if op is Op.NEXT:
            return [_later(f.children[0], 0)]
        if op is Op.EVENTUALLY:
            return self.expand(f.children[0]) + [_later(f, 1 << self.ev[f])]
        if op is Op.ALWAYS:
            return _product(self.expand(f.children[0]), [_later(f, 0)])
        a, b = f.children
        if op is Op.UNTIL:
            return self.expand(b) + _product(self.expand(a), [_later(f, 1 << self.ev[f])])
        if op is Op.WEAK_UNTIL:
            return self.expand(b) + _product(self.expand(a), [_later(f, 0)])
        if op is Op.RELEASE:
            return _product(self.expand(b), self.expand(a) + [_later(f, 0)])
        if op is Op.STRONG_RELEASE:
            return _product(self.expand(b), self.expand(a) + [_later(f, 1 << self.ev[f])])
        raise ValueError(f"not in negation normal form: {f}")  # pragma: no cover

    def expand_state(self, state: frozenset[Formula]) -> list[Term]:
        """Terms of the conjunction of the state's formulas."""
        terms: list[Term] = [(0, 0, _NONE, 0)]
        for f in sorted(state, key=Formula.sort_key):
            terms = _product(terms, self.expand(f))
            if not terms:
                break
        return _prune(terms)


def _later(f: Formula, pending: int) -> Term:
    """The term ``X f`` (no condition now), postponing the eventualities in ``pending``."""
    return (0, 0, _conjuncts(f), pending)


def _conjuncts(f: Formula) -> frozenset[Formula]:
    """A formula as a state: the set of its conjuncts (``true``: the empty set)."""
    if f is TRUE:
        return _NONE
    return frozenset(f.children) if f.op is Op.AND else frozenset((f,))


def _product(xs: list[Term], ys: list[Term]) -> list[Term]:
    """Conjunction of two term lists (contradictory cubes dropped)."""
    out = []
    for p1, n1, x1, e1 in xs:
        for p2, n2, x2, e2 in ys:
            pos, neg = p1 | p2, n1 | n2
            if pos & neg:
                continue
            out.append((pos, neg, x1 | x2 if x2 else x1, e1 | e2))
    return out


def _prune(terms: list[Term]) -> list[Term]:
    """Drop duplicate terms and terms subsumed by a weaker-or-equal term (short lists)."""
    terms = list(dict.fromkeys(terms))
    if len(terms) > _PRUNE_LIMIT or len(terms) < 2:
        return terms
    kept: list[Term] = []
    for i, (p, n, x, e) in enumerate(terms):
        # distinct terms cannot dominate each other both ways, so this keeps one of each class
        if not any(j != i and p2 & p == p2 and n2 & n == n2 and e2 & e == e2 and x2 <= x
                   for j, (p2, n2, x2, e2) in enumerate(terms)):
            kept.append((p, n, x, e))
    return kept


def eventualities(g: Formula) -> dict[Formula, int]:
    """The ``U``/``F``/``M`` subformulas of an NNF formula, numbered (one set each)."""
    evs = [s for s in g.subformulas()
           if s.op in (Op.UNTIL, Op.EVENTUALLY, Op.STRONG_RELEASE)]
    return {s: i for i, s in enumerate(evs)}


def to_buchi(f: Formula, max_states: int = MAX_STATES, reduce: bool = True) -> Buchi:
    """The generalised Büchi automaton of ``f`` (simplified, then NNF, then the tableau).

    ``reduce`` merges bisimilar states (same cubes and marks to equivalent targets).
    Raises :class:`AutomatonTooLarge` past ``max_states`` states.
    """
    if not isinstance(f, Formula):
        raise TypeError(f"to_buchi expects a Formula, got {type(f).__name__}: {f!r}")
    atoms = tuple(sorted(f.atoms))
    g = nnf(simplify(f))
    evs = eventualities(g)
    tableau = _Tableau(atoms, evs)
    all_marks = (1 << len(evs)) - 1
    init = _conjuncts(g)
    ids = {init: 0}
    order = [init]
    edges: list[list[tuple[int, int, Cube]]] = []
    terms_kept = 0
    for state in order:  # grows while iterating: breadth-first
        out = []
        for pos, neg, nxt, pending in ([] if FALSE in state else tableau.expand_state(state)):
            target = ids.get(nxt)
            if target is None:
                if len(order) >= max_states:
                    raise AutomatonTooLarge(
                        f"the Büchi automaton of {abbreviate(f)} has more than {max_states} "
                        "states (raise max_states to allow more)")
                target = ids[nxt] = len(order)
                order.append(nxt)
            out.append((target, all_marks & ~pending, (pos, neg)))
        terms_kept += len(out)
        if terms_kept > MAX_TERMS:
            raise AutomatonTooLarge(
                f"the Büchi automaton of {abbreviate(f)} has more than {MAX_TERMS} edges")
        edges.append(out)
    automaton = Buchi(f, atoms, list(order), 0, edges, tuple(evs))
    return _bisimulation_quotient(automaton) if reduce else automaton


def _bisimulation_quotient(a: Buchi) -> Buchi:
    """Merge bisimilar states: the coarsest partition where equal-block states have the same
    (cube, marks, target block) edges. Bisimilar states have the same accepting runs."""
    n = len(a.labels)
    block = [0] * n
    count = 1
    while True:
        signature: dict[frozenset, int] = {}
        new = [signature.setdefault(
            frozenset((cube, marks, block[t]) for t, marks, cube in a.edges[q]),
            len(signature)) for q in range(n)]
        if len(signature) == count:
            break
        block, count = new, len(signature)
    if count == n:
        return a
    block = new
    rep: dict[int, int] = {}
    for q in range(n):
        rep.setdefault(block[q], q)
    number = {b: i for i, b in enumerate(sorted(rep, key=lambda b: rep[b]))}
    edges = [sorted({(number[block[t]], marks, cube) for t, marks, cube in a.edges[rep[b]]})
             for b in sorted(rep, key=lambda b: rep[b])]
    labels = [a.labels[rep[b]] for b in sorted(rep, key=lambda b: rep[b])]
    return Buchi(a.formula, a.atoms, labels, number[block[a.initial]], edges, a.acceptance,
                 a.state_based)
