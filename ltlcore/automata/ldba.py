"""Limit-deterministic Büchi automata (LDBA) of LTL formulas, with ε-jumps.

An LDBA has an *initial part* and an *accepting part*. Both are deterministic on letters;
the accepting part is closed (no edge leaves it) and holds every accepting edge; the only
non-determinism is the ε-jumps from initial states into the accepting part, which an agent
may take whenever it likes. Acceptance is transition-based Büchi: a run accepts when it
takes accepting edges infinitely often.

:func:`to_ldba` picks one of three constructions (docs/ltlcore.md, "LDBAs", says why):

* ``cosafe`` (``is_cosafe(f)``): the exact good-prefix progression DFA (``to_dfa(f,
  finite=False, exact=True)``); the residual ``true`` is the accepting part, with an
  accepting self-loop. Deterministic, and every state is a progressed formula.
* ``deterministic`` (the tableau has no eventuality, as for safety formulas, or every
  reachable subset of its states is one state): the breakpoint automaton below started at
  the initial tableau state, with no initial part and no ε-jump.
* ``breakpoint`` (otherwise): the Courcoubetis–Yannakakis semi-determinisation of the
  generalised Büchi tableau of ``to_buchi``. The initial part is its subset construction; from
  a subset ``S`` an ε-jump goes to ``({q}, {}, 0)`` for each ``q`` in ``S``. An accepting state
  ``(R, B, i)`` tracks every tableau state ``R`` reachable from ``q`` and those ``B`` reached
  through an edge of acceptance set ``i`` since the last breakpoint; when ``B`` catches up
  with ``R`` the edge is accepting and the level moves to ``i + 1`` (mod the number of sets).

States from which no accepting cycle can be reached are merged into one rejecting sink, and
bisimilar states into one.
``letters=`` restricts the alphabet to the letters an environment can produce, which also
prunes the edges and states that only other letters reach.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass, field

from ..formula import FALSE, TRUE, And, Formula, Or
from ..hierarchy import is_cosafe
from ..semantics import Lasso, as_assignment
from .buchi import Buchi, to_buchi
from .dfa import to_dfa
from .emptiness import accepting_lasso, sccs
from .errors import AutomatonTooLarge, abbreviate
from .guards import (
    Cube,
    cube_holds,
    letter_of,
    local_to_global,
    mask_of,
    minimal_dnf,
    project_mask,
)
from .hoa import ldba_to_dot, ldba_to_hoa

__all__ = ["LDBA", "StateLabel", "NotLimitDeterministic", "to_ldba", "alphabet", "MAX_STATES"]

MAX_STATES = 5_000  # default cap on LDBA states (before the dead ones merge into the sink)
MAX_STATE_ATOMS = 10  # a state reading more atoms would enumerate over 2**10 letters

Letters = str | Iterable[Iterable[str]] | None
_EMPTY: frozenset = frozenset()


class NotLimitDeterministic(AssertionError):
    """An LDBA broke one of its structural invariants (a bug in a construction)."""


@dataclass(frozen=True)
class StateLabel:
    """What a state stands for, printable as formulas.

    ``formula`` is what the rest of the word must satisfy from here (for a tracked set of
    tableau states, the disjunction of their conjunctions). In the accepting part of the
    breakpoint construction, ``eventuality`` is the acceptance set the state waits for and
    ``waiting`` the tracked obligations that have not met it since the last accepting edge.
    """

    part: str  # "initial" or "accepting"
    formula: Formula
    eventuality: Formula | None = None
    waiting: Formula | None = None

    def __str__(self) -> str:
        if self.eventuality is None:
            return str(self.formula)
        return f"{self.formula}  (awaiting {self.eventuality} in: {self.waiting})"


@dataclass(eq=False)
class LDBA:
    """A limit-deterministic Büchi automaton with ε-jumps over the letters ``2^atoms``
    (or the given ``letters``).

    States are the ints ``0..len-1`` (``initial`` is 0). ``reads[q]`` are the atom indices
    state ``q`` depends on; ``moves[q]`` maps the letter restricted to them (bit ``i``: atom
    ``reads[q][i]``) to ``target << 1 | accepting``; ``jumps[q]`` are its ε-successors.
    ``sink`` is the rejecting sink (``None`` if there is none): every state from which no
    accepting run exists was merged into it, so ``q == sink`` says the task is lost.
    """

    formula: Formula
    atoms: tuple[str, ...]
    labels: tuple[StateLabel, ...]
    accepting_part: frozenset[int]
    reads: tuple[tuple[int, ...], ...]
    moves: tuple[dict[int, int], ...]
    jumps: tuple[tuple[int, ...], ...]
    sink: int | None
    construction: str
    letters: tuple[frozenset[str], ...] | None = None
    initial: int = 0
    _index: dict[str, int] = field(default_factory=dict, repr=False)
    _masks: frozenset[int] | None = field(default=None, repr=False)
    _memo: dict[tuple[int, frozenset[str]], int] = field(default_factory=dict, repr=False)
    _alphabet: tuple[frozenset[str], ...] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self._index = {a: i for i, a in enumerate(self.atoms)}
        self._masks = None if self.letters is None else frozenset(
            mask_of(x, self._index) for x in self.letters)

    def __len__(self) -> int:
        return len(self.labels)

    @property
    def states(self) -> range:
        return range(len(self.labels))

    # ---------------------------------------------------------------- running the automaton
    def letter_mask(self, letter: Iterable[str]) -> int:
        """The letter as a bit mask over ``atoms`` (atoms outside the formula ignored);
        raises ValueError for a letter outside ``letters``."""
        mask = mask_of(as_assignment(letter, "letter"), self._index)
        if self._masks is not None and mask not in self._masks:
            raise ValueError(f"letter {sorted(letter)} is not one of this LDBA's letters")
        return mask

    def move_mask(self, q: int, mask: int) -> int:
        """``target << 1 | accepting`` for the letter ``mask`` in state ``q``."""
        return self.moves[q][project_mask(mask, self.reads[q])]

    def _move(self, q: int, letter: Iterable[str]) -> int:
        key = (q, letter) if isinstance(letter, frozenset) else None
        if key is not None:
            hit = self._memo.get(key)
            if hit is not None:
                return hit
        if not 0 <= q < len(self.labels):
            raise ValueError(f"no state {q!r} (this LDBA has states 0..{len(self.labels) - 1})")
        packed = self.move_mask(q, self.letter_mask(letter))
        if key is not None and len(self._memo) < 1 << 16:
            self._memo[key] = packed
        return packed

    def step(self, q: int, letter: Iterable[str]) -> int:
        """The state after reading ``letter`` (the set of true atoms) in state ``q``."""
        return self._move(q, letter) >> 1

    def transition(self, q: int, letter: Iterable[str]) -> tuple[int, bool]:
        """``(next state, whether that edge is accepting)`` for ``letter`` in state ``q``."""
        packed = self._move(q, letter)
        return packed >> 1, bool(packed & 1)

    def epsilon(self, q: int) -> tuple[int, ...]:
        """The states an ε-jump from ``q`` may go to (empty outside the initial part)."""
        return self.jumps[q]

    def is_sink(self, q: int) -> bool:
        """Whether ``q`` is the rejecting sink (no continuation can satisfy the formula)."""
        return q == self.sink

    @property
    def is_deterministic(self) -> bool:
        """Whether the automaton has no ε-jump (a plain deterministic Büchi automaton)."""
        return not any(self.jumps)

    def accepts(self, prefix: Iterable = (), loop: Iterable | None = None) -> bool:
        """Whether the lasso ``prefix · loop^ω`` has an accepting run (ε-jumps included)."""
        word = prefix if isinstance(prefix, Lasso) else Lasso(prefix, loop or ())
        masks = [self.letter_mask(x) for x in word.prefix + word.loop]
        n, start = len(masks), len(word.prefix)
        ids: dict[tuple[int, int], int] = {(self.initial, 0): 0}
        order = [(self.initial, 0)]
        succ: list[list[tuple[int, int, None]]] = []
        for q, i in order:  # grows while iterating: a breadth-first build of the product
            packed = self.move_mask(q, masks[i])
            nodes = [((packed >> 1, i + 1 if i + 1 < n else start), packed & 1)]
            nodes += [((t, i), 0) for t in self.jumps[q]]
            out = []
            for node, mark in nodes:
                if node not in ids:
                    ids[node] = len(order)
                    order.append(node)
                out.append((ids[node], mark, None))
            succ.append(out)
        return accepting_lasso(succ, 0, 1) is not None

    def accepting_word(self) -> tuple[list[frozenset[str]], list[frozenset[str]]] | None:
        """An accepted lasso ``(prefix, loop)`` of allowed letters, or None (empty language)."""
        succ = [[(t, int(acc), letter) for (t, acc), ls in self.successors(q).items()
                 for letter in ls[:1]] + [(t, 0, None) for t in self.jumps[q]]
                for q in self.states]
        found = accepting_lasso(succ, self.initial, 1)
        if found is None:
            return None
        prefix, loop = found
        return [x for x in prefix if x is not None], [x for x in loop if x is not None]

    # ---------------------------------------------------------------- the letters
    def alphabet(self) -> list[frozenset[str]]:
        """Every letter the automaton reads (``letters`` restricted to ``atoms``, or all
        ``2^atoms``), sorted by size then name."""
        if self._alphabet is None:
            masks = range(1 << len(self.atoms)) if self._masks is None else self._masks
            self._alphabet = tuple(sorted({letter_of(m, self.atoms) for m in masks},
                                          key=lambda x: (len(x), sorted(x))))
        return list(self._alphabet)

    def successors(self, q: int) -> dict[tuple[int, bool], list[frozenset[str]]]:
        """The letters of ``q`` grouped by ``(target, accepting)``, in :meth:`alphabet` order."""
        out: dict[tuple[int, bool], list[frozenset[str]]] = {}
        for letter in self.alphabet():
            packed = self.move_mask(q, mask_of(letter, self._index))
            out.setdefault((packed >> 1, bool(packed & 1)), []).append(letter)
        return out

    def edges(self, q: int) -> list[tuple[int, bool, tuple[Cube, ...]]]:
        """``(target, accepting, guard)`` per letter edge of ``q``; guards are DNFs over
        ``atoms``, exact on the allowed letters."""
        groups: dict[int, list[int]] = {}
        for local, packed in self.moves[q].items():
            groups.setdefault(packed, []).append(local)
        bits = self.reads[q]
        return [(packed >> 1, bool(packed & 1),
                 tuple(local_to_global(c, bits) for c in minimal_dnf(locs, len(bits))))
                for packed, locs in sorted(groups.items())]

    # ---------------------------------------------------------------- checks and text
    def violations(self) -> list[str]:
        """The broken limit-determinism invariants (empty when the automaton is an LDBA)."""
        out: list[str] = []
        n = len(self.labels)
        full = [mask_of(x, self._index) for x in self.alphabet()]
        for q in self.states:
            in_acc = q in self.accepting_part
            if (self.labels[q].part == "accepting") != in_acc:
                out.append(f"state {q}: its label says {self.labels[q].part} part")
            for m in full:  # deterministic and complete on the allowed letters
                try:
                    packed = self.move_mask(q, m)
                except KeyError:
                    out.append(f"state {q} has no move on {sorted(letter_of(m, self.atoms))}")
                    continue
                t = packed >> 1
                if not 0 <= t < n:
                    out.append(f"state {q} moves to a missing state {t}")
                elif in_acc and t not in self.accepting_part:
                    out.append(f"accepting-part state {q} has an edge to initial state {t}")
                if packed & 1 and not in_acc:
                    out.append(f"initial-part state {q} has an accepting edge")
            for t in self.jumps[q]:
                if in_acc:
                    out.append(f"accepting-part state {q} has an ε-jump")
                elif t not in self.accepting_part:
                    out.append(f"the ε-jump {q} -> {t} does not enter the accepting part")
        if self.sink is not None and self.move_mask(self.sink, 0) != self.sink << 1:
            out.append(f"the sink {self.sink} is not a rejecting self-loop")
        return out

    def check(self) -> LDBA:
        """Raise :class:`NotLimitDeterministic` if an invariant is broken; else ``self``."""
        broken = self.violations()
        if broken:
            raise NotLimitDeterministic(
                f"the LDBA of {abbreviate(self.formula)}: " + "; ".join(broken[:5]))
        return self

    def to_hoa(self, name: str | None = None) -> str:
        """The automaton in HOA; ε-jumps as unlabelled edges (see ``ltlcore.automata.hoa``)."""
        return ldba_to_hoa(self, name)

    def to_dot(self) -> str:
        """Graphviz DOT: accepting part boxed, accepting edges bold, ε-jumps dashed."""
        return ldba_to_dot(self)


# ==================================================================== construction
def alphabet(letters: Letters, atoms: Sequence[str]) -> tuple[frozenset[str], ...] | None:
    """``letters=`` as a tuple of letters: ``None``/``"all"`` (every letter, returned as
    None), ``"one-hot"`` (at most one atom true, as in LetterWorld and ZoneEnv) or a
    collection of sets of atoms."""
    if letters is None or letters == "all":
        return None
    if letters == "one-hot":
        return (_EMPTY, *(frozenset((a,)) for a in atoms))
    if isinstance(letters, str):
        raise ValueError(f"letters must be 'all', 'one-hot' or a collection of sets of atoms, "
                         f"got {letters!r}")
    out = tuple(dict.fromkeys(as_assignment(x, f"letters[{i}]") for i, x in enumerate(letters)))
    if not out:
        raise ValueError("letters must contain at least one letter")
    return out


# a raw move: (target key, accepting); target None is the rejecting sink
_Move = tuple[Hashable | None, bool]


@dataclass
class _Raw:
    """States found by a construction, before dead states merge into the sink."""

    keys: dict[Hashable, int] = field(default_factory=dict)
    labels: list[StateLabel] = field(default_factory=list)
    reads: list[tuple[int, ...]] = field(default_factory=list)
    moves: list[dict[int, tuple[int, bool]]] = field(default_factory=list)  # target -1: sink
    jumps: list[list[int]] = field(default_factory=list)


class _Explorer:
    """Breadth-first exploration of a construction given per state: its label, the atoms it
    reads, its move on a (global) letter and its ε-jumps."""

    def __init__(self, f: Formula, atoms: tuple[str, ...], masks: list[int] | None,
                 max_states: int) -> None:
        self.f, self.atoms, self.masks, self.max_states = f, atoms, masks, max_states
        self.locals: dict[tuple[int, ...], list[tuple[int, int]]] = {}

    def letters_for(self, bits: tuple[int, ...]) -> list[tuple[int, int]]:
        """``(local letter, a global letter with that restriction)`` for a state reading
        ``bits`` (cached per ``bits``)."""
        hit = self.locals.get(bits)
        if hit is None:
            if self.masks is None:
                if len(bits) > MAX_STATE_ATOMS:
                    raise AutomatonTooLarge(
                        f"a state of the LDBA of {abbreviate(self.f)} reads {len(bits)} atoms, "
                        f"more than {MAX_STATE_ATOMS} (pass letters= to restrict the alphabet)")
                hit = [(m, local_to_global((m, 0), bits)[0]) for m in range(1 << len(bits))]
            else:
                seen: dict[int, int] = {}
                for g in self.masks:
                    seen.setdefault(project_mask(g, bits), g)
                hit = sorted(seen.items())
            self.locals[bits] = hit
        return hit

    def run(self, start: Hashable, label: Callable[[Hashable], StateLabel],
            reads: Callable[[Hashable], tuple[int, ...]],
            move: Callable[[Hashable, int], _Move],
            jumps: Callable[[Hashable], Iterable[Hashable]]) -> _Raw:
        raw = _Raw()
        order: list[Hashable] = []

        def state(key: Hashable) -> int:
            q = raw.keys.get(key)
            if q is None:
                if len(order) >= self.max_states:
                    raise AutomatonTooLarge(
                        f"the LDBA of {abbreviate(self.f)} has more than {self.max_states} "
                        "states (raise max_states to allow more)")
                q = raw.keys[key] = len(order)
                order.append(key)
            return q

        state(start)
        for key in order:  # grows while iterating
            bits = reads(key)
            out: dict[int, tuple[int, bool]] = {}
            for local, glob in self.letters_for(bits):
                target, acc = move(key, glob)
                out[local] = (-1 if target is None else state(target), acc)
            raw.labels.append(label(key))
            raw.reads.append(bits)
            raw.moves.append(out)
            raw.jumps.append(sorted({state(t) for t in jumps(key)}))
        return raw


def _bits_of(mask: int) -> tuple[int, ...]:
    return tuple(i for i in range(mask.bit_length()) if mask >> i & 1)


class _Tableau:
    """The generalised Büchi tableau of ``to_buchi`` as sets of states: successors, the
    atoms a set reads, and its states as formulas."""

    def __init__(self, a: Buchi) -> None:
        self.a = a
        self.k = len(a.acceptance)
        self.read_mask = [0] * len(a.labels)
        for q, out in enumerate(a.edges):
            for _, _, (pos, neg) in out:
                self.read_mask[q] |= pos | neg
        self.formulas = [And(*sorted(s, key=Formula.sort_key)) if isinstance(s, frozenset)
                         else TRUE for s in a.labels]
        self.eventualities: list[Formula] = [e for e in a.acceptance if isinstance(e, Formula)]
        self.memo: dict[tuple[int, int], dict[int, int]] = {}
        self.posts: dict[tuple[frozenset[int], int, int], frozenset[int]] = {}

    def reads(self, states: Iterable[int]) -> tuple[int, ...]:
        mask = 0
        for q in states:
            mask |= self.read_mask[q]
        return _bits_of(mask)

    def moves(self, q: int, letter: int) -> dict[int, int]:
        """Tableau state ``q``'s successors on ``letter``, each with the union of the marks
        of the edges that reach it (memoized)."""
        key = (q, letter)
        hit = self.memo.get(key)
        if hit is None:
            hit = {}
            for t, marks, cube in self.a.edges[q]:
                if cube_holds(cube, letter):
                    hit[t] = hit.get(t, 0) | marks
            self.memo[key] = hit
        return hit

    def post(self, states: frozenset[int], letter: int, level: int = -1) -> frozenset[int]:
        """The successors on ``letter``; with a ``level`` >= 0, only through edges of that
        acceptance set (memoized: many breakpoint states share their tracked set)."""
        key = (states, letter, level)
        hit = self.posts.get(key)
        if hit is None:
            if level < 0:
                hit = frozenset(t for q in states for t in self.moves(q, letter))
            else:
                hit = frozenset(t for q in states for t, m in self.moves(q, letter).items()
                                if m >> level & 1)
            if len(self.posts) < 1 << 20:
                self.posts[key] = hit
        return hit

    def formula(self, states: Iterable[int]) -> Formula:
        return Or(*sorted({self.formulas[q] for q in states}, key=Formula.sort_key))


def _breakpoint(tab: _Tableau, explorer: _Explorer, deterministic: bool) -> _Raw:
    """The semi-determinisation (``deterministic``: the accepting part from the initial
    tableau state alone)."""
    k = tab.k

    def label(key: Hashable) -> StateLabel:
        assert isinstance(key, tuple)
        if key[0] == "I":
            return StateLabel("initial", tab.formula(key[1]))
        _, r, b, i = key
        if k == 0:
            return StateLabel("accepting", tab.formula(r))
        return StateLabel("accepting", tab.formula(r), tab.eventualities[i],
                          tab.formula(r - b))

    def reads(key: Hashable) -> tuple[int, ...]:
        assert isinstance(key, tuple)
        return tab.reads(key[1])

    def move(key: Hashable, letter: int) -> _Move:
        assert isinstance(key, tuple)
        r2 = tab.post(key[1], letter)
        if not r2:
            return None, False
        if key[0] == "I":
            return ("I", r2), False
        _, r, b, i = key
        if k == 0:
            return ("A", r2, _EMPTY, 0), True
        b2 = tab.post(b, letter) | tab.post(r, letter, i)
        if b2 == r2:
            return ("A", r2, _EMPTY, (i + 1) % k), True
        return ("A", r2, b2, i), False

    def jumps(key: Hashable) -> list[Hashable]:
        assert isinstance(key, tuple)
        if key[0] != "I":
            return []
        return [("A", frozenset((q,)), _EMPTY, 0) for q in sorted(key[1])]

    start = frozenset((tab.a.initial,))
    return explorer.run(("A", start, _EMPTY, 0) if deterministic else ("I", start),
                        label, reads, move, jumps)


def _subsets_are_singletons(tab: _Tableau, explorer: _Explorer) -> bool:
    """Whether every subset the initial part would reach holds one tableau state."""
    seen = {frozenset((tab.a.initial,))}
    queue = deque(seen)
    while queue:
        s = queue.popleft()
        for _, letter in explorer.letters_for(tab.reads(s)):
            t = tab.post(s, letter)
            if len(t) > 1:
                return False
            if t and t not in seen:
                seen.add(t)
                queue.append(t)
    return True


def _cosafe(f: Formula, explorer: _Explorer, letters: tuple[frozenset[str], ...] | None,
            max_states: int) -> _Raw:
    """The exact good-prefix DFA as an LDBA: its accepting states (residual ``true``,
    a sink) form the accepting part, with accepting self-loops."""
    d = to_dfa(f, finite=False, exact=True, max_states=max_states, letters=letters)

    def move(q: Hashable, letter: int) -> _Move:
        assert isinstance(q, int)
        target = d.step(q, letter_of(letter, d.atoms))
        return target, q in d.accepting

    def label(q: Hashable) -> StateLabel:
        assert isinstance(q, int)
        residual = d.labels[q]
        assert isinstance(residual, Formula)  # good-prefix DFAs label states by residuals
        return StateLabel("accepting" if q in d.accepting else "initial", residual)

    def reads(q: Hashable) -> tuple[int, ...]:
        assert isinstance(q, int)
        return d.reads[q]  # the DFA's atoms are the formula's, sorted, as here

    return explorer.run(d.initial, label, reads, move, lambda q: ())


def _live(raw: _Raw) -> list[bool]:
    """Which raw states can still reach a cycle through an accepting edge."""
    n = len(raw.labels)
    succ = [[(t, int(acc), None) for t, acc in set(raw.moves[q].values()) if t >= 0]
            + [(t, 0, None) for t in raw.jumps[q]] for q in range(n)]
    live = [False] * n
    done = [False] * n
    for comp in sccs(succ, 0):  # sinks first: successors are settled before their sources
        members = set(comp)
        ok = any(t in members and m for u in comp for t, m, _ in succ[u])
        ok = ok or any(live[t] for u in comp for t, _, _ in succ[u] if t not in members)
        for u in comp:
            live[u], done[u] = ok, True
    return live


def _finish(f: Formula, atoms: tuple[str, ...], raw: _Raw, construction: str,
            letters: tuple[frozenset[str], ...] | None) -> LDBA:
    """Merge the dead states into one sink, drop unreachable states, number breadth-first."""
    live = _live(raw)
    number: dict[int, int] = {}  # raw state (-1: the sink) -> final number
    order: list[int] = []

    def visit(q: int) -> int:
        key = q if q >= 0 and live[q] else -1
        if key not in number:
            number[key] = len(order)
            order.append(key)
        return number[key]

    visit(0)
    labels: list[StateLabel] = []
    reads: list[tuple[int, ...]] = []
    moves: list[dict[int, int]] = []
    jumps: list[tuple[int, ...]] = []
    accepting_part = set()
    for q in order:  # grows while iterating
        if q < 0:
            labels.append(StateLabel("accepting", FALSE))
            reads.append(())
            moves.append({0: number[-1] << 1})
            jumps.append(())
            accepting_part.add(number[-1])
            continue
        labels.append(raw.labels[q])
        reads.append(raw.reads[q])
        moves.append({local: visit(t) << 1 | acc for local, (t, acc) in raw.moves[q].items()})
        jumps.append(tuple(sorted({visit(t) for t in raw.jumps[q] if live[t]})))
        if raw.labels[q].part == "accepting":
            accepting_part.add(number[q])
    sink = number.get(-1)
    a = LDBA(f, atoms, tuple(labels), frozenset(accepting_part), tuple(reads),
             tuple(moves), tuple(jumps), sink, construction, letters)
    return _bisimulation_quotient(a)


MAX_QUOTIENT_TABLE = 500_000  # states x letters the bisimulation quotient may tabulate


def _bisimulation_quotient(a: LDBA) -> LDBA:
    """Merge bisimilar states (same part; on every letter, equivalent targets through edges
    of the same acceptance; equivalent ε-targets): bisimilar states have the same runs, so
    the language and limit-determinism are kept. Skipped past ``MAX_QUOTIENT_TABLE``."""
    masks = [mask_of(x, a._index) for x in a.alphabet()]
    n = len(a)
    if n * len(masks) > MAX_QUOTIENT_TABLE or n < 2:
        return a
    table = [[a.move_mask(q, m) for m in masks] for q in a.states]
    block = [int(q in a.accepting_part) for q in a.states]
    count = len(set(block))
    while True:
        signature: dict[tuple, int] = {}
        new = [signature.setdefault(
            (block[q], tuple(block[p >> 1] << 1 | p & 1 for p in table[q]),
             frozenset(block[t] for t in a.jumps[q])), len(signature)) for q in a.states]
        block = new
        if len(signature) == count:
            break
        count = len(signature)
    if count == n:
        return a
    rep: dict[int, int] = {}
    for q in a.states:
        rep.setdefault(block[q], q)
    order = [block[a.initial]]
    number = {order[0]: 0}
    for b in order:  # breadth-first over the blocks, from the initial one
        q = rep[b]
        for t in [p >> 1 for p in table[q]] + list(a.jumps[q]):
            if block[t] not in number:
                number[block[t]] = len(order)
                order.append(block[t])
    reps = [rep[b] for b in order]
    renum = [number[block[q]] for q in a.states]
    return LDBA(a.formula, a.atoms, tuple(a.labels[q] for q in reps),
                frozenset(renum[q] for q in a.accepting_part),
                tuple(a.reads[q] for q in reps),
                tuple({k: renum[p >> 1] << 1 | p & 1 for k, p in a.moves[q].items()}
                      for q in reps),
                tuple(tuple(sorted({renum[t] for t in a.jumps[q]})) for q in reps),
                None if a.sink is None else renum[a.sink], a.construction, a.letters)


def to_ldba(f: Formula, letters: Letters = None, *, max_states: int = MAX_STATES,
            construction: str = "auto") -> LDBA:
    """The LDBA of ``f`` (see the module doc), over ``letters`` (``"all"``, ``"one-hot"``
    or a collection of sets of atoms; atoms outside a letter are false).

    ``construction`` forces ``"breakpoint"`` (the semi-determinisation, always applicable)
    instead of letting ``"auto"`` choose. Raises
    :class:`~ltlcore.automata.errors.AutomatonTooLarge` past ``max_states`` states.
    """
    if not isinstance(f, Formula):
        raise TypeError(f"to_ldba expects a Formula, got {type(f).__name__}: {f!r}")
    if not isinstance(max_states, int) or max_states < 1:
        raise ValueError(f"max_states must be a positive int, got {max_states!r}")
    if construction not in ("auto", "breakpoint"):
        raise ValueError(f"construction must be 'auto' or 'breakpoint', got {construction!r}")
    atoms = tuple(sorted(f.atoms))
    allowed = alphabet(letters, atoms)
    index = {a: i for i, a in enumerate(atoms)}
    masks = None if allowed is None else sorted({mask_of(x, index) for x in allowed})
    explorer = _Explorer(f, atoms, masks, max_states)
    if construction == "auto" and is_cosafe(f) and len(atoms) <= MAX_STATE_ATOMS:
        try:
            raw = _cosafe(f, explorer, allowed, max_states)
            return _finish(f, atoms, raw, "cosafe", allowed)
        except AutomatonTooLarge:  # progression did not close: the tableau still may
            pass
    tab = _Tableau(to_buchi(f))
    deterministic = construction == "auto" and (
        tab.k == 0 or _subsets_are_singletons(tab, explorer))
    raw = _breakpoint(tab, explorer, deterministic)
    return _finish(f, atoms, raw, "deterministic" if deterministic else "breakpoint", allowed)
