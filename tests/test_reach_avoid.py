"""Reach-avoid sequences (ltlcore.reach_avoid): every sequence is sound (a lasso word that
follows it, waiting on self-loops or not, satisfies the formula by ``evaluate``), one exists
exactly when the formula is satisfiable under the letter restriction, and the enumeration
is bounded and pruned."""

from __future__ import annotations

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import formulas

from ltlcore import (
    Always,
    And,
    Eventually,
    Implies,
    Or,
    evaluate,
    is_satisfiable,
    parse,
    reach_avoid,
    to_ldba,
)
from ltlcore.automata.ldba import LDBA
from ltlcore.automata.reach_avoid import ReachAvoid, Step, TooManySequences, _prune

SHAPES = [lambda f, g: And(Always(Eventually(f)), Always(Eventually(g))),
          lambda f, g: Eventually(Always(Or(f, g))),
          lambda f, g: Always(Implies(f, Eventually(g))),
          lambda f, g: And(Always(Eventually(f)), Eventually(Always(g)))]
AT_MOST_ONE = parse("G(!(a & b) & !(a & c) & !(b & c))")


def built(f, letters=None, **kw) -> LDBA:
    """``to_ldba`` with its limit-determinism checked (every automaton of these tests)."""
    return to_ldba(f, letters, **kw).check()


def follow(a: LDBA, seq: ReachAvoid, rng: random.Random, wait: bool,
           ) -> tuple[list[frozenset[str]], list[frozenset[str]]]:
    """A lasso word that follows ``seq`` (a random reach letter per step; with ``wait``,
    sometimes a self-loop letter first), checked against the LDBA as it goes."""
    def letters(steps: tuple[Step, ...]) -> list[frozenset[str]]:
        out = []
        for s in steps:
            if s.epsilon:
                assert s.target in a.epsilon(s.source)
                continue
            stay = [x for x in a.alphabet() if a.step(s.source, x) == s.source
                    and x not in s.avoid]
            if wait and stay and rng.random() < 0.5:
                out.append(rng.choice(stay))
            x = rng.choice(sorted(s.reach, key=sorted))
            assert a.transition(s.source, x) == (s.target, s.accepting)
            out.append(x)
        return out

    return letters(seq.prefix), letters(seq.loop)


def check_sound(f, letters, rng: random.Random, construction: str = "auto",
                ) -> list[ReachAvoid]:
    a = built(f, letters, construction=construction)
    try:
        seqs = reach_avoid(a)
    except TooManySequences:
        return []
    for seq in seqs[:25]:
        assert seq.loop and seq.loop[-1].target == (seq.loop[0].source)
        assert any(s.accepting for s in seq.loop)
        for s in seq.steps:
            assert all(a.is_sink(a.step(s.source, x)) for x in s.avoid)
            assert not s.reach & s.avoid
        for wait in (False, True):
            word = follow(a, seq, rng, wait)
            assert a.accepts(*word)
            assert evaluate(f, *word), (str(f), str(seq), word)
    return seqs


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(max_leaves=9), st.sampled_from([None, "one-hot"]), st.randoms(),
       st.sampled_from(["auto", "breakpoint"]))
def test_every_sequence_is_sound(f, letters, rng, construction):
    check_sound(f, letters, rng, construction)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(SHAPES), formulas(max_leaves=4), formulas(max_leaves=4), st.randoms())
def test_sequences_of_infinite_horizon_shapes_are_sound(shape, f, g, rng):
    check_sound(shape(f, g), "one-hot", rng)


@settings(max_examples=120, deadline=None)
@given(formulas(max_leaves=9))
def test_a_sequence_exists_exactly_when_satisfiable_under_the_restriction(f):
    for letters, constraint in ((None, None), ("one-hot", AT_MOST_ONE)):
        a = built(f, letters)
        try:
            seqs = reach_avoid(a)
        except TooManySequences:
            continue
        g = f if constraint is None else And(f, constraint)
        assert bool(seqs) == (is_satisfiable(g) is not None), (str(f), letters)


@pytest.mark.parametrize("text", ["G F a & G F b & G !c", "F G a", "G F (a & (!b U c))",
                                  "G(a -> F b)", "G F a & G F b & G F c & G !d",
                                  "F (a & F (b & F c)) & G !d"])
def test_deepltl_shapes_have_sound_sequences(text):
    seqs = check_sound(parse(text), "one-hot", random.Random(0))
    assert seqs and len(seqs) <= 50


def test_patrol_sequence_reads_as_the_task():
    a = built(parse("G F a & G F b & G !c"), "one-hot")
    (seq,) = reach_avoid(a)
    assert not seq.prefix and len(seq.loop) == 2
    assert {s.reach for s in seq.loop} == {frozenset({frozenset({"a"})}),
                                           frozenset({frozenset({"b"})})}
    assert all(s.avoid == frozenset({frozenset({"c"})}) for s in seq.loop)
    assert "reach {a} avoid {c}" in str(seq)


def test_persistence_sequence_takes_the_epsilon_jump():
    a = built(parse("F G a"), "one-hot")
    seqs = reach_avoid(a)
    assert seqs and all(any(s.epsilon for s in seq.prefix) for seq in seqs)
    assert all(not s.epsilon for seq in seqs for s in seq.loop)
    jump = next(s for s in seqs[0].prefix if s.epsilon)
    assert str(a.labels[jump.target].formula) == "G a"


def test_from_another_state_and_from_the_sink():
    a = built(parse("F G a & G !b"), "one-hot")
    q = a.step(a.initial, {"a"})
    assert all(seq.steps[0].source == q for seq in reach_avoid(a, q))
    assert reach_avoid(a, a.sink) == []
    with pytest.raises(ValueError, match="no state 99"):
        reach_avoid(a, 99)
    with pytest.raises(TypeError, match="LDBA"):
        reach_avoid("F G a")  # type: ignore[arg-type]


def test_letters_restrict_further():
    a = built(parse("G F a & G F b"))
    only = reach_avoid(a, letters=[{"a"}, {"b"}])
    assert only and all(s.reach <= {frozenset({"a"}), frozenset({"b"})}
                        for seq in only for s in seq.steps)
    assert reach_avoid(a, letters=[{"a"}, set()]) == []


def test_the_cap_is_a_clear_error():
    a = built(parse("G(a -> F b)"))
    assert len(reach_avoid(a)) > 1
    with pytest.raises(TooManySequences, match="raise max_sequences"):
        reach_avoid(a, max_sequences=1)


def test_dominated_sequences_are_pruned():
    x, y = frozenset({"a"}), frozenset({"b"})
    short = ReachAvoid((), (Step(0, 0, frozenset({x, y}), frozenset(), accepting=True),))
    long = ReachAvoid((Step(0, 1, frozenset({x}), frozenset({y})),),
                      (Step(1, 1, frozenset({x}), frozenset(), accepting=True),))
    assert _prune([long, short]) == [short]  # shorter, and its one step asks for less
    only_b = ReachAvoid((), (Step(0, 2, frozenset({y}), frozenset(), accepting=True),))
    assert _prune([long, only_b]) == [only_b, long]  # only_b asks for another letter
    strict = ReachAvoid((), (Step(0, 0, frozenset({x}), frozenset({y}), accepting=True),))
    assert _prune([long, strict]) == [strict, long]  # strict avoids more than long's loop
    assert _prune([short, short]) == [short]
