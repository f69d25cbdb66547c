"""Satisfiability, validity, implication and equivalence, with witness words.

On infinite words the formula's generalised Büchi automaton (``ltlcore.automata.buchi``) is checked
for emptiness by SCCs; on finite traces its progression DFA (``ltlcore.automata.dfa``) is searched
for an accepting state. Every witness is re-checked with ``evaluate`` /
``evaluate_finite`` before it is returned, so a wrong answer raises instead of lying.
"""

from __future__ import annotations

from typing import Literal

from ..formula import And, Formula, Not, Xor
from ..semantics import evaluate, evaluate_finite
from . import buchi, dfa

__all__ = ["is_satisfiable", "is_valid", "implies", "equivalent", "is_satisfiable_finite",
           "is_valid_finite", "implies_finite", "equivalent_finite", "WitnessError"]

Word = tuple[list[frozenset[str]], list[frozenset[str]]]
Trace = list[frozenset[str]]


class WitnessError(AssertionError):
    """A witness failed its semantic re-check (a bug in a construction, never user error)."""


def _check(f: object, where: str) -> Formula:
    if not isinstance(f, Formula):
        raise TypeError(f"{where} expects a Formula, got {type(f).__name__}: {f!r}")
    return f


def is_satisfiable(f: Formula, max_states: int | None = None) -> Word | None:
    """A lasso ``(prefix, loop)`` satisfying ``f`` on infinite words, or ``None``."""
    _check(f, "is_satisfiable")
    word = buchi.to_buchi(f, max_states or buchi.MAX_STATES, reduce=False).accepting_word()
    if word is not None and not evaluate(f, *word):
        raise WitnessError(f"the automaton's word {word} does not satisfy {f}")
    return word


def is_valid(f: Formula, max_states: int | None = None) -> Word | Literal[True]:
    """``True`` if every infinite word satisfies ``f``, else a lasso that does not."""
    word = is_satisfiable(Not(_check(f, "is_valid")), max_states)
    return True if word is None else word


def implies(a: Formula, b: Formula, max_states: int | None = None) -> Word | Literal[True]:
    """``True`` if every model of ``a`` satisfies ``b``, else a lasso with ``a`` and not ``b``."""
    word = is_satisfiable(And(_check(a, "implies"), Not(_check(b, "implies"))), max_states)
    return True if word is None else word


def equivalent(a: Formula, b: Formula, max_states: int | None = None) -> Word | Literal[True]:
    """``True`` if ``a`` and ``b`` agree on every infinite word, else a lasso where they differ."""
    _check(a, "equivalent")
    _check(b, "equivalent")
    if a is b:
        return True
    for x, y in ((a, b), (b, a)):
        word = implies(x, y, max_states)
        if word is not True:
            if evaluate(a, *word) == evaluate(b, *word):
                raise WitnessError(f"{a} and {b} agree on the witness {word}")
            return word
    return True


def is_satisfiable_finite(f: Formula, max_states: int | None = None) -> Trace | None:
    """A shortest non-empty finite trace satisfying ``f`` (LTLf), or ``None``."""
    _check(f, "is_satisfiable_finite")
    trace = dfa.to_dfa(f, finite=True, max_states=max_states or dfa.MAX_STATES).accepted_trace()
    if trace is not None and not evaluate_finite(f, trace):
        raise WitnessError(f"the DFA's trace {trace} does not satisfy {f}")
    return trace


def is_valid_finite(f: Formula, max_states: int | None = None) -> Trace | Literal[True]:
    """``True`` if every non-empty finite trace satisfies ``f``, else one that does not."""
    trace = is_satisfiable_finite(Not(_check(f, "is_valid_finite")), max_states)
    return True if trace is None else trace


def implies_finite(a: Formula, b: Formula, max_states: int | None = None) -> Trace | Literal[True]:
    """``True`` if ``a -> b`` holds on every finite trace, else a trace with ``a``, not ``b``."""
    f = And(_check(a, "implies_finite"), Not(_check(b, "implies_finite")))
    trace = is_satisfiable_finite(f, max_states)
    return True if trace is None else trace


def equivalent_finite(a: Formula, b: Formula, max_states: int | None = None,
                      ) -> Trace | Literal[True]:
    """``True`` if ``a``, ``b`` agree on every non-empty finite trace, else a trace where not."""
    _check(a, "equivalent_finite")
    _check(b, "equivalent_finite")
    if a is b:
        return True
    trace = is_satisfiable_finite(Xor(a, b), max_states)
    if trace is None:
        return True
    if evaluate_finite(a, trace) == evaluate_finite(b, trace):
        raise WitnessError(f"{a} and {b} agree on the witness {trace}")
    return trace
