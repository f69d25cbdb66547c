"""Decision procedures on infinite words: the corpus verdicts, and properties against the
lasso semantics (every witness satisfies what it claims; "unsatisfiable" means no small
lasso satisfies the formula)."""

from __future__ import annotations

import pytest
from corpus import CORPUS, needs_corpus
from hypothesis import given, settings
from strategies import formulas, lassos

from ltlcore import classify, parse
from ltlcore.automata.buchi import AutomatonTooLarge, to_buchi
from ltlcore.automata.decide import equivalent, implies, is_satisfiable, is_valid
from ltlcore.formula import And, Not
from ltlcore.semantics import all_lassos, evaluate, evaluate_many


def read_tsv(name: str) -> list[list[str]]:
    lines = (CORPUS / name).read_text(encoding="utf-8").splitlines()
    return [line.split("\t") for line in lines if line.strip()]


@needs_corpus
def test_equivalent_agrees_with_every_corpus_verdict():
    pairs = read_tsv("equivalences.tsv")
    assert len(pairs) == 543
    wrong = []
    for line, (left, right, verdict) in enumerate(pairs, 1):
        a, b = parse(left), parse(right)
        answer = equivalent(a, b)
        if (answer is True) != (verdict == "equivalent"):
            wrong.append(f"line {line}: {left!r} vs {right!r}: expected {verdict}, "
                         f"got {answer}")
        elif answer is not True:
            prefix, loop = answer
            assert loop and evaluate(a, prefix, loop) != evaluate(b, prefix, loop)
    assert not wrong, "\n".join(wrong)


@needs_corpus
def test_every_corpus_formula_is_decided_or_reported_too_large():
    classes = {"safety", "guarantee", "obligation", "recurrence", "persistence", "reactivity"}
    for _source, text in read_tsv("formulas.tsv"):
        f = parse(text)
        assert classify(f) in classes
        try:
            word = is_satisfiable(f)
            automaton = to_buchi(f, reduce=False)
        except AutomatonTooLarge as exc:  # a clear, documented cap
            assert "more than" in str(exc)
            continue
        assert (word is None) == automaton.is_empty()
        if word is not None:
            assert evaluate(f, *word) and automaton.accepts(*word)


def test_examples():
    assert is_satisfiable(parse("G a & F !a")) is None
    assert is_satisfiable(parse("G F a & F G !a")) is None
    prefix, loop = is_satisfiable(parse("a U (b & X G !a)"))
    assert evaluate(parse("a U (b & X G !a)"), prefix, loop)
    assert is_valid(parse("G F a | F G !a")) is True
    assert implies(parse("G a"), parse("G F a")) is True
    prefix, loop = implies(parse("G F a"), parse("G a"))
    assert evaluate(parse("G F a"), prefix, loop) and not evaluate(parse("G a"), prefix, loop)
    assert equivalent(parse("a W b"), parse("(a U b) | G a")) is True
    word = equivalent(parse("G F a"), parse("F G a"))
    assert evaluate(parse("G F a"), *word) != evaluate(parse("F G a"), *word)


def test_too_large_is_a_clear_error():
    chain = parse(" & ".join(f"G F p{i}" for i in range(3)) + " & G(q -> X X X q)")
    with pytest.raises(AutomatonTooLarge, match="more than 3 states"):
        is_satisfiable(chain, max_states=3)


def test_bad_argument():
    with pytest.raises(TypeError, match="expects a Formula"):
        is_satisfiable("F a")


SMALL = list(all_lassos(("a", "b"), 2, 2))  # every lasso with |u| <= 2, |v| <= 2 over {a, b}


@settings(max_examples=150)
@given(formulas(atoms=("a", "b"), max_leaves=8))
def test_unsatisfiable_exactly_when_no_small_lasso_satisfies(f):
    word = is_satisfiable(f)
    small_models = any(evaluate_many(f, SMALL))
    if word is None:
        assert not small_models
    else:
        assert evaluate(f, *word)


@settings(max_examples=100)
@given(formulas(max_leaves=8), formulas(max_leaves=8))
def test_equivalence_witnesses_distinguish(f, g):
    answer = equivalent(f, g)
    if answer is True:
        found = [w for w in SMALL if evaluate(f, w) != evaluate(g, w)]
        assert not found
    else:
        assert evaluate(f, *answer) != evaluate(g, *answer)
    assert (implies(f, g) is True and implies(g, f) is True) == (answer is True)


@settings(max_examples=100)
@given(formulas(max_leaves=10), lassos())
def test_buchi_accepts_exactly_the_models(f, word):
    assert to_buchi(f).accepts(*word) == evaluate(f, *word)
    assert to_buchi(f).degeneralize().accepts(*word) == evaluate(f, *word)


@settings(max_examples=60)
@given(formulas(max_leaves=8))
def test_formula_and_negation_partition_the_words(f):
    assert is_satisfiable(And(f, Not(f))) is None
    assert (is_satisfiable(f) is None) == (is_valid(Not(f)) is True)


def test_automata_modules_import_only_lark_and_the_standard_library():
    import subprocess
    import sys

    code = ("import sys, ltlcore, ltlcore.automata.hoa, ltlcore.cli; "
            "names = {m.split('.')[0] for m in sys.modules}; "
            "print(sorted(n for n in names if n not in sys.stdlib_module_names "
            "and n not in ('ltlcore', 'lark') and not n.startswith('_')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.slow
@settings(max_examples=2000)
@given(formulas(max_leaves=14))
def test_unsatisfiable_exactly_when_no_small_lasso_satisfies_thorough(f):
    word = is_satisfiable(f)
    if word is None:
        assert not any(evaluate_many(f, SMALL))
    else:
        assert evaluate(f, *word) and to_buchi(f).accepts(*word)
