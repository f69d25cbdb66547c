"""Seeded random LTL formulas of a target size, in the spirit of Spot's ``randltl``.

A formula of size ``s`` (syntax-tree nodes, before ``&``/``|`` are flattened) is drawn top
down: size 1 is a leaf (an atom or a constant), size 2 a unary operator over a leaf, larger
sizes a unary operator over size ``s-1`` or a binary one whose left operand gets a size
drawn uniformly from ``1..s-2``; operators are chosen with the given weights among those
that fit. Trivial formulas (simplifying to a constant) and formulas equal to an earlier one
after simplification are skipped unless asked for.
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Mapping

from .formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Formula,
    Iff,
    Implies,
    Next,
    Not,
    Or,
    Release,
    StrongNext,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)
from .simplifier import simplify

__all__ = ["DEFAULT_WEIGHTS", "random_formulas", "random_formula"]

# randltl's LTL defaults: atoms weigh 3, every other operator 1 (X[!] off: X on infinite words)
DEFAULT_WEIGHTS: dict[str, float] = {
    "ap": 3, "true": 1, "false": 1, "!": 1, "X": 1, "X[!]": 0, "F": 1, "G": 1,
    "&": 1, "|": 1, "xor": 1, "->": 1, "<->": 1, "U": 1, "R": 1, "W": 1, "M": 1,
}
_UNARY = {"!": Not, "X": Next, "X[!]": StrongNext, "F": Eventually, "G": Always}
_BINARY = {"&": And, "|": Or, "xor": Xor, "->": Implies, "<->": Iff, "U": Until,
           "R": Release, "W": WeakUntil, "M": StrongRelease}
MAX_TRIES_PER_FORMULA = 1000


def _weights(weights: Mapping[str, float] | None) -> dict[str, float]:
    w = dict(DEFAULT_WEIGHTS)
    for key, value in (weights or {}).items():
        if key not in w:
            raise ValueError(f"unknown operator {key!r} in weights; known: {', '.join(w)}")
        if not isinstance(value, (int, float)) or value < 0:
            raise ValueError(f"weight of {key!r} must be a number >= 0, got {value!r}")
        w[key] = value
    return w


def _pick(rng: random.Random, options: dict[str, float]) -> str:
    names = [k for k, v in options.items() if v > 0]
    return rng.choices(names, weights=[options[k] for k in names])[0]


def random_formula(rng: random.Random, atoms: tuple[Formula, ...], size: int,
                   weights: Mapping[str, float]) -> Formula:
    """One formula of exactly ``size`` tree nodes (iterative: any size)."""
    leaves = {k: weights[k] for k in ("ap", "true", "false")}
    unary = {k: weights[k] for k in _UNARY}
    binary = {k: weights[k] for k in _BINARY}
    # post-order build: (size, None) expands, (op, arity) combines the last results
    todo: list[tuple[str, int] | tuple[int, None]] = [(size, None)]
    out: list[Formula] = []
    while todo:
        work = todo.pop()
        if work[1] is not None:
            name, arity = work
            kids = [out.pop() for _ in range(arity)][::-1]
            out.append((_UNARY if arity == 1 else _BINARY)[name](*kids))
            continue
        s, _ = work
        if s == 1:
            leaf = _pick(rng, leaves)
            out.append(rng.choice(atoms) if leaf == "ap" else TRUE if leaf == "true" else FALSE)
            continue
        choices = dict(unary)
        if s >= 3:
            choices.update(binary)
        op = _pick(rng, choices)
        if op in _UNARY:
            todo += [(op, 1), (s - 1, None)]
        else:
            left = rng.randint(1, s - 2)
            todo += [(op, 2), (s - 1 - left, None), (left, None)]
    return out[0]


def _sizes(size: int | tuple[int, int]) -> tuple[int, int]:
    lo, hi = (size, size) if isinstance(size, int) else size
    if not (isinstance(lo, int) and isinstance(hi, int)) or lo < 1 or hi < lo:
        raise ValueError(f"size must be an int >= 1 or a range (lo, hi), got {size!r}")
    return lo, hi


def _check_feasible(w: dict[str, float], lo: int, hi: int) -> None:
    if not any(w[k] > 0 for k in ("ap", "true", "false")):
        raise ValueError("weights allow no leaf (ap, true or false must weigh > 0)")
    if hi >= 2 and not any(w[k] > 0 for k in _UNARY):
        # binary-only trees have odd sizes, and an operand of size 2 needs a unary operator
        raise ValueError("weights allow no unary operator (!, X, X[!], F or G must weigh > 0 "
                         "for sizes >= 2)")


def random_formulas(atoms: Iterable[str], n: int, size: int | tuple[int, int] = 15,
                    seed: int | None = 0, weights: Mapping[str, float] | None = None,
                    allow_trivial: bool = False, unique: bool = True) -> list[Formula]:
    """``n`` random formulas over ``atoms`` (same seed, same list).

    ``size``: an exact tree size, or ``(lo, hi)`` drawn uniformly per formula. ``weights``
    overrides :data:`DEFAULT_WEIGHTS` (keys: ``ap``, ``true``, ``false`` and the operator
    symbols). Unless ``allow_trivial``, formulas that simplify to a constant are skipped;
    with ``unique``, so are formulas whose simplified form was already returned.
    """
    names = tuple(dict.fromkeys(atoms)) if not isinstance(atoms, str) else None
    if not names:
        raise ValueError(f"atoms must be a non-empty collection of names, got {atoms!r}")
    if not isinstance(n, int) or n < 0:
        raise ValueError(f"n must be an int >= 0, got {n!r}")
    lo, hi = _sizes(size)
    w = _weights(weights)
    _check_feasible(w, lo, hi)
    rng = random.Random(seed)
    leaves = tuple(Atom(a) for a in names)
    seen: set[Formula] = set()
    out: list[Formula] = []
    tries = 0
    while len(out) < n:
        tries += 1
        if tries > MAX_TRIES_PER_FORMULA * max(n, 1):
            raise ValueError(
                f"only {len(out)} of {n} formulas found in {tries - 1} tries (too few "
                "distinct non-trivial formulas of this size: allow_trivial, unique=False, "
                "a larger size or more atoms)")
        f = random_formula(rng, leaves, rng.randint(lo, hi), w)
        key = simplify(f)
        if not allow_trivial and key.is_constant:
            continue
        if unique:
            if key in seen:
                continue
            seen.add(key)
        out.append(f)
    return out
