"""Reach-avoid sequences of an LDBA: the ways to satisfy the task from a state, as DeepLTL's
policy is conditioned on them.

A sequence is a path of the LDBA from the state into an accepting cycle, cut into steps.
A letter step says: take a letter of ``reach`` (the letters that move along the path) and
never one of ``avoid`` (the letters into the rejecting sink, after which nothing can satisfy
the task); other letters either keep the state (a self-loop: wait) or move elsewhere (the
agent re-plans from the new state). An ε-step is the jump into the accepting part that the
agent itself takes. The path is simple and the cycle is carried as ``loop``: following
``prefix`` once and then ``loop`` forever takes an accepting edge infinitely often, so every
such word satisfies the formula.

Enumeration is bounded (simple paths only, ``max_sequences``) and sequences dominated by a
shorter one (each of its steps asks for less, in order) are dropped.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from ..semantics import as_assignment
from .ldba import LDBA, Letters, alphabet

__all__ = ["Step", "ReachAvoid", "TooManySequences", "reach_avoid", "greedy_reach_avoid",
           "MAX_SEQUENCES"]

MAX_SEQUENCES = 1_000  # default cap on sequences found before pruning
_WORK_PER_SEQUENCE = 50  # the depth-first search may expand this many nodes per allowed sequence

LetterSet = frozenset[frozenset[str]]


class TooManySequences(ValueError):
    """The enumeration passed its cap (raise ``max_sequences`` or restrict ``letters``)."""


def _letters_text(letters: LetterSet) -> str:
    """Letters as ``{a} | {a,b}``; the letter with no true atom is ``∅``."""
    return " | ".join("{" + ",".join(sorted(x)) + "}" if x else "∅"
                      for x in sorted(letters, key=lambda x: (len(x), sorted(x))))


@dataclass(frozen=True)
class Step:
    """One step from ``source`` to ``target``: a letter of ``reach`` and never one of
    ``avoid``; an ε-step (``epsilon``) is a jump that reads no letter. ``accepting`` says
    the edge is accepting. Letters are sets of the formula's atoms (an environment's other
    propositions do not matter to the task)."""

    source: int
    target: int
    reach: LetterSet
    avoid: LetterSet
    epsilon: bool = False
    accepting: bool = False

    def __str__(self) -> str:
        if self.epsilon:
            return f"ε -> {self.target}"
        text = f"reach {_letters_text(self.reach)}"
        if self.avoid:
            text += f" avoid {_letters_text(self.avoid)}"
        return text + f" -> {self.target}" + (" (accepting)" if self.accepting else "")


@dataclass(frozen=True)
class ReachAvoid:
    """A way to satisfy the task: the steps of ``prefix`` once, then those of ``loop`` forever
    (``loop`` is non-empty, holds an accepting step and ends where it starts)."""

    prefix: tuple[Step, ...]
    loop: tuple[Step, ...]

    @property
    def steps(self) -> tuple[Step, ...]:
        return self.prefix + self.loop

    def __len__(self) -> int:
        return len(self.prefix) + len(self.loop)

    def __str__(self) -> str:
        head = "; ".join(map(str, self.prefix)) or "(none)"
        return f"{head}; then forever: {'; '.join(map(str, self.loop))}"


def _restriction(ldba: LDBA, letters: Letters) -> set[frozenset[str]]:
    """The LDBA's letters that ``letters`` (projected to the LDBA's atoms) also allows."""
    own = set(ldba.alphabet())
    if letters is None or letters == "all":
        return own
    extra = alphabet(letters, ldba.atoms)
    assert extra is not None  # only None and "all" give None
    atoms = frozenset(ldba.atoms)
    return own & {as_assignment(x) & atoms for x in extra}


def _options(ldba: LDBA, q: int, allowed: set[frozenset[str]]) -> list[Step]:
    """The steps out of ``q`` that stay out of the sink: letter edges (grouped by target and
    acceptance), then ε-jumps."""
    groups = ldba.successors(q)
    avoid = frozenset(x for (t, _), ls in groups.items() if ldba.is_sink(t) for x in ls
                      if x in allowed)
    out = []
    for (t, acc), ls in groups.items():
        reach = frozenset(x for x in ls if x in allowed)
        if reach and not ldba.is_sink(t):
            out.append(Step(q, t, reach, avoid, False, acc))
    out += [Step(q, t, frozenset(), frozenset(), True, False) for t in ldba.epsilon(q)]
    return out


def _dominates(a: ReachAvoid, b: ReachAvoid) -> bool:
    """Whether ``a`` is shorter than ``b`` and asks for less: its prefix and its loop embed,
    in order, into ``b``'s, each step with a larger ``reach`` and a smaller ``avoid``."""
    return (len(a) < len(b) and _embeds(a.prefix, b.prefix) and _embeds(a.loop, b.loop))


def _embeds(xs: tuple[Step, ...], ys: tuple[Step, ...]) -> bool:
    j = 0
    for x in xs:
        while j < len(ys) and not _easier(x, ys[j]):
            j += 1
        if j == len(ys):
            return False
        j += 1
    return True


def _easier(x: Step, y: Step) -> bool:
    if x.epsilon or y.epsilon:
        return x.epsilon and y.epsilon
    return x.reach >= y.reach and x.avoid <= y.avoid


def _labels(s: ReachAvoid) -> tuple:
    return tuple((x.reach, x.avoid, x.epsilon) for x in s.prefix), tuple(
        (x.reach, x.avoid, x.epsilon) for x in s.loop)


def reach_avoid(ldba: LDBA, q: int | None = None, letters: Letters = None, *,
                max_sequences: int = MAX_SEQUENCES) -> list[ReachAvoid]:
    """The reach-avoid sequences from state ``q`` (default: the initial state), shortest
    first, over the LDBA's letters that ``letters`` also allows (``"all"``, ``"one-hot"`` or
    a collection of sets of atoms). Empty when no accepting cycle can be reached.

    Raises :class:`TooManySequences` past ``max_sequences`` simple paths.
    """
    if not isinstance(ldba, LDBA):
        raise TypeError(f"reach_avoid expects an LDBA (from to_ldba), got {type(ldba).__name__}")
    q = ldba.initial if q is None else q
    if not isinstance(q, int) or not 0 <= q < len(ldba):
        raise ValueError(f"no state {q!r} (this LDBA has states 0..{len(ldba) - 1})")
    if not isinstance(max_sequences, int) or max_sequences < 1:
        raise ValueError(f"max_sequences must be a positive int, got {max_sequences!r}")
    allowed = _restriction(ldba, letters)
    found: list[ReachAvoid] = []
    if not ldba.is_sink(q):
        for s in _simple_lassos(ldba, q, allowed, max_sequences):
            found.append(s)
            if len(found) > max_sequences:
                raise TooManySequences(
                    f"more than {max_sequences} reach-avoid sequences from state {q}; raise "
                    "max_sequences or restrict letters")
    return _prune(found)


def _simple_lassos(ldba: LDBA, q: int, allowed: set[frozenset[str]], max_sequences: int,
                   ) -> Iterable[ReachAvoid]:
    """Depth-first over the simple paths from ``q``: each edge back onto the path closes a
    cycle, kept when it holds an accepting step."""
    options: dict[int, list[Step]] = {}

    def out(u: int) -> list[Step]:
        if u not in options:
            options[u] = _options(ldba, u, allowed)
        return options[u]

    on_path = {q: 0}  # state -> its position on the path
    path: list[int] = [q]
    steps: list[Step] = []
    stack = [iter(out(q))]
    budget = _WORK_PER_SEQUENCE * max_sequences
    while stack:
        step = next(stack[-1], None)
        if step is None:
            stack.pop()
            del on_path[path.pop()]
            if steps:
                steps.pop()
            continue
        budget -= 1
        if budget < 0:
            raise TooManySequences(
                f"the search for reach-avoid sequences from state {q} took more than "
                f"{_WORK_PER_SEQUENCE * max_sequences} steps; raise max_sequences or "
                "restrict letters")
        j = on_path.get(step.target)
        if j is not None:
            loop = (*steps[j:], step)
            if any(s.accepting for s in loop):
                yield ReachAvoid(tuple(steps[:j]), loop)
            continue
        on_path[step.target] = len(path)
        path.append(step.target)
        steps.append(step)
        stack.append(iter(out(step.target)))


def _prune(found: Iterable[ReachAvoid]) -> list[ReachAvoid]:
    """Shortest first; drop repeats of the same steps and sequences dominated by another."""
    ordered = sorted(found, key=lambda s: (len(s), len(s.prefix)))
    seen: set = set()
    kept: list[ReachAvoid] = []
    for s in ordered:
        key = _labels(s)
        if key in seen or any(_dominates(k, s) for k in kept):
            continue
        seen.add(key)
        kept.append(s)
    return kept


def greedy_reach_avoid(ldba: LDBA, q: int | None = None, letters: Letters = None, *,
                       max_steps: int = 32, epsilon: bool = True) -> ReachAvoid | None:
    """One reach-avoid sequence from ``q`` (for states whose sequences are too many to
    enumerate): each step the one nearest to a state with an accepting self-loop, which is
    then the loop (where the LDBA has none, nearest to an accepting edge), with ε-steps only
    if ``epsilon``; None when none is found within ``max_steps`` steps."""
    if not isinstance(ldba, LDBA):
        raise TypeError(f"greedy_reach_avoid expects an LDBA, got {type(ldba).__name__}")
    q = ldba.initial if q is None else q
    allowed = _restriction(ldba, letters)
    out = {u: [s for s in _options(ldba, u, allowed) if epsilon or not s.epsilon]
           for u in ldba.states}
    stay = {u: s for u in ldba.states for s in out[u]
            if s.accepting and s.target == u and not s.epsilon}
    dist = [0.0 if u in stay else float("inf") for u in ldba.states]

    def cost(s: Step) -> float:
        if s.accepting and not stay:
            return 1.0
        return (0.0 if s.epsilon else 1.0) + dist[s.target]

    changed = True
    while changed:  # Bellman-Ford relaxation of the distances
        changed = False
        for u in ldba.states:
            best = min([dist[u], *(cost(s) for s in out[u] if s.target != u)])
            if best < dist[u]:
                dist[u], changed = best, True
    seen = {q: 0}
    steps: list[Step] = []
    u = q
    while len(steps) < max_steps:
        if u in stay:
            return ReachAvoid(tuple(steps), (stay[u],))
        options = [s for s in out[u] if s.target != u or s.accepting]
        step = min(options, key=lambda s: (cost(s), s.epsilon, s.target), default=None)
        if step is None or cost(step) == float("inf"):
            return None
        steps.append(step)
        if step.target in seen and any(s.accepting for s in steps[seen[step.target]:]):
            j = seen[step.target]
            return ReachAvoid(tuple(steps[:j]), tuple(steps[j:]))
        seen[step.target] = len(steps)
        u = step.target
    return None
