"""Printers: Spot syntax re-parses to the same object with minimal parentheses; Unicode and
LaTeX renderings never crash (and Unicode re-parses too)."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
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
from ltlcore.parser import ParseError, parse
from ltlcore.printer import quote_atom, to_latex, to_spot, to_unicode

a, b, c, d = Atom("a"), Atom("b"), Atom("c"), Atom("d")

ODD_ATOMS = (
    "Fa", "F", "GF", "X", "true", "False", "U", "V", "xor", "first_match", "a b", 'q"x',
    "back\\slash", "X0", "F100ZX", "aUb", "é", "a\nb", "0", "1", "Falsey", "_", ".", "p_1.2",
    "/* c */", "a&b", "(", '"', "\\",
)


@pytest.mark.parametrize("f, text", [
    (TRUE, "1"), (FALSE, "0"), (a, "a"), (Not(a), "!a"), (Next(a), "X a"),
    (StrongNext(a), "X[!] a"), (Eventually(a), "F a"), (Always(a), "G a"),
    (Always(Implies(a, Eventually(b))), "G(a -> F b)"), (Until(Not(a), b), "!a U b"),
    (Always(Eventually(a)), "GF a"), (Eventually(Not(a)), "F!a"), (Not(Eventually(a)), "!F a"),
    (Eventually(TRUE), "F 1"), (Not(TRUE), "!1"), (Next(StrongNext(a)), "XX[!] a"),
    (StrongNext(Next(a)), "X[!]X a"), (Eventually(Until(a, b)), "F(a U b)"),
    (Until(Eventually(a), b), "F a U b"), (And(a, b, c), "a & b & c"),
    (Or(And(a, b), c), "a & b | c"), (And(Or(a, b), c), "(a | b) & c"),
    (And(a, Until(b, c)), "a & b U c"), (Until(And(a, b), c), "(a & b) U c"),
    (Until(a, Until(b, c)), "a U b U c"), (Until(Until(a, b), c), "(a U b) U c"),
    (Release(a, WeakUntil(b, StrongRelease(c, d))), "a R b W c M d"),
    (Xor(Xor(a, b), c), "a xor b xor c"), (Xor(a, Xor(b, c)), "a xor (b xor c)"),
    (Or(a, Xor(b, c)), "a | b xor c"), (Xor(Or(a, b), c), "(a | b) xor c"),
    (Xor(And(a, b), c), "a & b xor c"), (And(Xor(a, b), c), "(a xor b) & c"),
    (Implies(a, Implies(b, c)), "a -> b -> c"), (Implies(Implies(a, b), c), "(a -> b) -> c"),
    (Iff(a, Implies(b, c)), "a <-> b -> c"), (Implies(Iff(a, b), c), "(a <-> b) -> c"),
    (Implies(Or(a, b), And(c, d)), "a | b -> c & d"), (Not(And(a, b)), "!(a & b)"),
    (Atom("door open"), '"door open"'), (Atom("Fa"), '"Fa"'), (Atom("true"), '"true"'),
    (Atom('q"x'), r'"q\"x"'), (Atom("X0"), "X0"), (Next(Atom("X0")), "X X0"),
    (Eventually(Atom("F")), 'F "F"'),
])
def test_spot_examples(f, text):
    assert to_spot(f) == str(f) == text
    assert parse(text) is f


@pytest.mark.parametrize("name", ODD_ATOMS)
def test_odd_atoms_round_trip(name):
    f = Until(Not(Atom(name)), Eventually(Atom(name)))
    assert parse(str(f)) is f
    assert parse(quote_atom(name)) is Atom(name)


@settings(max_examples=100)
@given(st.text(min_size=1, max_size=12))
def test_any_atom_name_round_trips(name):
    assert parse(quote_atom(name)) is Atom(name)
    assert parse(f"X {quote_atom(name)} U {quote_atom(name)}") is Until(Next(Atom(name)),
                                                                        Atom(name))


@given(formulas())
def test_print_parse_round_trip(f):
    assert parse(str(f)) is f


@given(formulas(atoms=("Fa", "true", "a b", "X0", "U", 'q"x')))
def test_print_parse_round_trip_odd_atoms(f):
    assert parse(str(f)) is f


def _paren_pairs(text: str) -> list[tuple[int, int]]:
    """Matching '(' ')' index pairs outside quoted atoms."""
    pairs, open_at = [], []
    for m in re.finditer(r'"(?:[^"\\]|\\.)*"|[()]', text):
        if m.group() == "(":
            open_at.append(m.start())
        elif m.group() == ")":
            pairs.append((open_at.pop(), m.start()))
    return pairs


@settings(max_examples=150)
@given(formulas())
def test_parentheses_are_minimal(f):
    text = str(f)
    for i, j in _paren_pairs(text):
        stripped = text[:i] + " " + text[i + 1:j] + " " + text[j + 1:]
        try:
            assert parse(stripped) is not f, f"removable parentheses in {text!r}"
        except ParseError:
            pass


@given(formulas(atoms=("a", "b", "door open", "x_1", "Fa", "^{}%$#&~\\")))
def test_unicode_and_latex_never_crash(f):
    uni, tex = to_unicode(f), to_latex(f)
    assert isinstance(uni, str) and isinstance(tex, str)
    assert parse(uni) is f


@pytest.mark.parametrize("f, uni, tex", [
    (Always(Implies(a, Eventually(b))), "□(a → ◇b)", r"\Box(a \rightarrow \Diamond b)"),
    (Until(Not(a), StrongNext(b)), "¬a 𝖴 Ⓧb", r"\lnot a \mathbin{\mathsf{U}} \bigcirc^{!} b"),
    (Or(Xor(a, TRUE), Iff(Next(b), FALSE)), "a ⊕ ⊤ ∨ (◯b ↔ ⊥)",
     r"a \oplus \top \lor (\bigcirc b \leftrightarrow \bot)"),
    (And(Atom("door_open"), Atom("a b")), 'door_open ∧ "a b"',
     r"\mathit{door\_open} \land \mathit{a\ b}"),
])
def test_unicode_latex_examples(f, uni, tex):
    assert to_unicode(f) == uni and to_latex(f) == tex


def test_deep_formulas_print_iteratively():
    f = a
    for _ in range(15000):
        f = Not(Until(f, b))
    text = str(f)
    assert text.startswith("!(!(") and parse(text) is f
    assert len(to_latex(f)) > len(text) and to_unicode(f).startswith("¬(¬(")


def test_wide_conjunction_prints():
    f = And(Atom(f"p{i}") for i in range(20000))
    assert parse(str(f)) is f
    assert to_unicode(f).count("∧") == 19999
