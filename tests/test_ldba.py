"""LDBAs (ltlcore.to_ldba): the language is the formula's (lasso words against ``evaluate``,
product emptiness against ``to_buchi`` of the negation), the structure is limit-deterministic
on every automaton built here, and the co-safe and safety cases need no ε-jump."""

from __future__ import annotations

import random
import re

import pytest
from corpus import CORPUS, needs_corpus
from hoa_reader import read_hoa
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import ATOMS, formulas, lassos

from ltlcore import (
    FALSE,
    Always,
    And,
    Eventually,
    Implies,
    Not,
    Or,
    evaluate,
    is_satisfiable,
    parse,
    random_formulas,
    to_buchi,
)
from ltlcore.automata.buchi import Buchi
from ltlcore.automata.emptiness import accepting_lasso
from ltlcore.automata.errors import AutomatonTooLarge
from ltlcore.automata.guards import cube_holds, mask_of
from ltlcore.automata.ldba import LDBA, NotLimitDeterministic, StateLabel, to_ldba
from ltlcore.hierarchy import is_cosafe, syntactic_classes

ONE_HOT = [frozenset(), *(frozenset((a,)) for a in ATOMS)]
DEEPLTL = ["G F a & G F b & G !c", "F G a", "G F (a & (!b U c))", "G(a -> F b)",
           "G F a & G F b & G F c & G F d & G !e", "F G a & G !b", "G(a -> X(!a U b))"]


def built(f, letters=None, **kw) -> LDBA:
    """``to_ldba`` with its invariants checked (every automaton of these tests goes here)."""
    a = to_ldba(f, letters, **kw)
    assert a.violations() == []
    a.check()
    for q in a.states:
        assert str(a.labels[q])
    return a


def one_hot_lassos(max_prefix: int = 4, max_loop: int = 4):
    letter = st.sampled_from(ONE_HOT)
    return st.tuples(st.lists(letter, max_size=max_prefix),
                     st.lists(letter, min_size=1, max_size=max_loop))


def random_lassos(rng: random.Random, letters, n: int) -> list[tuple[list, list]]:
    return [([rng.choice(letters) for _ in range(rng.randint(0, 4))],
             [rng.choice(letters) for _ in range(rng.randint(1, 4))]) for _ in range(n)]


ALL_LETTERS = [frozenset(a for i, a in enumerate(ATOMS) if m >> i & 1) for m in range(8)]


# ----------------------------------------------------------------------------- language
@settings(max_examples=150, deadline=None)
@given(formulas(max_leaves=10), lassos())
def test_ldba_accepts_exactly_the_models(f, word):
    assert built(f).accepts(*word) == evaluate(f, *word)


@settings(max_examples=100, deadline=None)
@given(formulas(max_leaves=10), lassos())
def test_forced_breakpoint_construction_accepts_exactly_the_models(f, word):
    assert built(f, construction="breakpoint").accepts(*word) == evaluate(f, *word)


@settings(max_examples=100, deadline=None)
@given(formulas(max_leaves=10), one_hot_lassos())
def test_one_hot_ldba_accepts_exactly_the_one_hot_models(f, word):
    assert built(f, "one-hot").accepts(*word) == evaluate(f, *word)


SHAPES = [lambda f, g: And(Always(Eventually(f)), Always(Eventually(g))),
          lambda f, g: Eventually(Always(Or(f, g))),
          lambda f, g: Always(Implies(f, Eventually(g))),
          lambda f, g: And(Always(Eventually(f)), Eventually(Always(g)))]


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(SHAPES), formulas(max_leaves=4), formulas(max_leaves=4), lassos(),
       st.sampled_from([None, "one-hot"]))
def test_recurrence_and_persistence_shapes(shape, f, g, word, letters):
    h = shape(f, g)
    if letters == "one-hot":
        word = tuple([x for x in part if len(x) <= 1] or [frozenset()] for part in word)
    assert built(h, letters).accepts(*word) == evaluate(h, *word)


@pytest.mark.parametrize("size", [5, 10, 20])
def test_random_formulas_of_several_sizes(size):
    rng = random.Random(size)
    for f in random_formulas(ATOMS, 15, size=size, seed=size):
        a = built(f)
        for word in random_lassos(rng, ALL_LETTERS, 30):
            assert a.accepts(*word) == evaluate(f, *word), (str(f), word)


def product(a: LDBA, b: Buchi) -> tuple[list, list] | None:
    """An accepted lasso of the LDBA ∩ the generalised Büchi automaton, or None (empty)."""
    index = {x: i for i, x in enumerate(b.atoms)}
    both = sorted(set(a.atoms) | set(b.atoms))
    allowed = set(a.alphabet())
    letters = []
    for m in range(1 << len(both)):
        x = frozenset(p for i, p in enumerate(both) if m >> i & 1)
        if x & set(a.atoms) in allowed:
            letters.append((x, mask_of(x, a._index), mask_of(x, index)))
    ids = {(a.initial, b.initial): 0}
    order = [(a.initial, b.initial)]
    succ: list[list] = []

    def node(p: tuple[int, int]) -> int:
        if p not in ids:
            ids[p] = len(order)
            order.append(p)
        return ids[p]

    for q, s in order:
        out = [(node((t, s)), 0, None) for t in a.epsilon(q)]
        for x, ma, mb in letters:
            packed = a.move_mask(q, ma)
            for t, marks, cube in b.edges[s]:
                if cube_holds(cube, mb):
                    out.append((node((packed >> 1, t)), packed & 1 | marks << 1, x))
        succ.append(out)
    found = accepting_lasso(succ, 0, 1 | b.all_marks << 1)
    if found is None:
        return None
    return [x for x in found[0] if x is not None], [x for x in found[1] if x is not None]


@settings(max_examples=80, deadline=None)
@given(formulas(max_leaves=9), formulas(max_leaves=5))
def test_language_against_the_tableau_by_product_emptiness(f, g):
    a = built(f)
    bad = product(a, to_buchi(Not(f)))  # L(ldba f) ⊆ L(f)
    assert bad is None, f"the LDBA of {f} accepts {bad}, a model of !{f}"
    bad = product(built(Not(f)), to_buchi(f))  # L(ldba !f) ⊆ L(!f)
    assert bad is None, f"the LDBA of !{f} accepts {bad}, a model of {f}"
    # completeness, probed: the LDBA meets g's automaton exactly when f & g is satisfiable
    assert (product(a, to_buchi(g)) is None) == (is_satisfiable(And(f, g)) is None)


def test_the_product_finds_a_planted_language_difference():
    wrong = built(parse("G F a"))
    assert product(wrong, to_buchi(parse("F G !a"))) is None
    assert product(wrong, to_buchi(parse("G F a & F G !b"))) is not None


def check_corpus(max_atoms: int, max_states: int, max_size: int = 10_000) -> int:
    """Check every corpus formula with at most ``max_atoms`` atoms whose LDBA fits
    ``max_states`` on random lassos; returns how many were checked."""
    rows = [line.split("\t") for line in (CORPUS / "formulas.tsv").read_text().splitlines()
            if line.strip()]
    rng = random.Random(0)
    checked = 0
    for _source, text in rows:
        f = parse(text)
        if len(f.atoms) > max_atoms or f.size > max_size:
            continue
        try:
            a = built(f, max_states=max_states)
        except AutomatonTooLarge as exc:
            assert "more than" in str(exc)
            continue
        atoms = sorted(f.atoms)
        letters = [frozenset(x for i, x in enumerate(atoms) if m >> i & 1)
                   for m in range(1 << len(atoms))]
        for word in random_lassos(rng, letters, 10):
            assert a.accepts(*word) == evaluate(f, *word), (text, word)
        checked += 1
    return checked


@needs_corpus
def test_corpus_formulas_within_the_caps():
    assert check_corpus(max_atoms=3, max_states=200, max_size=30) >= 200


@pytest.mark.slow
@needs_corpus
def test_corpus_formulas_within_the_caps_thorough():
    assert check_corpus(max_atoms=6, max_states=3000) >= 250


# ----------------------------------------------------------------------------- structure
@settings(max_examples=150, deadline=None)
@given(formulas(max_leaves=10))
def test_cosafe_and_safety_formulas_need_no_epsilon_jump(f):
    a = built(f)
    if is_cosafe(f) or "safety" in syntactic_classes(f):
        assert a.is_deterministic, (str(f), a.construction)


@pytest.mark.parametrize("text", DEEPLTL)
def test_deepltl_task_shapes_are_small_and_limit_deterministic(text):
    a = built(parse(text))
    assert len(a) <= 20
    for q in a.states:
        for t in a.epsilon(q):
            assert str(a.labels[t].formula)  # each ε choice prints as a formula


def test_patrol_builds_in_a_handful_of_states():
    a = built(parse("G F a & G F b & G !c"))
    assert len(a) <= 4 and a.is_deterministic
    assert a.is_sink(a.step(a.initial, {"c"}))
    q, accepting = a.transition(a.initial, {"a"})
    assert not a.is_sink(q)


def test_persistence_needs_an_epsilon_jump_into_the_accepting_part():
    a = built(parse("F G a"))
    assert not a.is_deterministic
    assert a.initial not in a.accepting_part
    q = a.step(a.initial, {"a"})
    (jump,) = [t for t in a.epsilon(q)] or a.epsilon(a.initial)
    assert jump in a.accepting_part and a.transition(jump, {"a"}) == (jump, True)
    assert a.is_sink(a.step(jump, set()))
    assert a.labels[jump].part == "accepting" and str(a.labels[jump].formula) == "G a"


def test_the_checker_reports_broken_invariants():
    a = built(parse("F G a"))
    jump = next(t for q in a.states for t in a.epsilon(q))
    leaky = LDBA(a.formula, a.atoms, a.labels, a.accepting_part, a.reads,
                 tuple({**m, **{k: a.initial << 1 for k in m}} if q == jump else m
                       for q, m in enumerate(a.moves)), a.jumps, a.sink, a.construction)
    with pytest.raises(NotLimitDeterministic, match="edge to initial state"):
        leaky.check()
    labels = (StateLabel("initial", a.labels[0].formula),) * len(a)
    wrong = LDBA(a.formula, a.atoms, labels, a.accepting_part, a.reads, a.moves,
                 a.jumps, a.sink, a.construction)
    assert any("label says" in v for v in wrong.violations())


def test_one_hot_letters_prune_what_no_letter_can_do():
    assert len(built(parse("F (a & b)"), "one-hot")) == 1  # only the sink is left
    assert built(parse("F (a & b)"), "one-hot").is_sink(0)
    a = built(parse("G F a & G F b"), "one-hot")
    assert all(len(a.successors(q)) >= 1 for q in a.states)
    with pytest.raises(ValueError, match="not one of this LDBA's letters"):
        a.step(a.initial, {"a", "b"})
    full = built(parse("G F a & G F b"))
    assert sum(len(m) for m in a.moves) <= sum(len(m) for m in full.moves)


def test_explicit_letters_and_their_errors():
    f = parse("G F a & G !b")
    a = built(f, [{"a"}, set(), {"a", "b"}])
    assert a.accepts([], [{"a"}]) and not a.accepts([], [{"a", "b"}])
    with pytest.raises(ValueError, match="'all', 'one-hot'"):
        to_ldba(f, "two-hot")
    with pytest.raises(ValueError, match="at least one letter"):
        to_ldba(f, [])
    with pytest.raises(TypeError, match="Formula"):
        to_ldba("G F a")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="no state 99"):
        a.step(99, {"a"})
    with pytest.raises(TypeError, match="set of atom names"):
        a.step(a.initial, "a")
    with pytest.raises(AutomatonTooLarge, match="more than 2 states"):
        to_ldba(parse("G F (a & (!b U c))"), max_states=2)


def test_unsatisfiable_formula_is_the_sink_alone():
    a = built(parse("G a & F !a"))
    assert len(a) == 1 and a.sink == 0 and a.accepting_word() is None
    assert built(FALSE).is_sink(0)


@settings(max_examples=60, deadline=None)
@given(formulas(max_leaves=9))
def test_accepting_word_is_a_model(f):
    a = built(f)
    word = a.accepting_word()
    assert (word is None) == (is_satisfiable(f) is None)
    if word is not None:
        assert evaluate(f, *word) and a.accepts(*word)


# ----------------------------------------------------------------------------- text forms
def test_hoa_writes_epsilon_jumps_as_unlabelled_edges():
    a = built(parse("F G a & G F b"))
    text = a.to_hoa()
    body = text.split("--BODY--\n")[1].split("--END--")[0].splitlines()
    unlabelled = [line for line in body if re.fullmatch(r"\d+", line)]
    assert len(unlabelled) == sum(len(a.epsilon(q)) for q in a.states) > 0
    labelled = [line for line in body if line.startswith("[")]
    assert len(labelled) == sum(len(a.edges(q)) for q in a.states)
    assert "acc-name: Buchi" in text and "Acceptance: 1 Inf(0)" in text
    assert f"States: {len(a)}" in text and "{0}" in text
    assert "deterministic" in built(parse("G F a")).to_hoa()


@settings(max_examples=60, deadline=None)
@given(st.one_of(formulas(max_leaves=8),
                 st.builds(lambda sh, f, g: sh(f, g), st.sampled_from(SHAPES),
                           formulas(max_leaves=3), formulas(max_leaves=3))), lassos())
def test_the_hoa_text_accepts_exactly_the_models(f, word):
    a = built(f)
    hoa = read_hoa(a.to_hoa())  # read back independently of ltlcore
    assert hoa.states == len(a) and hoa.sets == 1
    assert sum(map(len, hoa.epsilon.values())) == sum(len(a.epsilon(q)) for q in a.states)
    assert hoa.accepts_lasso(*word) == evaluate(f, *word)


def test_dot_shows_parts_accepting_edges_and_jumps():
    text = built(parse("F G a")).to_dot()
    assert text.startswith("digraph") and "style=dashed" in text and "style=bold" in text
    assert "shape=box" in text and "fillcolor=grey" in text
