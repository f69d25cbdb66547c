"""Lasso (LTL) and finite-trace (LTLf) semantics: unfolding laws, a brute-force reference
evaluator, last-position conventions and input errors."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import finite_traces, formulas, lassos

from ltlcore.formula import (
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
    Op,
    Or,
    Release,
    StrongNext,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)
from ltlcore.semantics import (
    Lasso,
    all_lassos,
    evaluate,
    evaluate_finite,
    evaluate_many,
    find_counterexample,
    truth_vector,
    truth_vector_finite,
)

a, b, c = Atom("a"), Atom("b"), Atom("c")
small = formulas(max_leaves=8).filter(lambda f: f.height <= 5)  # depth <= 4


# --- independent reference evaluators (recursive, straight from the definitions) ------


def reference_lasso(f: Formula, prefix: list, loop: list) -> list[bool]:
    """Truth of ``f`` at each lasso position, by scanning ``n`` steps along the word."""
    p, n = len(prefix), len(prefix) + len(loop)
    word = [frozenset(x) for x in prefix + loop]
    succ = [i + 1 for i in range(n - 1)] + [p]
    memo: dict[tuple[int, int], bool] = {}

    def path(i: int) -> list[int]:
        out = []
        for _ in range(n):
            out.append(i)
            i = succ[i]
        return out

    def holds(g: Formula, i: int) -> bool:
        key = (id(g), i)
        if key not in memo:
            memo[key] = compute(g, i)
        return memo[key]

    def compute(g: Formula, i: int) -> bool:
        op, k = g.op, g.children
        if op is Op.TRUE:
            return True
        if op is Op.FALSE:
            return False
        if op is Op.AP:
            return g.name in word[i]
        if op is Op.NOT:
            return not holds(k[0], i)
        if op is Op.AND:
            return all(holds(x, i) for x in k)
        if op is Op.OR:
            return any(holds(x, i) for x in k)
        if op is Op.XOR:
            return holds(k[0], i) != holds(k[1], i)
        if op is Op.IMPLIES:
            return (not holds(k[0], i)) or holds(k[1], i)
        if op is Op.IFF:
            return holds(k[0], i) == holds(k[1], i)
        if op in (Op.NEXT, Op.STRONG_NEXT):
            return holds(k[0], succ[i])
        if op is Op.EVENTUALLY:
            return any(holds(k[0], j) for j in path(i))
        if op is Op.ALWAYS:
            return all(holds(k[0], j) for j in path(i))
        if op in (Op.UNTIL, Op.WEAK_UNTIL):
            for j in path(i):
                if holds(k[1], j):
                    return True
                if not holds(k[0], j):
                    return False
            return op is Op.WEAK_UNTIL
        if op in (Op.RELEASE, Op.STRONG_RELEASE):
            for j in path(i):
                if not holds(k[1], j):
                    return False
                if holds(k[0], j):
                    return True
            return op is Op.RELEASE
        raise AssertionError(op)

    return [holds(f, i) for i in range(n)]


def reference_finite(f: Formula, trace: list) -> list[bool]:
    """Truth of ``f`` at each position of a finite trace (LTLf), straight from the definitions."""
    n = len(trace)
    word = [frozenset(x) for x in trace]

    def holds(g: Formula, i: int) -> bool:
        op, k = g.op, g.children
        if op is Op.TRUE:
            return True
        if op is Op.FALSE:
            return False
        if op is Op.AP:
            return g.name in word[i]
        if op is Op.NOT:
            return not holds(k[0], i)
        if op is Op.AND:
            return all(holds(x, i) for x in k)
        if op is Op.OR:
            return any(holds(x, i) for x in k)
        if op is Op.XOR:
            return holds(k[0], i) != holds(k[1], i)
        if op is Op.IMPLIES:
            return (not holds(k[0], i)) or holds(k[1], i)
        if op is Op.IFF:
            return holds(k[0], i) == holds(k[1], i)
        if op is Op.NEXT:
            return i + 1 == n or holds(k[0], i + 1)
        if op is Op.STRONG_NEXT:
            return i + 1 < n and holds(k[0], i + 1)
        if op is Op.EVENTUALLY:
            return any(holds(k[0], j) for j in range(i, n))
        if op is Op.ALWAYS:
            return all(holds(k[0], j) for j in range(i, n))
        if op in (Op.UNTIL, Op.WEAK_UNTIL):
            for j in range(i, n):
                if holds(k[1], j):
                    return True
                if not holds(k[0], j):
                    return False
            return op is Op.WEAK_UNTIL
        if op in (Op.RELEASE, Op.STRONG_RELEASE):
            for j in range(i, n):
                if not holds(k[1], j):
                    return False
                if holds(k[0], j):
                    return True
            return op is Op.RELEASE
        raise AssertionError(op)

    return [holds(f, i) for i in range(n)]


def bits_to_list(bits: int, n: int) -> list[bool]:
    return [bool(bits >> i & 1) for i in range(n)]


# --- brute-force cross-checks ---------------------------------------------------------


@given(small, lassos())
def test_lasso_matches_reference(f, word):
    prefix, loop = word
    n = len(prefix) + len(loop)
    assert bits_to_list(truth_vector(f, prefix, loop), n) == reference_lasso(f, prefix, loop)


@given(small, finite_traces())
def test_finite_matches_reference(f, trace):
    assert bits_to_list(truth_vector_finite(f, trace), len(trace)) == reference_finite(f, trace)


# --- unfolding laws -------------------------------------------------------------------

INFINITE_LAWS = [
    ("U unfold", lambda x, y: Until(x, y), lambda x, y: Or(y, And(x, Next(Until(x, y))))),
    ("R unfold", lambda x, y: Release(x, y), lambda x, y: And(y, Or(x, Next(Release(x, y))))),
    ("F unfold", lambda x, y: Eventually(x), lambda x, y: Or(x, Next(Eventually(x)))),
    ("G unfold", lambda x, y: Always(x), lambda x, y: And(x, Next(Always(x)))),
    ("G dual", lambda x, y: Always(x), lambda x, y: Not(Eventually(Not(x)))),
    ("F = 1 U", lambda x, y: Eventually(x), lambda x, y: Until(TRUE, x)),
    ("G = 0 R", lambda x, y: Always(x), lambda x, y: Release(FALSE, x)),
    ("R dual", lambda x, y: Release(x, y), lambda x, y: Not(Until(Not(x), Not(y)))),
    ("W def", lambda x, y: WeakUntil(x, y), lambda x, y: Or(Until(x, y), Always(x))),
    ("M def", lambda x, y: StrongRelease(x, y), lambda x, y: Until(y, And(x, y))),
    ("M dual", lambda x, y: StrongRelease(x, y), lambda x, y: Not(WeakUntil(Not(x), Not(y)))),
    ("X[!] = X", lambda x, y: StrongNext(x), lambda x, y: Next(x)),
    ("X self-dual", lambda x, y: Next(Not(x)), lambda x, y: Not(Next(x))),
    ("xor", lambda x, y: Xor(x, y), lambda x, y: Or(And(x, Not(y)), And(Not(x), y))),
    ("iff", lambda x, y: Iff(x, y), lambda x, y: And(Implies(x, y), Implies(y, x))),
    ("implies", lambda x, y: Implies(x, y), lambda x, y: Or(Not(x), y)),
    ("U = W & F", lambda x, y: Until(x, y), lambda x, y: And(WeakUntil(x, y), Eventually(y))),
]

FINITE_LAWS = [
    ("U unfold", lambda x, y: Until(x, y), lambda x, y: Or(y, And(x, StrongNext(Until(x, y))))),
    ("W unfold", lambda x, y: WeakUntil(x, y), lambda x, y: Or(y, And(x, Next(WeakUntil(x, y))))),
    ("R unfold", lambda x, y: Release(x, y), lambda x, y: And(y, Or(x, Next(Release(x, y))))),
    ("M unfold", lambda x, y: StrongRelease(x, y),
     lambda x, y: And(y, Or(x, StrongNext(StrongRelease(x, y))))),
    ("F unfold", lambda x, y: Eventually(x), lambda x, y: Or(x, StrongNext(Eventually(x)))),
    ("G unfold", lambda x, y: Always(x), lambda x, y: And(x, Next(Always(x)))),
    ("G dual", lambda x, y: Always(x), lambda x, y: Not(Eventually(Not(x)))),
    ("F = 1 U", lambda x, y: Eventually(x), lambda x, y: Until(TRUE, x)),
    ("R dual", lambda x, y: Release(x, y), lambda x, y: Not(Until(Not(x), Not(y)))),
    ("W def", lambda x, y: WeakUntil(x, y), lambda x, y: Or(Until(x, y), Always(x))),
    ("M def", lambda x, y: StrongRelease(x, y), lambda x, y: Until(y, And(x, y))),
    ("X dual", lambda x, y: Next(x), lambda x, y: Not(StrongNext(Not(x)))),
    ("xor", lambda x, y: Xor(x, y), lambda x, y: Or(And(x, Not(y)), And(Not(x), y))),
    ("iff", lambda x, y: Iff(x, y), lambda x, y: And(Implies(x, y), Implies(y, x))),
]

operands = formulas(max_leaves=5)


@given(x=operands, y=operands, word=lassos())
def test_infinite_laws(x, y, word):
    prefix, loop = word
    for name, lhs, rhs in INFINITE_LAWS:
        left, right = truth_vector(lhs(x, y), prefix, loop), truth_vector(rhs(x, y), prefix, loop)
        assert left == right, name


@given(x=operands, y=operands, trace=finite_traces())
def test_finite_laws(x, y, trace):
    for name, lhs, rhs in FINITE_LAWS:
        assert truth_vector_finite(lhs(x, y), trace) == truth_vector_finite(rhs(x, y), trace), name


@given(operands, finite_traces())
def test_last_position_conventions(x, trace):
    last = 1 << (len(trace) - 1)
    at_last = bool(truth_vector_finite(x, trace) & last)
    assert truth_vector_finite(Next(x), trace) & last  # weak next: true at the end
    assert not truth_vector_finite(StrongNext(x), trace) & last  # strong next: false
    for g in (Eventually(x), Always(x)):
        assert bool(truth_vector_finite(g, trace) & last) == at_last


@given(formulas(), lassos())
def test_tail_is_next(f, word):
    lasso = Lasso(*word)
    assert evaluate(f, lasso.tail()) == evaluate(Next(f), lasso)


@given(formulas(max_leaves=6), lassos(max_prefix=2, max_loop=2), st.integers(1, 3))
def test_unrolled_loop_is_same_word(f, word, k):
    prefix, loop = word
    assert evaluate(f, prefix, loop) == evaluate(f, prefix + loop * k, loop)
    assert evaluate(f, prefix, loop) == evaluate(f, prefix, loop * (k + 1))


@given(formulas(), st.lists(lassos(max_prefix=2, max_loop=2), max_size=30))
def test_batched_evaluation_matches_single(f, words):
    assert evaluate_many(f, words) == [evaluate(f, u, v) for u, v in words]


@given(formulas(max_leaves=6), formulas(max_leaves=6), st.lists(lassos(), max_size=6))
def test_counterexample_search(f, g, words):
    found = find_counterexample(f, g, words)
    suffixes = [Lasso(*w).suffix(i) for w in words for i in range(len(w[0]) + len(w[1]))]
    if found is None:
        assert all(evaluate(f, w) == evaluate(g, w) for w in suffixes)
    else:
        assert evaluate(f, found) != evaluate(g, found)
        assert found in suffixes


def test_all_lassos_enumerates_each_shape():
    words = list(all_lassos({"a"}, 1, 2))
    assert len(words) == 2 + 4 + 4 + 8 and len(set(words)) == len(words)
    assert Lasso([], [{"a"}, set()]) in words
    assert find_counterexample(Eventually(a), Always(Eventually(a)), all_lassos("a", 1, 1))
    assert find_counterexample(Always(Eventually(a)), Not(Eventually(Always(Not(a)))),
                               all_lassos("a", 2, 2)) is None


# --- examples ---------------------------------------------------------------------------


def test_examples_infinite():
    e = frozenset()
    assert evaluate(Eventually(a), loop=[e, {"a"}])
    assert not evaluate(Eventually(a), prefix=[{"a"}] * 0, loop=[e])
    assert evaluate(Always(Eventually(a)), [{"b"}], [e, {"a"}])
    assert not evaluate(Always(Eventually(a)), [{"a"}], [e])
    assert evaluate(Eventually(Always(a)), [e, e], [{"a"}])
    assert evaluate(Until(a, b), [{"a"}, {"a"}], [{"b"}])
    assert not evaluate(Until(a, b), [{"a"}], [{"a"}])  # b never comes
    assert evaluate(WeakUntil(a, b), [{"a"}], [{"a"}])
    assert evaluate(Release(a, b), loop=[{"b"}])
    assert not evaluate(StrongRelease(a, b), loop=[{"b"}])
    assert evaluate(StrongRelease(a, b), [{"b"}], [{"a", "b"}, e])
    assert evaluate(Next(a), [e], [{"a"}]) and evaluate(StrongNext(a), [e], [{"a"}])
    assert evaluate(Next(Next(a)), loop=[{"a"}, e, {"a"}, e])
    assert evaluate(Xor(a, b), loop=[{"a"}]) and not evaluate(Iff(a, b), loop=[{"a"}])
    assert evaluate(Implies(a, b), loop=[e])


def test_examples_finite():
    e = frozenset()
    assert evaluate_finite(Next(a), [e])
    assert not evaluate_finite(StrongNext(a), [e])
    assert evaluate_finite(Always(a), [{"a"}, {"a"}])
    assert not evaluate_finite(Eventually(b), [{"a"}, {"a"}])
    assert not evaluate_finite(Until(a, b), [{"a"}, {"a"}])
    assert evaluate_finite(WeakUntil(a, b), [{"a"}, {"a"}])
    assert evaluate_finite(Release(a, b), [{"b"}, {"b"}])
    assert not evaluate_finite(StrongRelease(a, b), [{"b"}, {"b"}])
    assert evaluate_finite(StrongRelease(a, b), [{"b"}, {"a", "b"}])
    assert evaluate_finite(Always(Next(FALSE)), [e])  # X0 holds exactly at the last position
    assert not evaluate_finite(Always(Next(FALSE)), [e, e])
    assert evaluate_finite(Eventually(Next(FALSE)), [e, e])  # "the trace ends" is detectable
    assert not evaluate_finite(Always(Eventually(a)), [{"a"}, e])


def test_deep_formulas_do_not_recurse():
    f = a
    for i in range(20_000):
        f = [Next, Eventually, Always, lambda x: Until(b, x)][i % 4](f)
    word = [{"a"}, {"b"}]
    assert evaluate(f, [], word) in (True, False)
    assert evaluate_finite(f, word) in (True, False)


def test_many_atoms_and_long_words():
    atoms = [Atom(f"p{i}") for i in range(50)]
    f = And(*(Eventually(p) for p in atoms))
    loop = [{f"p{i}"} for i in range(50)]
    assert evaluate(f, [set()] * 100, loop)
    assert not evaluate(f, [], loop[:-1])
    assert evaluate_finite(f, loop) and not evaluate_finite(f, loop[1:])


# --- errors -------------------------------------------------------------------------------


def test_errors():
    with pytest.raises(ValueError, match="loop"):
        evaluate(a, [{"a"}], [])
    with pytest.raises(ValueError, match="loop"):
        evaluate(a, [{"a"}])
    with pytest.raises(ValueError, match="non-empty"):
        evaluate_finite(a, [])
    with pytest.raises(TypeError, match="str"):
        evaluate(a, loop=["ab"])
    with pytest.raises(TypeError, match="str"):
        evaluate_finite(a, "ab")
    with pytest.raises(TypeError, match="Formula"):
        evaluate("a", loop=[{"a"}])
    with pytest.raises(TypeError, match="mapping"):
        evaluate_finite(a, [{"a": True}])
    with pytest.raises(TypeError, match="atom names"):
        evaluate_finite(a, [{1}])
    with pytest.raises(TypeError):
        evaluate(a, Lasso([], [{"a"}]), [{"a"}])


def test_lasso_accepts_iterables():
    w = Lasso(prefix=[("a", "b")], loop=[set(), frozenset({"c"})])
    assert w.prefix == (frozenset({"a", "b"}),)
    assert w.letter(4) == frozenset({"c"}) and len(w) == 3
    assert w.tail() == Lasso([], [set(), {"c"}])
    assert Lasso([], [{"a"}, {"b"}]).tail() == Lasso([], [{"b"}, {"a"}])
    assert Lasso([{"c"}], [{"a"}, {"b"}]).suffix(4) == Lasso([], [{"b"}, {"a"}])
    assert evaluate(Eventually(c), w) and evaluate(Eventually(c), prefix=w)
