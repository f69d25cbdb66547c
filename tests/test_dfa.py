"""Progression DFAs against the finite-trace semantics and against progression."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from strategies import formulas, lassos

from ltlcore import parse
from ltlcore.automata.buchi import AutomatonTooLarge
from ltlcore.automata.decide import (
    equivalent_finite,
    implies_finite,
    is_satisfiable_finite,
    is_valid,
)
from ltlcore.automata.dfa import to_dfa
from ltlcore.formula import TRUE, Formula
from ltlcore.progression import progress_trace
from ltlcore.semantics import evaluate, evaluate_finite


def traces(atoms: tuple[str, ...], max_len: int):
    letters = [frozenset(c) for r in range(len(atoms) + 1)
               for c in itertools.combinations(atoms, r)]
    for n in range(1, max_len + 1):
        yield from itertools.product(letters, repeat=n)


TRACES_AB_6 = list(traces(("a", "b"), 6))
TRACES_ABC_4 = list(traces(("a", "b", "c"), 4))


def same_language_as_semantics(f: Formula, words) -> None:
    dfa = to_dfa(f, finite=True)
    small = dfa.minimize()
    assert len(small) <= len(dfa)
    assert len(small.minimize()) == len(small)
    assert not dfa.accepts([])  # LTLf traces are non-empty
    for w in words:
        expected = evaluate_finite(f, w)
        assert dfa.accepts(w) == expected, w
        assert small.accepts(w) == expected, w


@settings(max_examples=12)
@given(formulas(atoms=("a", "b"), max_leaves=10))
def test_dfa_accepts_exactly_the_ltlf_models_up_to_length_6(f):
    same_language_as_semantics(f, TRACES_AB_6)


@settings(max_examples=8)
@given(formulas(max_leaves=10))
def test_dfa_accepts_exactly_the_ltlf_models_three_atoms(f):
    same_language_as_semantics(f, TRACES_ABC_4)


@pytest.mark.slow
@settings(max_examples=500)
@given(formulas(max_leaves=14))
def test_dfa_accepts_exactly_the_ltlf_models_thorough(f):
    same_language_as_semantics(f, TRACES_ABC_4)


@settings(max_examples=60)
@given(formulas(max_leaves=10))
def test_finite_satisfiability_witness(f):
    trace = is_satisfiable_finite(f)
    if trace is None:
        assert not any(evaluate_finite(f, w) for w in TRACES_ABC_4[:585])  # length <= 3
    else:
        assert trace and evaluate_finite(f, trace)


@settings(max_examples=40)
@given(formulas(max_leaves=8), formulas(max_leaves=8))
def test_finite_equivalence_witness(f, g):
    answer = equivalent_finite(f, g)
    if answer is True:
        assert all(evaluate_finite(f, w) == evaluate_finite(g, w) for w in TRACES_ABC_4[:585])
    else:
        assert evaluate_finite(f, answer) != evaluate_finite(g, answer)


@settings(max_examples=60)
@given(formulas(max_leaves=10), lassos())
def test_good_prefix_dfa_follows_progression(f, word):
    try:
        dfa = to_dfa(f, finite=False, max_states=300)
    except AutomatonTooLarge:  # progression of some non-co-safe formulas never closes
        return
    small = dfa.minimize()
    prefix = word[0] + word[1]
    for n in range(len(prefix) + 1):
        residual = progress_trace(f, prefix[:n])[-1] if n else f
        accepted = dfa.accepts(prefix[:n])
        assert small.accepts(prefix[:n]) == accepted
        if residual is TRUE:  # progression says "done": a good prefix
            assert accepted
        if accepted:  # only good prefixes are accepted
            assert is_valid(residual) is True


@settings(max_examples=40)
@given(formulas(max_leaves=8), lassos(max_prefix=3, max_loop=1))
def test_exact_good_prefix_dfa_accepts_exactly_the_good_prefixes(f, word):
    try:
        dfa = to_dfa(f, finite=False, exact=True, minimize=True, max_states=300)
    except AutomatonTooLarge:
        return
    prefix = word[0]
    residual = progress_trace(f, prefix)[-1] if prefix else f
    answer = is_valid(residual)
    assert dfa.accepts(prefix) == (answer is True)
    if answer is not True:  # a continuation that makes f false
        tail_prefix, loop = answer
        assert not evaluate(f, list(prefix) + tail_prefix, loop)


def test_examples():
    d = to_dfa(parse("F(a & X[!] b)"), minimize=True)
    assert d.accepts([{"a"}, {"b"}]) and not d.accepts([{"a"}]) and not d.accepts([{"b"}])
    assert len(d) == 3  # waiting, just saw a, accepted (a sink)
    assert to_dfa(parse("X[!] 1"), minimize=True).accepts([set(), set()])
    assert not to_dfa(parse("X[!] 1")).accepts([set()])
    assert implies_finite(parse("G a"), parse("a")) is True
    assert equivalent_finite(parse("X a"), parse("X[!] a")) == [frozenset()]
    cosafe = to_dfa(parse("F a & F b"), finite=False, minimize=True)
    assert len(cosafe) == 4 and cosafe.accepts([{"a"}, {"b"}])


def test_guards_are_small_dnfs():
    d = to_dfa(parse("F(a | b | c)"), minimize=True)
    assert len(d) == 2
    wait = d.edges(d.initial)
    assert [(t, len(g)) for t, g in wait] == [(0, 1), (1, 3)]  # !a&!b&!c ; a | b | c


def test_restricted_alphabet():
    letters = [set(), {"a"}, {"b"}, {"c"}]
    d = to_dfa(parse("F(a & F(b & F c))"), finite=False, letters=letters, minimize=True)
    assert len(d) == 4 and d.accepts([{"a"}, {"b"}, set(), {"c"}])
    with pytest.raises(ValueError, match="not in this DFA's alphabet"):
        d.accepts([{"a", "b"}])
    both = to_dfa(parse("F(a & b)"), finite=False, letters=[{"a", "b", "c"}, {"c"}])
    trace = both.accepted_trace()
    assert trace == [frozenset({"a", "b", "c"})] and both.accepts(trace)


def test_state_cap():
    f = parse(" & ".join(f"F(p{i} & F q{i})" for i in range(5)))
    with pytest.raises(AutomatonTooLarge, match="more than 10 states"):
        to_dfa(f, finite=False, max_states=10)
