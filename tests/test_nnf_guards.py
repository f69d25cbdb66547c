"""The building blocks of the automata: negation normal form and DNF guards; and the
simplifier checked with ``equivalent`` as an oracle."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlcore.automata.decide import equivalent, equivalent_finite
from ltlcore.automata.guards import cube_holds, dnf_text, minimal_dnf
from ltlcore.automata.nnf import nnf
from ltlcore.formula import Op
from ltlcore.semantics import evaluate
from ltlcore.simplifier import simplify

NNF_OPS = {Op.TRUE, Op.FALSE, Op.AP, Op.NOT, Op.AND, Op.OR, Op.NEXT, Op.EVENTUALLY,
           Op.ALWAYS, Op.UNTIL, Op.RELEASE, Op.WEAK_UNTIL, Op.STRONG_RELEASE}


@settings(max_examples=100)
@given(formulas(max_leaves=12), lassos())
def test_nnf_is_equivalent_and_normal(f, word):
    g = nnf(f)
    assert evaluate(g, *word) == evaluate(f, *word)
    for s in g.subformulas():
        assert s.op in NNF_OPS
        if s.op is Op.NOT:
            assert s.children[0].op is Op.AP


@settings(max_examples=150)
@given(st.integers(1, 5).flatmap(
    lambda n: st.tuples(st.just(n), st.sets(st.integers(0, (1 << n) - 1)))))
def test_minimal_dnf_covers_exactly_the_minterms(case):
    n, minterms = case
    dnf = minimal_dnf(minterms, n)
    covered = {m for m in range(1 << n) if any(cube_holds(c, m) for c in dnf)}
    assert covered == minterms
    assert len(dnf) <= max(1, len(minterms))


def test_dnf_examples():
    assert minimal_dnf({0b01, 0b11}, 2) == ((0b01, 0),)  # a (b free)
    assert dnf_text(minimal_dnf({1, 2, 3}, 2), ["a", "b"]) in ("a | b", "b | a")
    assert dnf_text((), ["a"]) == "0" and dnf_text(((0, 0),), ["a"], "hoa") == "t"
    assert dnf_text(((1, 2),), ["a", "b"], "rm") == "a&!b"


@settings(max_examples=60)
@given(formulas(max_leaves=10))
def test_simplify_is_sound_by_the_decision_procedure(f):
    assert equivalent(simplify(f), f) is True
    assert equivalent_finite(simplify(f, finite=True), f) is True
