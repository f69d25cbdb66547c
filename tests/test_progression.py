"""Bacchus–Kabanza progression: the progression theorem on lasso words, per-operator
examples, the cache (keys, bounds, statistics) and input errors."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import assignments, formulas, lassos

import ltlcore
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
from ltlcore.progression import Progressor, progress, progress_raw, progress_trace
from ltlcore.semantics import Lasso, evaluate

a, b, c, d = Atom("a"), Atom("b"), Atom("c"), Atom("d")
RAW = Progressor(simplify=False)
A, B, AB, NONE = frozenset("a"), frozenset("b"), frozenset("ab"), frozenset()


# --- the progression theorem --------------------------------------------------------------


@given(formulas(), lassos())
def test_progression_theorem(f, word):
    """sigma |= f  iff  sigma[1:] |= prog(f, sigma[0]), with and without the simplifier."""
    lasso = Lasso(*word)
    expected = evaluate(f, lasso)
    tail = lasso.tail()
    assert evaluate(RAW.progress(f, lasso.letter(0)), tail) == expected
    assert evaluate(progress(f, lasso.letter(0)), tail) == expected


@given(formulas(), lassos(), st.integers(0, 8))
def test_progression_along_a_prefix(f, word, k):
    """Progressing through the first k letters leaves what the k-th suffix must satisfy."""
    lasso = Lasso(*word)
    g, suffix = f, lasso
    for step in progress_trace(f, lasso.unroll(k)):
        suffix = suffix.tail()
        g = step
    assert evaluate(g, suffix) == evaluate(f, lasso)
    assert len(progress_trace(f, lasso.unroll(k))) == k


@given(formulas(), assignments(), assignments())
def test_cache_key_ignores_irrelevant_atoms(f, sigma, extra):
    """Atoms outside f never change the result, whatever container carries the assignment."""
    relevant = sigma & f.atoms
    noise = {x + "_noise" for x in extra}
    expected = RAW.progress(f, relevant)
    assert RAW.progress(f, set(sigma | noise) & f.atoms | noise) is expected
    assert RAW.progress(f, frozenset(relevant | noise)) is expected
    assert RAW.progress(f, list(relevant)) is expected
    assert progress_raw(f, relevant) is expected


PROPOSITIONAL = (Not, And, Or, Xor, Implies, Iff)
propositional = st.recursive(
    st.sampled_from([a, b, c, TRUE, FALSE]),
    lambda kids: st.one_of(
        kids.map(Not),
        st.tuples(st.sampled_from(PROPOSITIONAL[1:]), kids, kids).map(lambda t: t[0](t[1], t[2])),
    ),
    max_leaves=10,
)


@given(propositional, assignments())
def test_propositional_formulas_progress_to_their_truth_value(f, sigma):
    """Without temporal operators progression is evaluation, and the result is 1 or 0 exactly."""
    expected = TRUE if evaluate(f, loop=[sigma]) else FALSE
    assert RAW.progress(f, sigma) is expected
    assert progress(f, sigma) is expected


@given(formulas(), assignments())
def test_constant_raw_results_survive_simplification(f, sigma):
    raw = RAW.progress(f, sigma)
    if raw.is_constant:
        assert progress(f, sigma) is raw


# --- examples per operator ------------------------------------------------------------------

EXAMPLES = [
    (TRUE, NONE, TRUE),
    (FALSE, A, FALSE),
    (a, A, TRUE),
    (a, B, FALSE),
    (Not(a), A, FALSE),
    (Not(a), NONE, TRUE),
    (And(a, b), AB, TRUE),
    (And(a, b), A, FALSE),
    (Or(a, b), B, TRUE),
    (Or(a, b), NONE, FALSE),
    (Next(a), NONE, a),
    (StrongNext(And(a, b)), NONE, And(a, b)),
    (Next(Next(b)), A, Next(b)),
    (Eventually(a), A, TRUE),
    (Eventually(a), B, Eventually(a)),
    (Always(a), NONE, FALSE),
    (Always(a), A, Always(a)),
    (Until(a, b), B, TRUE),
    (Until(a, b), A, Until(a, b)),
    (Until(a, b), NONE, FALSE),
    (Release(a, b), AB, TRUE),
    (Release(a, b), B, Release(a, b)),
    (Release(a, b), A, FALSE),
    (WeakUntil(a, b), B, TRUE),
    (WeakUntil(a, b), A, WeakUntil(a, b)),
    (WeakUntil(a, b), NONE, FALSE),
    (StrongRelease(a, b), AB, TRUE),
    (StrongRelease(a, b), B, StrongRelease(a, b)),
    (StrongRelease(a, b), NONE, FALSE),
    (Xor(a, b), A, TRUE),
    (Xor(a, b), AB, FALSE),
    (Xor(a, Next(b)), A, Not(b)),
    (Implies(a, b), NONE, TRUE),
    (Implies(a, b), A, FALSE),
    (Implies(a, Next(b)), A, b),
    (Iff(a, b), NONE, TRUE),
    (Iff(a, b), B, FALSE),
    (Iff(a, Next(c)), NONE, Not(c)),
    (Not(Next(a)), NONE, Not(a)),
    # the paper's example: F(R & F G) progresses to F G once R holds
    (Eventually(And(a, Eventually(b))), A, Or(Eventually(b), Eventually(And(a, Eventually(b))))),
    (And(Eventually(And(a, Eventually(b))), Eventually(c)), frozenset("c"),
     Eventually(And(a, Eventually(b)))),
    (Until(Not(a), And(b, Until(Not(c), d))), B,
     Or(Until(Not(c), d), Until(Not(a), And(b, Until(Not(c), d))))),
    (Until(Not(a), And(b, Until(Not(c), d))), A, FALSE),
    (Until(Not(a), And(b, Until(Not(c), d))), frozenset("bd"), TRUE),
]


@pytest.mark.parametrize("f,sigma,expected", EXAMPLES, ids=[str(i) for i in range(len(EXAMPLES))])
def test_examples(f, sigma, expected):
    assert RAW.progress(f, sigma) is expected
    got = progress(f, sigma)
    if expected.is_constant:
        assert got is expected
    letters = [set(), {"a"}, {"b"}, {"c"}, {"b", "d"}, {"a", "b", "c", "d"}]
    words = [([], [x]) for x in letters] + [([x], [y, set()]) for x in letters for y in letters]
    for prefix, loop in words:  # the simplified result means the same as the raw one
        assert evaluate(got, prefix, loop) == evaluate(expected, prefix, loop)


def test_unsimplified_progression_keeps_the_obligation():
    """F(a & F b) with a: F b | F(a & F b) before simplification (constant folding only)."""
    f = Eventually(And(a, Eventually(b)))
    assert progress_raw(f, A) is Or(Eventually(b), f)
    assert progress_raw(Always(Eventually(a)), A) is Always(Eventually(a))
    assert progress_raw(Always(Eventually(a)), NONE) is And(Eventually(a), Always(Eventually(a)))


def test_shared_subformulas_and_x_operands():
    shared = Eventually(a)
    f = And(Or(shared, b), Or(shared, c), Next(Until(d, shared)))
    assert progress_raw(f, A) is Until(d, shared)
    assert progress_raw(f, NONE) is And(shared, Until(d, shared))  # F a & F a deduplicated


def test_deep_formulas_do_not_recurse():
    f = a
    for i in range(20_000):
        f = [Next, Eventually, Always, lambda x: Until(b, x)][i % 4](f)
    r = RAW.progress(f, A)
    assert r is not None
    assert evaluate(r, [], [{"a"}, {"b"}]) == evaluate(f, [{"a"}], [{"a"}, {"b"}])


# --- cache ------------------------------------------------------------------------------------


def test_cache_hits_return_the_same_object_and_count_misses():
    p = Progressor(simplify=False)
    f = And(Eventually(a), Eventually(b))
    r1 = p.progress(f, frozenset({"a", "z"}))
    assert p.cache_info().misses == 1
    assert p.progress(f, {"a"}) is r1
    assert p.progress(f, ["a", "y"]) is r1
    assert p.progress(f, frozenset({"a"})) is r1
    assert p(f, A) is r1
    assert p.cache_info().misses == 1 and p.cache_info().currsize == 1
    p.progress(f, NONE)
    p.progress(f, frozenset({"q"}))
    assert p.cache_info().misses == 2
    p.clear_cache()
    assert p.cache_info().currsize == 0 and p.cache_info().formulas == 0
    assert p.progress(f, A) is r1  # hash-consing: recomputed, identical


def test_cache_is_bounded():
    p = Progressor(maxsize=50, simplify=False)
    fs = [Eventually(Atom(f"p{i}")) for i in range(300)]
    for f in fs:
        p.progress(f, NONE)
        p.progress(f, {f.children[0].name})
        assert p.cache_info().currsize <= 50
    info = p.cache_info()
    assert info.evictions > 0 and info.maxsize == 50
    for f in fs:  # evicted entries are recomputed correctly
        assert p.progress(f, {f.children[0].name}) is TRUE
        assert p.progress(f, NONE) is f


def test_module_level_cache_interface():
    info = progress.cache_info()
    assert info.maxsize >= 1 and info.currsize >= 0
    assert isinstance(progress.progressor, Progressor)


def test_progress_trace():
    f = And(Eventually(And(a, Eventually(b))), Eventually(c))
    steps = [set(), {"a"}, {"b"}, {"c"}, set()]
    raw = RAW.trace(f, steps)
    assert raw[0] is f and raw[2] is Eventually(c) and raw[3:] == [TRUE, TRUE]
    out = progress_trace(f, steps)
    assert len(out) == 5 and out[3] is TRUE and out[4] is TRUE
    assert progress_trace(Always(Not(a)), [set(), {"a"}, set()])[1:] == [FALSE, FALSE]
    assert progress_trace(f, []) == []


def test_custom_simplifier_is_used():
    p = Progressor(simplify=lambda g: TRUE if g.op is ltlcore.Op.OR else g)
    assert p.progress(Eventually(And(a, Eventually(b))), A) is TRUE


# --- errors ----------------------------------------------------------------------------------


def test_errors():
    with pytest.raises(TypeError, match="str"):
        progress(Eventually(a), "ab")
    with pytest.raises(TypeError, match="Formula"):
        progress("F a", {"a"})
    with pytest.raises(TypeError, match="Formula"):
        progress(None, frozenset())
    with pytest.raises(TypeError):
        progress(Eventually(a), None)
    with pytest.raises(TypeError, match="mapping"):
        progress(Eventually(a), {"a": False})
    with pytest.raises(TypeError, match="str"):
        progress_trace(Eventually(a), "ab")
    with pytest.raises(TypeError, match=r"trace\[1\]"):
        progress_trace(Eventually(a), [{"b"}, "ab"])
    with pytest.raises(ValueError, match="maxsize"):
        Progressor(maxsize=0)
    with pytest.raises(TypeError, match="simplify"):
        Progressor(simplify="yes")


# --- simplified progression built bottom-up ---------------------------------------------------


@given(formulas(), assignments())
def test_simplified_results_are_normal_forms(f, sigma):
    """progress() builds its result with the simplifier's smart constructor: a fixpoint."""
    from ltlcore.progression import progress_normal
    from ltlcore.simplifier import clear_caches, simplify

    r = progress(f, sigma)
    assert simplify(r) is r
    assert progress_normal(f, frozenset(sigma) & f.atoms) is r
    clear_caches()  # not an artefact of the simplifier's caches
    assert progress_normal(f, frozenset(sigma) & f.atoms) is r


def test_subformula_results_are_cached():
    """After one step the conjuncts' own progressions are stored (the next step reuses them)."""
    p = Progressor()
    s1, s2 = Eventually(And(a, Eventually(b))), Eventually(And(c, Eventually(d)))
    r = p.progress(And(s1, s2), A)
    info = p.cache_info()
    assert info.misses == 1 and info.currsize >= 3 and info.formulas >= 3
    assert p.progress(s2, A) is s2 and p.progress(s1, A) is Eventually(b)
    assert p.cache_info().misses == 1  # both answered from the stored subformula results
    assert r is ltlcore.simplify(And(Eventually(b), s2))


def test_deep_simplified_progression_does_not_recurse():
    f = a
    for i in range(20_000):
        f = [Eventually, lambda x: And(b, x), Always, lambda x: Until(c, x)][i % 4](f)
    r = progress(f, A)
    assert r is not None and progress(r, NONE) is not None


def test_deep_chains_over_distinct_atoms_progress_in_linear_time_and_soundly():
    """Above the eager-atoms height, subformulas are progressed uncached (no per-node atom
    sets); the result must still equal simplify(progress_raw(...))."""
    from ltlcore.simplifier import simplify

    chain = ltlcore.parse(" U ".join(f"r{i}" for i in range(300)))
    for letter in (set(), {"r0"}, {"r1"}, {"r299"}, {"r0", "r150", "r299"}):
        got = Progressor().progress(chain, letter)
        assert got is simplify(progress_raw(chain, frozenset(letter))), letter
    big = ltlcore.parse(" U ".join(f"r{i}" for i in range(30_000)))
    assert progress(big, {"r1"}).size < 2 * big.size
