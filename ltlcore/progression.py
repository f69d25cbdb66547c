"""Bacchus–Kabanza LTL progression over the whole language, memoized for RL hot loops.

``progress(f, sigma)`` rewrites ``f`` into what the rest of the word must satisfy after a
step labelled ``sigma``: for every infinite word ``sigma·w``, ``sigma·w ⊨ f`` iff
``w ⊨ progress(f, sigma)``.
Results are built bottom-up with the simplifier's smart constructor, so they are already in
``ltlcore.simplify`` normal form; a miss also caches the progressions of the subformulas.

The cache is keyed by the formula and the assignment restricted to the formula's atoms,
so the common step "nothing relevant happened" is one dict lookup. Memory is bounded:
once more than ``maxsize`` results are stored, the oldest formulas' entries are dropped
until half remain. See docs/ltlcore.md for the rule table and the cache design.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any, NamedTuple

from . import simplifier as _simplifier
from .formula import (
    FALSE,
    TRUE,
    And,
    Formula,
    Iff,
    Implies,
    Not,
    Op,
    Or,
    Xor,
)
from .semantics import as_assignment

__all__ = ["CacheInfo", "Progressor", "progress", "progress_trace", "progress_raw"]

_EMPTY: frozenset[str] = frozenset()
# id(f) -> (f.atoms, {restricted assignment: result}, f); holding f keeps id(f) valid
_Table = dict[int, tuple[frozenset[str], dict[frozenset[str], Formula], Formula]]


# Enum attribute access costs ~150 ns in CPython 3.11; the hot code compares module globals.
_AP, _TRUE_OP, _FALSE_OP, _NOT, _AND, _OR = Op.AP, Op.TRUE, Op.FALSE, Op.NOT, Op.AND, Op.OR
_X, _XS, _F, _G, _XOR, _IMPLIES, _IFF = (
    Op.NEXT, Op.STRONG_NEXT, Op.EVENTUALLY, Op.ALWAYS, Op.XOR, Op.IMPLIES, Op.IFF
)
_U, _R, _W, _M = Op.UNTIL, Op.RELEASE, Op.WEAK_UNTIL, Op.STRONG_RELEASE


# --- constant-folding constructors ----------------------------------------------------


def _not(x: Formula) -> Formula:
    """``!x`` with ``!1 = 0``, ``!0 = 1`` and ``!!y = y``."""
    if x is TRUE:
        return FALSE
    if x is FALSE:
        return TRUE
    if x.op is _NOT:
        return x.children[0]
    return Not(x)


def _junction(items: Iterable[Formula], op: Op, unit: Formula, zero: Formula) -> Formula:
    """n-ary ``&``/``|``: drop units, stop at the zero, flatten, dedupe, fold ``y ∘ !y``."""
    out: list[Formula] = []
    seen: set[int] = set()
    for x in items:
        if x is zero:
            return zero
        if x is unit:
            continue
        for y in x.children if x.op is op else (x,):
            if id(y) not in seen:
                seen.add(id(y))
                out.append(y)
    if not out:
        return unit
    if len(out) == 1:
        return out[0]
    for y in out:
        if y.op is _NOT and id(y.children[0]) in seen:
            return zero
    return (And if op is _AND else Or)(out)


def _and2(x: Formula, y: Formula) -> Formula:
    """Binary ``x & y`` with the same folding as :func:`_junction`."""
    if x is FALSE or y is FALSE:
        return FALSE
    if x is TRUE:
        return y
    if y is TRUE or x is y:
        return x
    return _junction((x, y), _AND, TRUE, FALSE)


def _or2(x: Formula, y: Formula) -> Formula:
    """Binary ``x | y`` with the same folding as :func:`_junction`."""
    if x is TRUE or y is TRUE:
        return TRUE
    if x is FALSE:
        return y
    if y is FALSE or x is y:
        return x
    return _junction((x, y), _OR, FALSE, TRUE)


def _xor(x: Formula, y: Formula) -> Formula:
    if x is FALSE:
        return y
    if y is FALSE:
        return x
    if x is TRUE:
        return _not(y)
    if y is TRUE:
        return _not(x)
    return FALSE if x is y else Xor(x, y)


def _implies(x: Formula, y: Formula) -> Formula:
    if x is TRUE:
        return y
    if x is FALSE or y is TRUE or x is y:
        return TRUE
    if y is FALSE:
        return _not(x)
    return Implies(x, y)


def _iff(x: Formula, y: Formula) -> Formula:
    if x is TRUE:
        return y
    if y is TRUE:
        return x
    if x is FALSE:
        return _not(y)
    if y is FALSE:
        return _not(x)
    return TRUE if x is y else Iff(x, y)


# --- one progression step ---------------------------------------------------------------


def _step(node: Formula, k: list[Formula]) -> Formula:
    """Progress ``node`` given its children's progressions ``k`` (Definition 3.1, extended)."""
    op = node.op
    if op is _AND:
        return _junction(k, _AND, TRUE, FALSE) if len(k) > 2 else _and2(k[0], k[1])
    if op is _OR:
        return _junction(k, _OR, FALSE, TRUE) if len(k) > 2 else _or2(k[0], k[1])
    if op is _F:  # F a = a | X F a
        return _or2(k[0], node)
    if op is _U or op is _W:  # b | (a & X(a U b))
        return _or2(k[1], _and2(k[0], node))
    if op is _NOT:
        return _not(k[0])
    if op is _G:  # G a = a & X G a
        return _and2(k[0], node)
    if op is _R or op is _M:  # b & (a | X(a R b))
        return _and2(k[1], _or2(k[0], node))
    if op is _XOR:
        return _xor(k[0], k[1])
    if op is _IMPLIES:
        return _implies(k[0], k[1])
    if op is _IFF:
        return _iff(k[0], k[1])
    raise ValueError(f"unknown operator {op!r}")  # pragma: no cover - Op is closed


def progress_raw(f: Formula, letter: frozenset[str]) -> Formula:
    """Progression with constant folding only (no simplifier, no cache); iterative.

    Each distinct subformula is progressed once; operands of ``X``/``X[!]`` are not visited.
    """
    done: dict[int, Formula] = {}
    stack: list[tuple[Formula, bool]] = [(f, False)]
    push, pop = stack.append, stack.pop
    while stack:
        node, ready = pop()
        nid = id(node)
        if nid in done:
            continue
        op = node.op
        if ready:
            done[nid] = _step(node, [done[id(c)] for c in node.children])
        elif op is _AP:
            done[nid] = TRUE if node.name in letter else FALSE
        elif op is _X or op is _XS:  # on infinite words X[!] = X
            done[nid] = node.children[0]
        elif op is _TRUE_OP or op is _FALSE_OP:
            done[nid] = node
        else:
            push((node, True))
            for c in node.children:
                if id(c) not in done:
                    push((c, False))
    return done[id(f)]


# --- progression that builds normal forms bottom-up ------------------------------------

_NORM = _simplifier.normalizer()


def _conj(x: Formula, y: Formula) -> Formula:
    """Normal ``x & y`` for normal operands (constants folded without the simplifier)."""
    if x is FALSE or y is FALSE:
        return FALSE
    if x is TRUE:
        return y
    if y is TRUE or x is y:
        return x
    return _NORM(_AND, (x, y))


def _disj(x: Formula, y: Formula) -> Formula:
    """Normal ``x | y`` for normal operands (constants folded without the simplifier)."""
    if x is TRUE or y is TRUE:
        return TRUE
    if x is FALSE:
        return y
    if y is FALSE or x is y:
        return x
    return _NORM(_OR, (x, y))


def _junction_normal(node: Formula, k: list[Formula], unit: Formula, zero: Formula) -> Formula:
    """Normal ``&``/``|`` of the progressed operands ``k`` of the normal ``node``."""
    kept: list[Formula] = []
    changed = False
    for x, c in zip(k, node.children):
        if x is zero:
            return zero
        if x is not c:
            changed = True
        if x is not unit:
            kept.append(x)
    if not changed:
        return node
    if not kept:
        return unit
    if len(kept) == 1:
        return kept[0]
    return _NORM(node.op, tuple(kept))


def _step_normal(node: Formula, k: list[Formula]) -> Formula:
    """Like :func:`_step`, for a normal ``node`` with normal ``k``: the result is normal."""
    op = node.op
    if op is _AND:
        return _junction_normal(node, k, TRUE, FALSE)
    if op is _OR:
        return _junction_normal(node, k, FALSE, TRUE)
    if op is _F:
        return _disj(k[0], node)
    if op is _U or op is _W:
        return _disj(k[1], _conj(k[0], node))
    if op is _G:
        return _conj(k[0], node)
    if op is _R or op is _M:
        return _conj(k[1], _disj(k[0], node))
    x, y = k[0], k[1] if len(k) > 1 else None
    if op is _NOT:
        folded = _not(x)
    elif y is None:  # pragma: no cover - the operators left are binary
        raise ValueError(f"operator {op!r} needs two operands")
    elif op is _XOR:
        folded = _xor(x, y)
    elif op is _IMPLIES:
        folded = _implies(x, y)
    elif op is _IFF:
        folded = _iff(x, y)
    else:  # pragma: no cover - Op is closed
        raise ValueError(f"unknown operator {op!r}")
    if folded.is_constant or folded is x or folded is y:
        return folded
    return _NORM(op, (x,) if y is None else (x, y))


_UNCACHED: dict = {}  # marks a stack entry whose result is not stored (never written to)


def progress_normal(f: Formula, letter: frozenset[str]) -> Formula:
    """``simplify(f)`` progressed through ``letter``, simplified while it is built.

    Every node of a normal formula is normal, so each progressed node is normalized by the
    simplifier's smart constructor over already-normal operands (rules at that node only);
    the result is a fixpoint of ``simplify``. Iterative, like :func:`progress_raw`.
    """
    return _progress_normal(f, letter, None)[0]


def _progress_normal(f: Formula, letter: frozenset[str],
                     table: _Table | None) -> tuple[Formula, int]:
    """:func:`progress_normal` and the number of results it stored in ``table``.

    With ``table`` (a :class:`Progressor`'s cache) the progression of every subformula is
    looked up there first and stored there afterwards, so the unchanged parts of a
    progressed task cost one lookup on the next step. Iterative (any depth).
    """
    f = _simplifier.simplify(f)
    if table is None:
        table = {}
    op = f.op
    if op is _AP:
        return (TRUE if f.name in letter else FALSE), 0
    if op is _X or op is _XS:  # normal forms on infinite words have no X[!]
        return f.children[0], 0
    if op is _TRUE_OP or op is _FALSE_OP:
        return f, 0
    # leaves (atoms, X, constants) are resolved when their parent is expanded, never pushed
    done: dict[int, Formula] = {}
    stored = 0
    stack: list[tuple[Formula, frozenset[str] | None, Any]] = [(f, None, None)]
    push, pop = stack.append, stack.pop
    get = table.get
    while stack:
        node, key, results = pop()
        nid = id(node)
        if results is not None:  # children done
            r = done[nid] = _step_normal(node, [done[id(c)] for c in node.children])
            if results is not _UNCACHED:
                results[key] = r
                stored += 1
            continue
        if nid in done:
            continue
        entry = get(nid)
        if entry is None and not node.atoms_known and node is not f:
            # deep subformula whose atom set was never built: building one per node would
            # cost quadratic time and memory on long chains, so it is progressed uncached
            push((node, None, _UNCACHED))
        else:
            if entry is None:
                atoms = node.atoms
                entry = table[nid] = (atoms, {}, node)
            else:
                atoms = entry[0]
            if atoms.isdisjoint(letter):
                key = _EMPTY
            elif letter <= atoms:
                key = letter
            else:
                key = atoms & letter
            results = entry[1]
            hit = results.get(key)
            if hit is not None:
                done[nid] = hit
                continue
            push((node, key, results))
        for c in node.children:
            cid = id(c)
            if cid in done:
                continue
            op = c.op
            if op is _AP:
                done[cid] = TRUE if c.name in letter else FALSE
            elif op is _X or op is _XS:
                done[cid] = c.children[0]
            elif op is _TRUE_OP or op is _FALSE_OP:
                done[cid] = c
            else:
                push((c, None, None))
    return done[id(f)], stored


# --- the memoized progressor ------------------------------------------------------------


class CacheInfo(NamedTuple):
    """Cache statistics: misses (computed results), stored results, bound, evictions."""

    misses: int
    currsize: int
    maxsize: int
    formulas: int
    evictions: int


def _check_formula(f: object) -> Formula:
    if not isinstance(f, Formula):
        raise TypeError(f"progress expects a Formula, got {type(f).__name__}: {f!r}")
    return f


class Progressor:
    """Memoized progression with its own bounded cache.

    ``simplify``: ``True`` gives results in ``ltlcore.simplify`` normal form (built
    bottom-up, see :func:`progress_normal`), ``False`` keeps the constant-folded result,
    or pass any ``Formula -> Formula`` function to apply to it.
    The bound method-like attribute ``progress`` is the fast entry point.
    """

    def __init__(
        self, maxsize: int = 100_000, simplify: bool | Callable[[Formula], Formula] = True
    ) -> None:
        if not isinstance(maxsize, int) or isinstance(maxsize, bool) or maxsize < 1:
            raise ValueError(f"maxsize must be a positive int, got {maxsize!r}")
        if not (isinstance(simplify, bool) or callable(simplify)):
            raise TypeError(f"simplify must be a bool or a callable, got {simplify!r}")
        fused = simplify is True  # build normal forms bottom-up (progress_normal)
        simp = simplify if callable(simplify) else None
        self.maxsize = maxsize
        table: _Table = {}
        stats = [0, 0, 0]  # misses, stored results, evictions
        self._table, self._stats = table, stats
        table_get = table.get

        def compute(f: Formula, letter: frozenset[str]) -> Formula:
            """Cache miss: progress, simplify, store (evicting the oldest half if full)."""
            _check_formula(f)
            entry = table_get(id(f))
            if entry is None:
                entry = table[id(f)] = (f.atoms, {}, f)
            atoms, results, _ = entry
            key = letter & atoms if not atoms.isdisjoint(letter) else _EMPTY
            r = results.get(key)
            if r is not None:
                return r
            if fused:  # also stores the results of f's subformulas
                r, stored = _progress_normal(f, key, table)
            else:
                r, stored = progress_raw(f, key), 0
                if simp is not None and not r.is_constant:
                    r = simp(r)
            if key not in results:
                results[key] = r
                stored += 1
            stats[0] += 1
            stats[1] += stored
            if stats[1] > self.maxsize:
                self._evict(self.maxsize // 2, keep=id(f))
            return r

        def progress(f: Formula, assignment: Iterable[str]) -> Formula:
            """Progress ``f`` through one step where exactly ``assignment``'s atoms are true."""
            entry = table_get(id(f))
            if entry is not None:
                if type(assignment) is frozenset:
                    atoms, results, _ = entry
                    if atoms.isdisjoint(assignment):
                        r = results.get(_EMPTY)
                    elif assignment <= atoms:
                        r = results.get(assignment)
                    else:
                        r = results.get(atoms & assignment)
                    if r is not None:
                        return r
                elif type(assignment) is set:
                    atoms, results, _ = entry
                    r = results.get(_EMPTY if atoms.isdisjoint(assignment) else atoms & assignment)
                    if r is not None:
                        return r
            return compute(f, as_assignment(assignment))

        def trace(f: Formula, letters: Iterable[Iterable[str]]) -> list[Formula]:
            """The formulas after each step of ``letters`` (same length as ``letters``)."""
            if isinstance(letters, str):
                raise TypeError(
                    f"a trace must be a sequence of assignments, got the str {letters!r}"
                )
            out: list[Formula] = []
            for i, letter in enumerate(letters):
                f = progress(f, as_assignment(letter, f"trace[{i}]"))
                out.append(f)
            return out

        progress.cache_info = self.cache_info  # type: ignore[attr-defined]
        progress.clear_cache = self.clear_cache  # type: ignore[attr-defined]
        progress.progressor = self  # type: ignore[attr-defined]
        self.progress = progress
        self.trace = trace

    def __call__(self, f: Formula, assignment: Iterable[str]) -> Formula:
        """Same as :attr:`progress` (slightly slower: one extra call)."""
        return self.progress(f, assignment)

    def _evict(self, target: int, keep: int) -> None:
        """Drop the oldest formulas' entries until at most ``target`` results remain."""
        stats, table = self._stats, self._table
        for k in list(table):
            if stats[1] <= target:
                break
            if k == keep:
                continue
            stats[1] -= len(table.pop(k)[1])
            stats[2] += 1

    def cache_info(self) -> CacheInfo:
        """Misses, stored results, bound, cached formulas, evicted formulas."""
        misses, size, evictions = self._stats
        return CacheInfo(misses, size, self.maxsize, len(self._table), evictions)

    def clear_cache(self) -> None:
        """Forget every stored result (statistics are reset too)."""
        self._table.clear()
        self._stats[:] = [0, 0, 0]


_DEFAULT = Progressor()

progress = _DEFAULT.progress
progress_trace = _DEFAULT.trace
cache_info = _DEFAULT.cache_info
clear_cache = _DEFAULT.clear_cache
