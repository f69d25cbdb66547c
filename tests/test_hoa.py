"""HOA, DOT and reward-machine output: the written text is read back and must accept what
the automaton accepts."""

from __future__ import annotations

from hoa_reader import read_hoa
from hypothesis import given, settings
from strategies import finite_traces, formulas, lassos

from ltlcore import parse
from ltlcore.automata.buchi import to_buchi
from ltlcore.automata.decide import is_satisfiable
from ltlcore.automata.dfa import to_dfa
from ltlcore.semantics import evaluate


@settings(max_examples=80)
@given(formulas(max_leaves=10), lassos(max_prefix=3, max_loop=3))
def test_buchi_hoa_reads_back_and_accepts_the_witness(f, word):
    automaton = to_buchi(f)
    for a in (automaton, automaton.degeneralize()):
        hoa = read_hoa(a.to_hoa())
        assert hoa.states == len(a.states)
        assert hoa.accepts_lasso(*word) == evaluate(f, *word)
        witness = is_satisfiable(f)
        if witness is not None:
            assert hoa.accepts_lasso(*witness)


@settings(max_examples=60)
@given(formulas(max_leaves=10), finite_traces(max_len=5))
def test_dfa_hoa_reads_back(f, trace):
    for finite in (True, False):
        d = to_dfa(f, finite=finite, max_states=300).minimize()
        hoa = read_hoa(d.to_hoa())
        final = {q for q, marks in hoa.state_acc.items() if 0 in marks}
        assert (hoa.run_finite(trace) in final) == d.accepts(trace)


def test_buchi_hoa_example():
    text = to_buchi(parse("G F a & G F b")).to_hoa()
    assert "acc-name: generalized-Buchi 2" in text and "Acceptance: 2 Inf(0)&Inf(1)" in text
    assert 'AP: 2 "a" "b"' in text and "trans-acc" in text
    hoa = read_hoa(text)
    assert hoa.accepts_lasso([], [{"a"}, {"b"}]) and not hoa.accepts_lasso([], [{"a"}])
    deg = to_buchi(parse("G F a & G F b")).degeneralize().to_hoa()
    assert "acc-name: Buchi" in deg and "state-acc" in deg


def test_dot_and_reward_machine():
    d = to_dfa(parse("F(a & F b)"), finite=False, minimize=True)
    dot = d.to_dot()
    assert dot.startswith('digraph "F(a & F b)"') and "doublecircle" in dot
    assert dot.count("->") == 1 + sum(len(d.edges(q)) for q in d.states)
    rm = d.to_reward_machine().splitlines()
    assert rm[0].startswith("0") and rm[1].startswith("[2]")
    assert "(1,2,'b',ConstantRewardFunction(1))" in rm
    assert "(0,0,'!a',ConstantRewardFunction(0))" in rm
