"""LTL2Action tuple format: both directions, round trips, malformed input."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import formulas

from ltlcore.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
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
from ltlcore.parser import parse
from ltlcore.tuples import from_tuple, to_tuple

a, b, c = Atom("a"), Atom("b"), Atom("c")


@pytest.mark.parametrize("t, f", [
    ("a", a), ("True", TRUE), ("False", FALSE), ("door_open", Atom("door_open")),
    (("not", "a"), Not(a)), (("next", "a"), Next(a)), (("eventually", "a"), Eventually(a)),
    (("always", "a"), Always(a)), (("until", ("not", "a"), "b"), Until(Not(a), b)),
    (("and", "a", "b"), And(a, b)), (("or", "a", "b"), Or(a, b)),
    (("and", "a", ("and", "b", "c")), And(a, b, c)),
    (("strong_next", "a"), StrongNext(a)), (("release", "a", "b"), Release(a, b)),
    (("weak_until", "a", "b"), WeakUntil(a, b)), (("strong_release", "a", "b"),
                                                   StrongRelease(a, b)),
    (("xor", "a", "b"), Xor(a, b)), (("implies", "a", "b"), Implies(a, b)),
    (("iff", "a", "b"), Iff(a, b)), (("ap", "True"), Atom("True")),
    (("not", ("until", "True", "b")), Not(Until(TRUE, b))),
])
def test_examples_both_ways(t, f):
    assert from_tuple(t) is f
    assert to_tuple(f) == t


def test_ltl2action_task_formulas_load_unchanged():
    # shapes produced by LTL2Action's samplers: sequences of eventualities, avoidance tasks
    seq = ("eventually", ("and", "a", ("eventually", ("and", "b", ("eventually", "c")))))
    avoid = ("until", ("not", "d"), ("and", "a", ("until", ("not", "d"), "b")))
    task = ("and", seq, ("and", avoid, ("eventually", "e")))
    assert from_tuple(seq) is parse("F(a & F(b & F c))")
    assert from_tuple(avoid) is parse("!d U (a & (!d U b))")
    assert from_tuple(task) is parse("F(a & F(b & F c)) & (!d U (a & (!d U b))) & F e")
    for t in (seq, avoid, task):
        assert to_tuple(from_tuple(t)) == t


def test_reading_accepts_other_nestings_and_lists():
    assert from_tuple(("and", ("and", "a", "b"), "c")) is And(a, b, c)
    assert from_tuple(("or", "a", "b", "c")) is Or(a, b, c)
    assert from_tuple(["until", ["not", "a"], "b"]) is Until(Not(a), b)
    assert from_tuple(("not", ("always", "long_atom_name"))) is Not(Always(Atom("long_atom_name")))


def test_n_ary_writes_right_nested():
    assert to_tuple(Or(a, b, c)) == ("or", "a", ("or", "b", "c"))


@given(formulas())
def test_round_trip_formula(f):
    assert from_tuple(to_tuple(f)) is f


@given(formulas(atoms=("True", "False", "not", "and", "a b", "ap")))
def test_round_trip_odd_atoms(f):
    assert from_tuple(to_tuple(f)) is f


_ATOM_NAMES = st.sampled_from(["a", "b", "c", "long_name"])


def _ltl2action_tuples():
    """Tuples over the original operators only, with right-nested binary and/or."""
    leaves = st.one_of(_ATOM_NAMES, st.sampled_from(["True", "False"]))

    def extend(kids):
        return st.one_of(
            st.tuples(st.sampled_from(["not", "next", "eventually", "always"]), kids),
            st.tuples(st.just("until"), kids, kids),
            st.tuples(st.sampled_from(["and", "or"]), kids, kids),
        )

    def right_nested(t):
        # an 'and' whose left operand is an 'and' would come back re-associated to the right
        if isinstance(t, tuple) and t[0] in ("and", "or"):
            return not (isinstance(t[1], tuple) and t[1][0] == t[0]) and all(
                right_nested(x) for x in t[1:])
        return not isinstance(t, tuple) or all(right_nested(x) for x in t[1:])

    return st.recursive(leaves, extend, max_leaves=12).filter(right_nested)


@given(_ltl2action_tuples())
def test_round_trip_tuple(t):
    assert to_tuple(from_tuple(t)) == t


@pytest.mark.parametrize("t, words", [
    (("until", "a"), "'until' takes 2 operands, got 1"),
    (("not", "a", "b"), "'not' takes 1 operand, got 2"),
    (("and", "a"), "'and' takes 2 or more operands, got 1"),
    (("finally", "a"), "unknown operator 'finally'"),
    ((), "must start with an operator name"),
    ((3, "a"), "must start with an operator name"),
    (("not", 3), "got int"),
    (("not", None), "got NoneType"),
    (("and", "a", ("not",)), "('not',)"),
    ("", "non-empty"),
    (("ap", ""), "'ap' takes exactly one non-empty atom name"),
    (("ap", "a", "b"), "'ap' takes exactly one"),
    (True, "got bool"),
])
def test_malformed(t, words):
    with pytest.raises(ValueError) as info:
        from_tuple(t)
    assert words in str(info.value)
    assert "malformed formula tuple node" in str(info.value)


def test_self_containing_list_is_rejected():
    t = ["not"]
    t.append(t)
    with pytest.raises(ValueError, match="contains itself"):
        from_tuple(t)


def test_deep_tuples_convert_without_recursion():
    t = "a"
    for _ in range(50000):
        t = ("not", t)
    f = from_tuple(t)
    assert f.height == 50001
    back, depth = to_tuple(f), 0
    while back != "a":  # compared level by level: == on 50,000 nested tuples would recurse
        assert back[0] == "not" and len(back) == 2
        back, depth = back[1], depth + 1
    assert depth == 50000


def test_shared_subtuples_are_converted_once():
    t = "a"
    for _ in range(200):  # 2**200 paths, 200 distinct nodes
        t = ("until", t, t)
    f = from_tuple(t)
    assert f.height == 201 and f.size == 2**201 - 1  # tree size; the DAG has 201 nodes
    back = to_tuple(f)
    assert back[1] is back[2] and from_tuple(back) is f


def test_to_tuple_rejects_non_formula():
    with pytest.raises(TypeError):
        to_tuple(("not", "a"))
