"""Syntactic Manna–Pnueli classes: hand-checked cases, duality, and agreement with the trace
semantics where semantics decides (good prefixes of guarantee formulas, bad prefixes of safety
formulas, found by progression along lasso words)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from strategies import formulas, lassos

from ltlcore import (
    FALSE,
    TRUE,
    Always,
    Eventually,
    Not,
    classify,
    evaluate,
    is_cosafe,
    parse,
    progress,
)
from ltlcore.cli import main
from ltlcore.hierarchy import CLASSES, syntactic_classes

HAND_CHECKED = [
    ("a", "guarantee"), ("true", "guarantee"), ("X !a", "guarantee"),
    ("F a", "guarantee"), ("a U b", "guarantee"), ("a M b", "guarantee"),
    ("F(a & F b) & !c U d", "guarantee"), ("X[!] F a", "guarantee"),
    ("G a", "safety"), ("a W b", "safety"), ("a R b", "safety"), ("G(a -> X b)", "safety"),
    ("!(F a)", "safety"), ("F a -> G b", "safety"), ("G !a & b W c", "safety"),
    ("G a | F b", "obligation"), ("(G a) U b", "obligation"), ("a <-> F b", "obligation"),
    ("F a & G b", "obligation"),
    ("G F a", "recurrence"), ("G(a -> F b)", "recurrence"), ("G(a | F b) U c", "recurrence"),
    ("F a M G F b", "recurrence"),
    ("F G a", "persistence"), ("!(G F a)", "persistence"), ("F(a & X G b)", "persistence"),
    ("F G a | G F b", "reactivity"), ("G F a -> G F b", "reactivity"),
    ("G F a <-> F a", "reactivity"),
]


@pytest.mark.parametrize("text, expected", HAND_CHECKED)
def test_hand_checked_classes(text, expected):
    assert classify(parse(text)) == expected
    assert is_cosafe(parse(text)) == (expected == "guarantee")


def test_class_sets_are_nested():
    names = syntactic_classes(parse("G a"))
    assert names == {"safety", "obligation", "recurrence", "persistence", "reactivity"}
    assert syntactic_classes(parse("F G a | G F b")) == {"reactivity"}


def test_deep_formula_does_not_recurse():
    f = parse("a")
    for _ in range(3000):
        f = Eventually(Not(Not(f)))
    assert classify(f) == "guarantee"
    assert classify(Always(f)) == "recurrence"


def test_not_a_formula_is_a_type_error():
    with pytest.raises(TypeError, match="Formula"):
        classify("F a")


DUAL = {"safety": "guarantee", "guarantee": "safety", "recurrence": "persistence",
        "persistence": "recurrence", "obligation": "obligation", "reactivity": "reactivity"}


@settings(max_examples=300, deadline=None)
@given(formulas())
def test_negation_swaps_the_dual_classes(f):
    assert syntactic_classes(Not(f)) == {DUAL[c] for c in syntactic_classes(f)}
    assert classify(f) in CLASSES


def _progress_decides(f, prefix, loop):
    """Progress ``f`` along ``prefix loop^ω``: TRUE or FALSE when a finite prefix decides it,
    None when progression cycles (it never will: states repeat at the same loop position)."""
    for letter in prefix:
        f = progress(f, letter)
        if f is TRUE or f is FALSE:
            return f
    seen = set()
    while True:
        for i, letter in enumerate(loop):
            if (f, i) in seen:
                return None
            seen.add((f, i))
            f = progress(f, letter)
            if f is TRUE or f is FALSE:
                return f


@settings(max_examples=400, deadline=None)
@given(formulas(max_leaves=8), lassos())
def test_guarantee_formulas_that_hold_have_a_good_prefix(f, word):
    prefix, loop = word
    if is_cosafe(f) and evaluate(f, prefix, loop):
        assert _progress_decides(f, prefix, loop) is TRUE


@settings(max_examples=400, deadline=None)
@given(formulas(max_leaves=8), lassos())
def test_safety_formulas_that_fail_have_a_bad_prefix(f, word):
    prefix, loop = word
    if "safety" in syntactic_classes(f) and not evaluate(f, prefix, loop):
        assert _progress_decides(f, prefix, loop) is FALSE


def test_the_property_can_fail_for_formulas_outside_the_class():
    """G F a holds on (a)^ω but no finite prefix shows it: the check above is not vacuous."""
    f = parse("G F a")
    assert evaluate(f, [], [frozenset("a")]) and _progress_decides(f, [], [frozenset("a")]) is None
    g = parse("F G a")
    assert not evaluate(g, [], [frozenset()]) and _progress_decides(g, [], [frozenset()]) is None


def test_ltl_class_command(capsys):
    assert main(["class", "G(a -> F b)"]) == 0
    assert capsys.readouterr().out.strip() == "recurrence"
    assert main(["class", "--all", "G a"]) == 0
    assert capsys.readouterr().out.split() == ["safety", "obligation", "recurrence",
                                               "persistence", "reactivity"]
    assert main(["class", "F(a"]) == 2
    assert "line 1, column" in capsys.readouterr().err
