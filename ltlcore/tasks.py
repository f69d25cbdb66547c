"""The paper's task spaces (Appendix B.1) as seeded samplers, exact task counts and presets.

Samplers are frozen dataclasses (picklable) with ``sample(rng) -> Formula`` (the
``TaskSampler`` protocol, which any other task source may follow too); ``rng`` is an
int seed, a ``random.Random`` or a numpy ``Generator``/``RandomState`` (duck-typed, numpy
is never imported here). ``count(convention)`` is computed combinatorially, never by
sampling; see docs/ltlcore.md for the conventions.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from math import comb, factorial, perm
from typing import Any, Protocol, runtime_checkable

from .formula import Always, And, Atom, Eventually, Formula, Implies, Not, Op, Or, Until, rebuild
from .parser import as_formula

__all__ = [
    "LETTERS", "CONVENTIONS", "PRESETS", "PartiallyOrdered", "Avoidance", "FixedTasks",
    "Recurrence", "Persistence", "Response", "RECURRENCE_KINDS",
    "preset", "preset_names", "canonical", "TaskSpecError", "TaskSampler",
]

LETTERS: tuple[str, ...] = tuple("abcdefghijkl")
CONVENTIONS = ("syntax", "commutative", "set")


class TaskSpecError(ValueError):
    """A task distribution asked for with bad parameters (unknown preset, bad propositions...)."""


@runtime_checkable
class TaskSampler(Protocol):
    """A source of tasks: ``sample(rng)`` draws one formula.

    ``rng`` is an int seed, a ``random.Random`` or a numpy ``Generator``/``RandomState``. The
    samplers here also have ``propositions`` (the atoms their tasks may use) and ``count``;
    a task source needs neither.
    """

    def sample(self, rng: Any) -> Formula:
        """One task drawn with ``rng``."""
        ...


# --------------------------------------------------------------------------- random numbers
class _Rng:
    """Uniform view of the random sources we accept: ``randint``, ``random``, ``sample``."""

    __slots__ = ("_src", "_numpy")

    def __init__(self, source: Any) -> None:
        if isinstance(source, bool):
            raise TypeError("rng must be an int seed, random.Random or numpy Generator, not bool")
        if isinstance(source, int):
            source = random.Random(source)
        if isinstance(source, random.Random):
            self._numpy = None
        elif hasattr(source, "integers") and hasattr(source, "choice"):
            self._numpy = "generator"
        elif hasattr(source, "random_sample") and hasattr(source, "randint"):
            self._numpy = "randomstate"
        else:
            raise TypeError(
                "rng must be an int seed, a random.Random or a numpy Generator/RandomState, "
                f"got {type(source).__name__}"
            )
        self._src = source

    def randint(self, low: int, high: int) -> int:
        """Uniform integer in ``[low, high]`` (both inclusive)."""
        if self._numpy == "generator":
            return int(self._src.integers(low, high + 1))
        if self._numpy == "randomstate":
            return int(self._src.randint(low, high + 1))
        return self._src.randint(low, high)

    def random(self) -> float:
        """Uniform float in ``[0, 1)``."""
        if self._numpy == "randomstate":
            return float(self._src.random_sample())
        return float(self._src.random())

    def sample(self, population: Sequence[str], k: int) -> list[str]:
        """``k`` distinct elements of ``population`` in random order."""
        if self._numpy is None:
            return self._src.sample(population, k)
        picks = self._src.choice(len(population), size=k, replace=False)
        return [population[int(i)] for i in picks]


def as_rng(rng: Any) -> _Rng:
    """Wrap a seed / ``random.Random`` / numpy generator for the samplers."""
    return rng if isinstance(rng, _Rng) else _Rng(rng)


# --------------------------------------------------------------------------- validation
def _propositions(props: Iterable[str]) -> tuple[str, ...]:
    """Validate a proposition list: non-empty, distinct, non-empty strings."""
    if isinstance(props, str):
        props = [p.strip() for p in props.split(",") if p.strip()]
    out = tuple(props)
    if not out:
        raise TaskSpecError("propositions must be a non-empty list of names")
    for p in out:
        if not isinstance(p, str) or not p:
            raise TaskSpecError(f"propositions must be non-empty strings, got {p!r}")
    if len(set(out)) != len(out):
        dup = sorted({p for p in out if out.count(p) > 1})
        raise TaskSpecError(f"propositions must be distinct, repeated: {', '.join(dup)}")
    return out


def _range(label: str, low: int, high: int) -> None:
    """Check ``1 <= low <= high`` for an integer parameter range."""
    for v in (low, high):
        if isinstance(v, bool) or not isinstance(v, int):
            raise TypeError(f"{label} bounds must be ints, got {v!r}")
    if not 1 <= low <= high:
        raise TaskSpecError(f"{label} range must satisfy 1 <= min <= max, got {low}..{high}")


def _convention(convention: str) -> str:
    """Validate a counting convention name."""
    if convention not in CONVENTIONS:
        raise TaskSpecError(
            f"unknown counting convention {convention!r}; valid: {', '.join(CONVENTIONS)}"
        )
    return convention


def _set_attr(obj: object, name: str, value: object) -> None:
    object.__setattr__(obj, name, value)


# --------------------------------------------------------------------------- Partially-Ordered
@dataclass(frozen=True)
class PartiallyOrdered:
    """Partially-Ordered Tasks: a conjunction of sequences ``F(term & F(term & ... F term))``.

    A term is one proposition, or with ``disjunction_probability`` a disjunction of two
    distinct ones; consecutive terms of a sequence share no proposition.
    """

    propositions: tuple[str, ...] = LETTERS
    min_depth: int = 1
    max_depth: int = 5
    min_conjuncts: int = 1
    max_conjuncts: int = 4
    disjunction_probability: float = 0.25

    def __post_init__(self) -> None:
        _set_attr(self, "propositions", _propositions(self.propositions))
        _range("depth", self.min_depth, self.max_depth)
        _range("conjuncts", self.min_conjuncts, self.max_conjuncts)
        p = self.disjunction_probability
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0.0 <= p <= 1.0:
            raise TaskSpecError(f"disjunction_probability must be a number in [0, 1], got {p!r}")
        if self.max_depth >= 2 and len(self.propositions) < 3:
            raise TaskSpecError(
                "partially-ordered sequences of depth >= 2 need at least 3 propositions "
                f"(consecutive terms share none), got {len(self.propositions)}"
            )

    def sample(self, rng: Any) -> Formula:
        """One task: ``min..max`` conjuncts, each a sequence of ``min..max`` terms."""
        r = as_rng(rng)
        k = r.randint(self.min_conjuncts, self.max_conjuncts)
        return And(*[self._sequence(r) for _ in range(k)])

    __call__ = sample

    def _sequence(self, r: _Rng) -> Formula:
        """``F(t1 & F(t2 & ... F(tn)))`` with consecutive terms over disjoint propositions."""
        depth = r.randint(self.min_depth, self.max_depth)
        terms: list[Formula] = []
        previous: Sequence[str] = ()
        for _ in range(depth):
            pool = [p for p in self.propositions if p not in previous]
            if len(pool) >= 2 and r.random() < self.disjunction_probability:
                previous = r.sample(pool, 2)
                terms.append(Or(Atom(previous[0]), Atom(previous[1])))
            else:
                previous = r.sample(pool, 1)
                terms.append(Atom(previous[0]))
        task = Eventually(terms[-1])
        for term in reversed(terms[:-1]):
            task = Eventually(And(term, task))
        return task

    def sequence_counts(self, ordered: bool = True) -> list[int]:
        """Number of distinct sequences of each depth ``1..max_depth`` (index 0 is depth 1).

        ``ordered``: ``a | b`` and ``b | a`` count as two terms (as sampled) or one.
        """
        n, prob = len(self.propositions), self.disjunction_probability

        def singles(m: int) -> int:
            return m if (prob < 1 or m < 2) else 0

        def pairs(m: int) -> int:
            if prob <= 0 or m < 2:
                return 0
            return m * (m - 1) if ordered else m * (m - 1) // 2

        # DP on the size of the last term (it decides how many propositions stay allowed)
        end1, end2 = singles(n), pairs(n)
        counts = [end1 + end2]
        for _ in range(1, self.max_depth):
            end1, end2 = (end1 * singles(n - 1) + end2 * singles(n - 2),
                          end1 * pairs(n - 1) + end2 * pairs(n - 2))
            counts.append(end1 + end2)
        return counts

    def count(self, convention: str = "syntax") -> int:
        """Exact number of distinct formulas this sampler can produce (see docs/ltlcore.md)."""
        convention = _convention(convention)
        per_depth = self.sequence_counts(ordered=convention == "syntax")
        s = sum(per_depth[self.min_depth - 1:self.max_depth])
        ks = range(self.min_conjuncts, self.max_conjuncts + 1)
        if convention == "syntax":
            return sum(s ** k for k in ks)
        if convention == "commutative":
            return sum(comb(s + k - 1, k) for k in ks)  # multisets of k sequences
        # "set": duplicates merge, so any set of 1..max_conjuncts distinct sequences
        return sum(comb(s, j) for j in range(1, self.max_conjuncts + 1))


# --------------------------------------------------------------------------- Avoidance
@dataclass(frozen=True)
class Avoidance:
    """Avoidance Tasks: a conjunction of ``!p1 U (q1 & (!p2 U (q2 & ... !pn U qn)))``.

    No proposition occurs twice in a task, so a task needs ``2 * total depth`` propositions.
    """

    propositions: tuple[str, ...] = LETTERS
    min_depth: int = 1
    max_depth: int = 3
    min_conjuncts: int = 1
    max_conjuncts: int = 2

    def __post_init__(self) -> None:
        _set_attr(self, "propositions", _propositions(self.propositions))
        _range("depth", self.min_depth, self.max_depth)
        _range("conjuncts", self.min_conjuncts, self.max_conjuncts)
        need = 2 * self.max_depth * self.max_conjuncts
        if need > len(self.propositions):
            raise TaskSpecError(
                f"avoidance tasks with up to {self.max_conjuncts} conjunct(s) of depth up to "
                f"{self.max_depth} use up to {need} distinct propositions (2 per level, none "
                f"repeated), but only {len(self.propositions)} were given"
            )

    def sample(self, rng: Any) -> Formula:
        """One task: ``min..max`` conjuncts of ``min..max`` levels over fresh propositions."""
        r = as_rng(rng)
        k = r.randint(self.min_conjuncts, self.max_conjuncts)
        depths = [r.randint(self.min_depth, self.max_depth) for _ in range(k)]
        props = iter(r.sample(self.propositions, 2 * sum(depths)))
        return And(*[self._sequence(props, d) for d in depths])

    __call__ = sample

    @staticmethod
    def _sequence(props: Iterable[str], depth: int) -> Formula:
        """``!p U (q & ...)`` of ``depth`` levels, outermost level first from ``props``."""
        it = iter(props)
        levels = [(Atom(next(it)), Atom(next(it))) for _ in range(depth)]
        avoid, goal = levels[-1]
        task = Until(Not(avoid), goal)
        for avoid, goal in reversed(levels[:-1]):
            task = Until(Not(avoid), And(goal, task))
        return task

    def count(self, convention: str = "syntax") -> int:
        """Exact number of distinct formulas this sampler can produce (see docs/ltlcore.md)."""
        convention = _convention(convention)
        n = len(self.propositions)
        total = 0
        for k in range(self.min_conjuncts, self.max_conjuncts + 1):
            depth_sums = _compositions(k, self.min_depth, self.max_depth)
            ordered = sum(ways * perm(n, 2 * levels) for levels, ways in depth_sums.items())
            # conjuncts use disjoint propositions, so they are pairwise distinct:
            # each unordered conjunction arises from exactly k! orders
            total += ordered if convention == "syntax" else ordered // factorial(k)
        return total


def _compositions_of(k: int, sizes: Sequence[int]) -> dict[int, int]:
    """``{total: number of ordered k-tuples drawn from sizes (with repeats) summing to it}``."""
    ways = {0: 1}
    for _ in range(k):
        step: dict[int, int] = {}
        for total, w in ways.items():
            for d in sizes:
                step[total + d] = step.get(total + d, 0) + w
        ways = step
    return ways


def _compositions(k: int, low: int, high: int) -> dict[int, int]:
    """``{total: number of ordered k-tuples in [low, high]^k summing to total}``."""
    return _compositions_of(k, range(low, high + 1))


# --------------------------------------------------------------------------- infinite horizon
RECURRENCE_KINDS = ("reach", "sequence", "reach-avoid")
"""What a recurrence conjunct repeats: ``G F a``, ``G F (a & F b)`` or ``G F (!a U b)``."""
_KIND_LETTERS = {"reach": 1, "sequence": 2, "reach-avoid": 2}


def _safety(props: Sequence[str]) -> Formula:
    """``G !(a | b | ...)`` over ``props``: never touch any of them."""
    return Always(Not(Or(*(Atom(p) for p in props))))


def _check_letters(what: str, need: int, props: tuple[str, ...]) -> None:
    """A TaskSpecError when a task may need more distinct propositions than there are."""
    if need > len(props):
        raise TaskSpecError(f"{what} use up to {need} distinct propositions (none repeated), "
                            f"but only {len(props)} were given")


def _safety_range(low: int, high: int) -> None:
    """Check ``0 <= low <= high`` for the number of safety letters."""
    if not 0 <= low <= high:
        raise TaskSpecError(f"safety: need 0 <= min <= max, got {low}..{high}")


def _draw_safety(r: _Rng, low: int, high: int, pool: list[str]) -> Formula | None:
    """A safety constraint over ``low..high`` letters taken from ``pool`` (None for none)."""
    n = r.randint(low, high)
    if not n:
        return None
    avoid, pool[:] = pool[:n], pool[n:]
    return _safety(avoid)


@dataclass(frozen=True)
class Recurrence:
    """Recurrence tasks: ``G F`` of ``min..max_conjuncts`` sub-tasks, each of a kind drawn
    from ``kinds`` (``RECURRENCE_KINDS``), conjoined with a safety constraint ``G !(s1 | ...)``
    over ``min..max_safety`` other propositions. No proposition occurs twice in a task.

    Never co-safe: progression never reaches true, so these tasks need the automaton-tracked
    reward (one per accepting visit), not the co-safe rule.
    """

    propositions: tuple[str, ...] = LETTERS
    min_conjuncts: int = 1
    max_conjuncts: int = 2
    kinds: tuple[str, ...] = RECURRENCE_KINDS
    min_safety: int = 0
    max_safety: int = 0

    def __post_init__(self) -> None:
        _set_attr(self, "propositions", _propositions(self.propositions))
        _range("conjuncts", self.min_conjuncts, self.max_conjuncts)
        kinds = tuple(self.kinds)
        bad = [k for k in kinds if k not in RECURRENCE_KINDS]
        if not kinds or bad:
            raise TaskSpecError(f"recurrence kinds must be some of {list(RECURRENCE_KINDS)}, "
                                f"got {list(kinds)}")
        _set_attr(self, "kinds", kinds)
        _safety_range(self.min_safety, self.max_safety)
        widest = max(_KIND_LETTERS[k] for k in kinds)
        _check_letters(f"recurrence tasks with up to {self.max_conjuncts} conjunct(s) and "
                       f"{self.max_safety} safety letter(s)",
                       widest * self.max_conjuncts + self.max_safety, self.propositions)

    def sample(self, rng: Any) -> Formula:
        """One task: the recurring conjuncts, then the safety constraint, over fresh letters."""
        r = as_rng(rng)
        k = r.randint(self.min_conjuncts, self.max_conjuncts)
        kinds = [self.kinds[r.randint(0, len(self.kinds) - 1)] for _ in range(k)]
        need = sum(_KIND_LETTERS[kind] for kind in kinds) + self.max_safety
        pool = r.sample(self.propositions, need)
        parts: list[Formula] = []
        for kind in kinds:
            n = _KIND_LETTERS[kind]
            letters, pool = [Atom(p) for p in pool[:n]], pool[n:]
            if kind == "reach":
                body = letters[0]
            elif kind == "sequence":
                body = And(letters[0], Eventually(letters[1]))
            else:
                body = Until(Not(letters[0]), letters[1])
            parts.append(Always(Eventually(body)))
        safety = _draw_safety(r, self.min_safety, self.max_safety, pool)
        return And(*parts, *([safety] if safety is not None else []))

    __call__ = sample

    def count(self, convention: str = "syntax") -> int:
        """Exact number of distinct formulas this sampler can produce (see docs/ltlcore.md):
        conjuncts over disjoint letters are pairwise distinct, so modulo ``&``/``|`` order each
        task arises from ``k!`` conjunct orders and ``s!`` orders of its safety letters."""
        convention = _convention(convention)
        n, total = len(self.propositions), 0
        for k in range(self.min_conjuncts, self.max_conjuncts + 1):
            letters = _compositions_of(k, [_KIND_LETTERS[kind] for kind in self.kinds])
            for used, ways in letters.items():
                for safe in range(self.min_safety, self.max_safety + 1):
                    trees = ways * perm(n, used + safe)
                    total += trees if convention == "syntax" else \
                        trees // (factorial(k) * factorial(safe))
        return total


@dataclass(frozen=True)
class Persistence:
    """Persistence tasks: ``F G (a | ...)``, eventually stay among ``min..max_targets``
    propositions for good, conjoined with a safety constraint over ``min..max_safety`` others.
    """

    propositions: tuple[str, ...] = LETTERS
    min_targets: int = 1
    max_targets: int = 1
    min_safety: int = 0
    max_safety: int = 0

    def __post_init__(self) -> None:
        _set_attr(self, "propositions", _propositions(self.propositions))
        _range("targets", self.min_targets, self.max_targets)
        _safety_range(self.min_safety, self.max_safety)
        _check_letters(f"persistence tasks with up to {self.max_targets} target(s) and "
                       f"{self.max_safety} safety letter(s)",
                       self.max_targets + self.max_safety, self.propositions)

    def sample(self, rng: Any) -> Formula:
        """One task: the targets to stay among, then the safety constraint."""
        r = as_rng(rng)
        n = r.randint(self.min_targets, self.max_targets)
        pool = r.sample(self.propositions, n + self.max_safety)
        stay = Eventually(Always(Or(*(Atom(p) for p in pool[:n]))))
        safety = _draw_safety(r, self.min_safety, self.max_safety, pool[n:])
        return stay if safety is None else And(stay, safety)

    __call__ = sample

    def count(self, convention: str = "syntax") -> int:
        """Exact number of distinct formulas this sampler can produce (see docs/ltlcore.md)."""
        convention = _convention(convention)
        n, total = len(self.propositions), 0
        for t in range(self.min_targets, self.max_targets + 1):
            for safe in range(self.min_safety, self.max_safety + 1):
                trees = perm(n, t + safe)
                total += trees if convention == "syntax" else \
                    trees // (factorial(t) * factorial(safe))
        return total


@dataclass(frozen=True)
class Response:
    """Response tasks: ``min..max_conjuncts`` obligations ``G (x -> F y)`` over fresh letters:
    whenever ``x`` happens, ``y`` must follow. Each may be met vacuously, by never seeing ``x``.
    """

    propositions: tuple[str, ...] = LETTERS
    min_conjuncts: int = 1
    max_conjuncts: int = 2

    def __post_init__(self) -> None:
        _set_attr(self, "propositions", _propositions(self.propositions))
        _range("conjuncts", self.min_conjuncts, self.max_conjuncts)
        _check_letters(f"response tasks with up to {self.max_conjuncts} conjunct(s)",
                       2 * self.max_conjuncts, self.propositions)

    def sample(self, rng: Any) -> Formula:
        """One task: the obligations, each over two fresh letters."""
        r = as_rng(rng)
        k = r.randint(self.min_conjuncts, self.max_conjuncts)
        pool = [Atom(p) for p in r.sample(self.propositions, 2 * k)]
        return And(*(Always(Implies(pool[2 * i], Eventually(pool[2 * i + 1])))
                     for i in range(k)))

    __call__ = sample

    def count(self, convention: str = "syntax") -> int:
        """Exact number of distinct formulas this sampler can produce (see docs/ltlcore.md)."""
        convention = _convention(convention)
        n = len(self.propositions)
        return sum(perm(n, 2 * k) // (1 if convention == "syntax" else factorial(k))
                   for k in range(self.min_conjuncts, self.max_conjuncts + 1))


# --------------------------------------------------------------------------- fixed lists
@dataclass(frozen=True)
class FixedTasks:
    """Uniform choice from a given list of formulas (or formula strings)."""

    formulas: tuple[Formula, ...]  # strings and lists are accepted and converted
    propositions: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        items = tuple(self.formulas)
        if not items:
            raise TaskSpecError("FixedTasks needs at least one formula")
        parsed = tuple(as_formula(f) for f in items)
        _set_attr(self, "formulas", parsed)
        if not self.propositions:
            atoms = sorted(set().union(*(f.atoms for f in parsed)))
            _set_attr(self, "propositions", tuple(atoms))
        else:
            _set_attr(self, "propositions", _propositions(self.propositions))

    def sample(self, rng: Any) -> Formula:
        """One of the formulas, uniformly (by position in the list)."""
        return self.formulas[as_rng(rng).randint(0, len(self.formulas) - 1)]

    __call__ = sample

    def count(self, convention: str = "syntax") -> int:
        """Number of distinct formulas in the list under ``convention``."""
        convention = _convention(convention)
        if convention == "syntax":
            return len(set(self.formulas))
        return len({canonical(f, dedupe=convention == "set") for f in self.formulas})


def canonical(f: Formula, dedupe: bool = False) -> Formula:
    """``f`` with the operands of every ``&``/``|`` sorted (and de-duplicated if ``dedupe``):
    the representative of ``f`` modulo commutativity (and idempotence) of ``&`` and ``|``."""

    def step(node: Formula, kids: tuple[Formula, ...]) -> Formula:
        if node.op is Op.AND or node.op is Op.OR:
            ordered = sorted(set(kids) if dedupe else kids, key=Formula.sort_key)
            return (And if node.op is Op.AND else Or)(*ordered)
        return rebuild(node, kids)

    return f.fold(step)


# --------------------------------------------------------------------------- presets
def _po(**kw: int) -> Callable[[tuple[str, ...]], PartiallyOrdered]:
    return lambda props: PartiallyOrdered(props, **kw)


def _av(**kw: int) -> Callable[[tuple[str, ...]], Avoidance]:
    return lambda props: Avoidance(props, **kw)


PRESETS: dict[str, tuple[str, Callable[[tuple[str, ...]], Any]]] = {
    "partially-ordered": (
        "LetterWorld training: 1-4 sequences of depth 1-5",
        _po(min_depth=1, max_depth=5, min_conjuncts=1, max_conjuncts=4)),
    "avoidance": (
        "LetterWorld training: 1-2 sequences of depth 1-3",
        _av(min_depth=1, max_depth=3, min_conjuncts=1, max_conjuncts=2)),
    "partially-ordered-depth": (
        "generalization, larger depth: 2-4 sequences of depth 15",
        _po(min_depth=15, max_depth=15, min_conjuncts=2, max_conjuncts=4)),
    "partially-ordered-conjuncts": (
        "generalization, more conjuncts: 12 sequences of depth 3-5",
        _po(min_depth=3, max_depth=5, min_conjuncts=12, max_conjuncts=12)),
    "avoidance-depth": (
        "generalization, larger depth: 1 sequence of depth 6",
        _av(min_depth=6, max_depth=6, min_conjuncts=1, max_conjuncts=1)),
    "avoidance-conjuncts": (
        "generalization, more conjuncts: 3 sequences of depth 2",
        _av(min_depth=2, max_depth=2, min_conjuncts=3, max_conjuncts=3)),
    "zones-avoidance": (
        "ZoneEnv reduced avoidance: 1 sequence of depth 1-2",
        _av(min_depth=1, max_depth=2, min_conjuncts=1, max_conjuncts=1)),
    "recurrence": (
        "infinite horizon: G F of 1-3 reach, sequence or reach-avoid sub-tasks",
        lambda props: Recurrence(props, 1, 3)),
    "recurrence-safety": (
        "infinite horizon: G F of 1-2 sub-tasks, never touching 1-2 other letters",
        lambda props: Recurrence(props, 1, 2, min_safety=1, max_safety=2)),
    "persistence": (
        "infinite horizon: F G of one letter (or either of two), avoiding 0-1 other",
        lambda props: Persistence(props, 1, 2, 0, 1)),
    "response": (
        "infinite horizon: 1-2 obligations G (x -> F y)",
        lambda props: Response(props, 1, 2)),
    "zones-recurrence": (
        "ZoneEnv infinite horizon: G F of 1-2 reach or sequence sub-tasks",
        lambda props: Recurrence(props, 1, 2, kinds=("reach", "sequence"))),
    "zones-persistence": (
        "ZoneEnv infinite horizon: F G of one colour, avoiding 0-1 other",
        lambda props: Persistence(props, 1, 1, 0, 1)),
}


def preset_names() -> list[str]:
    """Names accepted by :func:`preset` (LTL2Action-style ``Eventually_a_b_c_d`` /
    ``Until_a_b_c_d`` names are accepted too)."""
    return list(PRESETS)


def preset(name: str, propositions: Iterable[str] | None = None) -> Any:
    """The sampler for a named distribution of the paper, over ``propositions`` (a..l)."""
    props = LETTERS if propositions is None else _propositions(propositions)
    if name in PRESETS:
        return PRESETS[name][1](props)
    legacy = _legacy(name, props)
    if legacy is not None:
        return legacy
    raise TaskSpecError(
        f"unknown task preset {name!r}; valid: {', '.join(PRESETS)} "
        "(or LTL2Action-style Eventually_<mindepth>_<maxdepth>_<minconj>_<maxconj> / Until_...)"
    )


def _legacy(name: str, props: tuple[str, ...]) -> Any:
    """LTL2Action's sampler ids, e.g. ``Eventually_1_5_1_4`` or ``Until_1_3_1_2``."""
    parts = name.split("_")
    if len(parts) != 5 or parts[0] not in ("Eventually", "Until") or not all(
        p.isdigit() for p in parts[1:]
    ):
        return None
    lo_d, hi_d, lo_c, hi_c = (int(p) for p in parts[1:])
    cls = PartiallyOrdered if parts[0] == "Eventually" else Avoidance
    return cls(props, lo_d, hi_d, lo_c, hi_c)
