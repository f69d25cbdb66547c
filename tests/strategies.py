"""Hypothesis strategies shared by the property tests: formulas over the whole language,
truth assignments, lasso words ``u v^omega`` and finite traces."""

from __future__ import annotations

from hypothesis import strategies as st

import ltlcore
from ltlcore.formula import (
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

ATOMS = ("a", "b", "c")

UNARY = (Not, Next, StrongNext, Eventually, Always)
BINARY = (And, Or, Xor, Implies, Iff, Until, Release, WeakUntil, StrongRelease)


def formulas(atoms: tuple[str, ...] = ATOMS, max_leaves: int = 12) -> st.SearchStrategy[Formula]:
    """Random formulas over ``atoms`` using every operator and both constants."""
    leaves = st.one_of(
        st.sampled_from([Atom(a) for a in atoms]),
        st.sampled_from([ltlcore.TRUE, ltlcore.FALSE]),
    )

    def extend(children: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
        unary = st.tuples(st.sampled_from(UNARY), children).map(lambda t: t[0](t[1]))
        binary = st.tuples(st.sampled_from(BINARY), children, children).map(
            lambda t: t[0](t[1], t[2])
        )
        return st.one_of(unary, binary)

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def assignments(atoms: tuple[str, ...] = ATOMS) -> st.SearchStrategy[frozenset[str]]:
    """A truth assignment: the set of atoms that are true."""
    return st.frozensets(st.sampled_from(atoms))


def lassos(atoms: tuple[str, ...] = ATOMS, max_prefix: int = 4, max_loop: int = 4):
    """A lasso word as ``(prefix, loop)`` with a non-empty loop."""
    return st.tuples(
        st.lists(assignments(atoms), max_size=max_prefix),
        st.lists(assignments(atoms), min_size=1, max_size=max_loop),
    )


def finite_traces(atoms: tuple[str, ...] = ATOMS, max_len: int = 6):
    """A non-empty finite trace."""
    return st.lists(assignments(atoms), min_size=1, max_size=max_len)
