"""Progression DFAs: LTLf formulas, and the good prefixes of (co-safe) LTL formulas.

A state is a simplified progressed formula; its successor on a letter is the progression
through it, so a state's moves depend only on the letter restricted to its own atoms.

* ``finite=True`` (LTLf, non-empty traces): a state is ``(residual, ends_here)`` where
  ``ends_here`` says whether the trace read so far satisfies the formula (the previous
  residual evaluated on the last letter alone); those states accept. Progression is sound
  here because every continuation of a non-empty trace prefix is again non-empty, so
  ``X`` and ``X[!]`` both progress to their operand; the residual is simplified with the
  LTLf rules.
* ``finite=False`` (good prefixes on infinite words): a state is the residual of
  ``ltlcore.progress``; it accepts when the residual is ``true`` (propositionally valid),
  so every infinite continuation satisfies the formula. With ``exact=True`` residuals
  that are valid or unsatisfiable (decided on their Büchi automata) are replaced by
  ``true``/``false``, so the DFA accepts exactly the good prefixes even where the
  simplifier cannot see it.

Residuals are identified up to propositional equivalence over their temporal subformulas
(:func:`boolean_class`), which keeps the state space finite. Edges are grouped per target
into a small DNF (``ltlcore.automata.guards``). ``minimize()`` is Moore's partition refinement over
the whole alphabet.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field

from ..formula import FALSE, TRUE, Formula, Not, Op
from ..progression import progress, progress_raw
from ..semantics import as_assignment, evaluate_finite
from ..simplifier import simplify
from .buchi import to_buchi
from .errors import AutomatonTooLarge, abbreviate
from .guards import Cube, letter_of, local_to_global, mask_of, minimal_dnf, project_mask
from .hoa import dfa_to_dot, dfa_to_hoa, dfa_to_reward_machine

__all__ = ["DFA", "to_dfa", "MAX_STATES", "MAX_STATE_ATOMS"]

MAX_STATES = 10_000  # default cap on DFA states
MAX_STATE_ATOMS = 14  # a state reading more atoms would enumerate over 2**14 letters
MAX_RESIDUAL = 40  # a residual may be at most this many times larger than the formula (+64)
MAX_TABLE = 20_000_000  # states x alphabet entries that minimisation may tabulate

# a state's label: its residual, or for LTLf the pair (residual, the trace may end here)
StateLabel = Formula | tuple[Formula, bool]


def _residual_of(label: StateLabel) -> Formula:
    return label[0] if isinstance(label, tuple) else label


@dataclass
class DFA:
    """A complete DFA over the letters ``2^atoms`` (or the given ``alphabet``).

    ``reads[q]`` are the atom indices state ``q`` depends on and ``moves[q]`` maps the
    letter restricted to them (a mask over ``reads[q]``: bit ``i`` is atom ``reads[q][i]``)
    to the next state. ``labels[q]`` is the residual formula (``(formula, ends_here)`` for
    LTLf).
    """

    formula: Formula
    finite: bool
    atoms: tuple[str, ...]
    labels: list[StateLabel]
    initial: int
    accepting: frozenset[int]
    reads: list[tuple[int, ...]]
    moves: list[dict[int, int]]
    alphabet: tuple[frozenset[str], ...] | None = None
    _index: dict[str, int] = field(default_factory=dict, repr=False)
    _edges: dict[int, list[tuple[int, tuple[Cube, ...]]]] = field(default_factory=dict,
                                                                  repr=False)
    _masks: frozenset[int] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self._index = {a: i for i, a in enumerate(self.atoms)}
        self._masks = None if self.alphabet is None else frozenset(
            mask_of(x, self._index) for x in self.alphabet)

    @property
    def states(self) -> tuple[int, ...]:
        return tuple(range(len(self.labels)))

    def __len__(self) -> int:
        return len(self.labels)

    def step(self, q: int, letter: Iterable[str]) -> int:
        """The state after reading ``letter`` (a set of atoms) in state ``q``."""
        mask = mask_of(as_assignment(letter, "letter"), self._index)
        target = self.moves[q].get(project_mask(mask, self.reads[q]))
        if target is None or (self._masks is not None and mask not in self._masks):
            raise ValueError(f"letter {sorted(letter)} is not in this DFA's alphabet")
        return target

    def run(self, trace: Iterable[Iterable[str]]) -> int:
        """The state reached from the initial state after reading ``trace``."""
        if isinstance(trace, str):
            raise TypeError(f"a trace must be a sequence of sets of atoms, got {trace!r}")
        q = self.initial
        for letter in trace:
            q = self.step(q, letter)
        return q

    def accepts(self, trace: Iterable[Iterable[str]]) -> bool:
        """Whether the finite trace ends in an accepting state."""
        return self.run(trace) in self.accepting

    def accepted_trace(self) -> list[frozenset[str]] | None:
        """A shortest accepted trace (breadth-first), or ``None`` if the language is empty."""
        parent: dict[int, tuple[int, frozenset[str]] | None] = {self.initial: None}
        queue = deque([self.initial])
        while queue:
            q = queue.popleft()
            if q in self.accepting:
                trace: list[frozenset[str]] = []
                while (step := parent[q]) is not None:
                    q, letter = step
                    trace.append(letter)
                return trace[::-1]
            for local, target in self.moves[q].items():
                if target not in parent:
                    parent[target] = (q, self._letter(q, local))
                    queue.append(target)
        return None

    def _letter(self, q: int, local: int) -> frozenset[str]:
        """A letter of the alphabet whose restriction to the state's reads is ``local``
        (for the full alphabet: the atoms outside the reads false)."""
        if self.alphabet is not None:
            for x in self.alphabet:
                if project_mask(mask_of(x, self._index), self.reads[q]) == local:
                    return x
        return letter_of(local_to_global((local, 0), self.reads[q])[0], self.atoms)

    def edges(self, q: int) -> list[tuple[int, tuple[Cube, ...]]]:
        """``(target, guard)`` pairs of state ``q``; guards are DNFs over ``atoms``."""
        hit = self._edges.get(q)
        if hit is None:
            groups: dict[int, list[int]] = {}
            for local, target in self.moves[q].items():
                groups.setdefault(target, []).append(local)
            bits = self.reads[q]
            hit = self._edges[q] = [
                (t, tuple(local_to_global(c, bits) for c in minimal_dnf(ms, len(bits))))
                for t, ms in sorted(groups.items())]
        return hit

    def sinks(self) -> frozenset[int]:
        """States all of whose moves stay in the state."""
        return frozenset(q for q, m in enumerate(self.moves) if set(m.values()) == {q})

    def minimize(self) -> DFA:
        """The minimal equivalent DFA (Moore), states numbered breadth-first."""
        return _minimize(self)

    def to_dot(self) -> str:
        return dfa_to_dot(self)

    def to_hoa(self, name: str | None = None) -> str:
        return dfa_to_hoa(self, name)

    def to_reward_machine(self) -> str:
        return dfa_to_reward_machine(self)


class _Builder:
    """Breadth-first exploration of the residuals, with the caps."""

    def __init__(self, f: Formula, finite: bool, exact: bool, max_states: int,
                 alphabet: tuple[frozenset[str], ...] | None) -> None:
        self.f, self.finite, self.exact, self.max_states = f, finite, exact, max_states
        self.atoms = tuple(sorted(f.atoms))
        self.index = {a: i for i, a in enumerate(self.atoms)}
        self.alphabet = alphabet
        self.global_letters = None if alphabet is None else sorted(
            {mask_of(x, self.index) for x in alphabet})
        self.ids: dict[StateLabel, int] = {}
        self.labels: list[StateLabel] = []
        self.canonical: dict[Formula, Formula] = {}
        self.classes: dict[tuple, Formula] = {}
        self.local_letters: dict[tuple[int, ...], list[tuple[int, frozenset[str]]]] = {}

    def state(self, key: StateLabel) -> int:
        q = self.ids.get(key)
        if q is None:
            psi = _residual_of(key)
            if psi.size > MAX_RESIDUAL * self.f.size + 64:
                raise AutomatonTooLarge(
                    f"progressing {abbreviate(self.f)} grows without bound (a residual of size "
                    f"{psi.size}, more than {MAX_RESIDUAL}x the formula's size + 64)")
            if len(self.labels) >= self.max_states:
                raise AutomatonTooLarge(
                    f"the DFA of {abbreviate(self.f)} has more than {self.max_states} states "
                    "(raise max_states to allow more)")
            q = self.ids[key] = len(self.labels)
            self.labels.append(key)
        return q

    def residual(self, psi: Formula) -> Formula:
        """Canonical residual: simplified, one representative per propositional class
        (see :func:`boolean_class`), and (``exact``) decided valid/unsatisfiable."""
        hit = self.canonical.get(psi)
        if hit is None:
            hit = simplify(psi, finite=self.finite)
            key = boolean_class(hit)
            if key[1] == 0 and not key[0]:
                hit = FALSE
            elif key[1] == 1 and not key[0]:
                hit = TRUE
            else:
                hit = self.classes.setdefault(key, hit)
            if self.exact and not hit.is_constant:
                if to_buchi(Not(hit), reduce=False).is_empty():  # valid
                    hit = TRUE
                elif to_buchi(hit, reduce=False).is_empty():  # unsatisfiable
                    hit = FALSE
            self.canonical[psi] = hit
        return hit

    def locals_for(self, bits: tuple[int, ...]) -> list[tuple[int, frozenset[str]]]:
        """The local letters a state reading ``bits`` must handle, with their atom sets
        (cached per ``bits``)."""
        hit = self.local_letters.get(bits)
        if hit is not None:
            return hit
        if self.global_letters is None:
            if len(bits) > MAX_STATE_ATOMS:
                raise AutomatonTooLarge(
                    f"a state of the DFA of {abbreviate(self.f)} reads {len(bits)} atoms, more "
                    f"than {MAX_STATE_ATOMS} (pass letters= to restrict the alphabet)")
            sets: list[frozenset[str]] = [frozenset()]
            for g in bits:  # by doubling: local mask m's set is sets[m]
                sets += [x | {self.atoms[g]} for x in sets]
            hit = list(enumerate(sets))
        else:
            hit = [(m, letter_of(local_to_global((m, 0), bits)[0], self.atoms))
                   for m in sorted({project_mask(m, bits) for m in self.global_letters})]
        self.local_letters[bits] = hit
        return hit

    def build(self) -> DFA:
        f = self.f
        start = self.residual(f)
        initial = self.state((start, False) if self.finite else start)
        reads: list[tuple[int, ...]] = []
        moves: list[dict[int, int]] = []
        for key in self.labels:  # grows while iterating: breadth-first
            psi = _residual_of(key)
            bits = tuple(sorted(self.index[a] for a in psi.atoms))
            out: dict[int, int] = {}
            for local, letter in self.locals_for(bits):
                out[local] = self.state(self.successor(psi, letter))
            reads.append(bits)
            moves.append(out)
        if self.finite:
            accepting = frozenset(q for q, key in enumerate(self.labels)
                                  if isinstance(key, tuple) and key[1])
        else:
            accepting = frozenset(q for q, key in enumerate(self.labels) if key is TRUE)
        return DFA(f, self.finite, self.atoms, self.labels, initial, accepting, reads, moves,
                   self.alphabet)

    def successor(self, psi: Formula, letter: frozenset[str]) -> StateLabel:
        if self.finite:
            ends = psi is TRUE or (psi is not FALSE and evaluate_finite(psi, [letter]))
            return self.residual(progress_raw(psi, letter)), ends
        return self.residual(progress(psi, letter))


def to_dfa(f: Formula, finite: bool = True, *, exact: bool = False,
           max_states: int = MAX_STATES, letters: Iterable[Iterable[str]] | None = None,
           minimize: bool = False) -> DFA:
    """The progression DFA of ``f``: LTLf (``finite=True``) or good prefixes (``False``).

    ``letters`` restricts the alphabet (e.g. an environment's possible events; atoms not in
    a letter are false); ``exact`` (good prefixes only) decides each residual's validity;
    ``minimize`` returns :meth:`DFA.minimize` of the result. Raises
    :class:`~ltlcore.automata.errors.AutomatonTooLarge` past ``max_states`` states.
    """
    if not isinstance(f, Formula):
        raise TypeError(f"to_dfa expects a Formula, got {type(f).__name__}: {f!r}")
    if not isinstance(max_states, int) or max_states < 1:
        raise ValueError(f"max_states must be a positive int, got {max_states!r}")
    alphabet = None
    if letters is not None:
        if isinstance(letters, str):
            raise TypeError(f"letters must be a collection of sets of atoms, got {letters!r}")
        alphabet = tuple(dict.fromkeys(
            as_assignment(x, f"letters[{i}]") for i, x in enumerate(letters)))
        if not alphabet:
            raise ValueError("letters must contain at least one letter")
    dfa = _Builder(f, finite, exact and not finite, max_states, alphabet).build()
    return dfa.minimize() if minimize else dfa


# --------------------------------------------------------------------- propositional classes
_BOOLEAN = frozenset({Op.NOT, Op.AND, Op.OR, Op.XOR, Op.IMPLIES, Op.IFF})
MAX_CLASS_VARIABLES = 14  # truth tables of 2**14 bits; residuals with more use their syntax


def boolean_class(f: Formula) -> tuple[tuple[Formula, ...], int] | tuple[Formula, int]:
    """``f``'s propositional equivalence class: its relevant non-Boolean subformulas (atoms,
    temporal operators) in canonical order and its truth table over them.

    Equal classes mean equivalent formulas under any semantics, so states of one class are
    merged. Progression residuals are Boolean combinations of finitely many subformulas,
    which is what makes the DFA finite even where the simplifier misses an equivalence.
    """
    variables: set[Formula] = set()
    stack = [f]
    while stack:
        g = stack.pop()
        if g.op in _BOOLEAN:
            stack.extend(g.children)
        elif not g.is_constant:
            variables.add(g)
    if len(variables) > MAX_CLASS_VARIABLES:
        return (f, -1)
    order = sorted(variables, key=Formula.sort_key)
    table = _truth_table(f, order)
    n = len(order)
    relevant = [v for i, v in enumerate(order) if _depends(table, i, n)]
    if len(relevant) < n:
        table = _truth_table(f, relevant)
    return (tuple(relevant), table)


def _column(i: int, n: int) -> int:
    """Bit ``r`` is bit ``i`` of the row number ``r`` (``2**n`` rows): ``2**i`` zeros then
    ``2**i`` ones, repeated."""
    half, period = 1 << i, 1 << (i + 1)
    count = (1 << n) // period
    block = ((1 << half) - 1) << half
    return block * (((1 << (period * count)) - 1) // ((1 << period) - 1))


_COLUMNS = [[_column(i, n) for i in range(n)] for n in range(MAX_CLASS_VARIABLES + 1)]


def _truth_table(f: Formula, order: list[Formula]) -> int:
    """The truth table of ``f`` over ``order`` (others false) as a ``2**len(order)``-bit int."""
    mask = (1 << (1 << len(order))) - 1
    cols = _COLUMNS[len(order)]
    value = {g: cols[i] for i, g in enumerate(order)}
    memo: dict[int, int] = {}

    def ev(g: Formula) -> int:
        hit = memo.get(id(g))
        if hit is not None:
            return hit
        op = g.op
        if op is Op.TRUE:
            r = mask
        elif op is Op.FALSE:
            r = 0
        elif op not in _BOOLEAN:
            r = value.get(g, 0)
        else:
            k = [ev(c) for c in g.children]
            if op is Op.NOT:
                r = mask ^ k[0]
            elif op is Op.AND:
                r = mask
                for x in k:
                    r &= x
            elif op is Op.OR:
                r = 0
                for x in k:
                    r |= x
            elif op is Op.XOR:
                r = k[0] ^ k[1]
            elif op is Op.IMPLIES:
                r = (mask ^ k[0]) | k[1]
            else:
                r = mask ^ k[0] ^ k[1]
        memo[id(g)] = r
        return r

    return ev(f)


def _depends(table: int, i: int, n: int) -> bool:
    """Whether the truth table changes with variable ``i``."""
    low = ((1 << (1 << n)) - 1) ^ _COLUMNS[n][i]  # rows with variable i false
    return (table & low) != ((table >> (1 << i)) & low)


# --------------------------------------------------------------------------- minimisation
def _alphabet_masks(dfa: DFA) -> list[int]:
    if dfa.alphabet is not None:
        return sorted({mask_of(x, dfa._index) for x in dfa.alphabet})
    return list(range(1 << len(dfa.atoms)))


def _minimize(dfa: DFA) -> DFA:
    letters = _alphabet_masks(dfa)
    n = len(dfa)
    if n * len(letters) > MAX_TABLE:
        raise AutomatonTooLarge(
            f"minimising {n} states over {len(letters)} letters needs more than {MAX_TABLE} "
            "table entries (pass letters= to restrict the alphabet)")
    full = dfa.alphabet is None
    projections: dict[tuple[int, ...], list[int]] = {}
    table = []
    for q in range(n):
        proj = projections.get(dfa.reads[q])
        if proj is None:
            proj = projections[dfa.reads[q]] = _projections(dfa.reads[q], letters, full)
        move = dfa.moves[q]
        table.append([move[p] for p in proj])
    block = [1 if q in dfa.accepting else 0 for q in range(n)]
    count = len(set(block))
    while True:
        signature: dict[tuple[int, tuple[int, ...]], int] = {}
        new = []
        for q in range(n):
            sig = (block[q], tuple(map(block.__getitem__, table[q])))
            new.append(signature.setdefault(sig, len(signature)))
        block = new
        if len(signature) == count:
            break
        count = len(signature)
    return _quotient(dfa, block, table)


def _projections(bits: tuple[int, ...], letters: list[int], full: bool) -> list[int]:
    """``[project_mask(m, bits) for m in letters]``; built by doubling when ``letters`` is the
    whole ``range(2**n)``."""
    if not full:
        return [project_mask(m, bits) for m in letters]
    proj = [0]
    position = {g: i for i, g in enumerate(bits)}
    for g in range(len(letters).bit_length() - 1):
        add = 1 << position[g] if g in position else 0
        proj += [x + add for x in proj]
    return proj


def _quotient(dfa: DFA, block: list[int], table: list[list[int]]) -> DFA:
    """The DFA of the blocks, numbered breadth-first, each reading only the atoms it needs."""
    rep: dict[int, int] = {}
    for q in range(len(block)):
        rep.setdefault(block[q], q)
    order = [block[dfa.initial]]
    number = {order[0]: 0}
    for b in order:
        for t in table[rep[b]]:
            if block[t] not in number:
                number[block[t]] = len(order)
                order.append(block[t])
    reads, moves, labels = [], [], []
    for b in order:
        q = rep[b]
        targets = {m: number[block[t]] for m, t in dfa.moves[q].items()}
        keep = _relevant(targets, len(dfa.reads[q]))  # positions within reads[q]
        reads.append(tuple(dfa.reads[q][i] for i in keep))
        moves.append({project_mask(m, keep): t for m, t in targets.items()})
        labels.append(dfa.labels[q])
    accepting = frozenset(i for i, b in enumerate(order) if rep[b] in dfa.accepting)
    return DFA(dfa.formula, dfa.finite, dfa.atoms, labels, 0, accepting, reads, moves,
               dfa.alphabet)


def _relevant(targets: dict[int, int], k: int) -> tuple[int, ...]:
    """The positions (of ``k``) that the targets of the local letters depend on."""
    if len(targets) == 1 << k:  # a total function: test each variable on its own
        return tuple(i for i in range(k)
                     if any(targets[m] != targets[m | 1 << i]
                            for m in targets if not m >> i & 1))
    keep = tuple(range(k))
    for i in range(k):  # partial: drop greedily while the targets stay a function
        fewer = tuple(x for x in keep if x != i)
        if _consistent(targets, fewer):
            keep = fewer
    return keep


def _consistent(targets: dict[int, int], bits: tuple[int, ...]) -> bool:
    """Whether the targets are a function of the (local) letters restricted to ``bits``."""
    seen: dict[int, int] = {}
    return all(seen.setdefault(project_mask(m, bits), t) == t for m, t in targets.items())
