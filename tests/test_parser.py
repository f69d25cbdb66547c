"""Parser: every grammar rule, Spot's lexical rules, precedence traps, errors, deep input."""

from __future__ import annotations

import pytest
from corpus import CORPUS, needs_corpus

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
from ltlcore.lexer import is_plain_name
from ltlcore.parser import ParseError, parse, parse_uncached

a, b, c, d = Atom("a"), Atom("b"), Atom("c"), Atom("d")


@pytest.mark.parametrize("text, expected", [
    # constants, any case, and 1/0
    ("true", TRUE), ("TRUE", TRUE), ("True", TRUE), ("tRuE", TRUE), ("1", TRUE),
    ("false", FALSE), ("FALSE", FALSE), ("False", FALSE), ("0", FALSE),
    # atoms
    ("a", a), ("p11011", Atom("p11011")), ("_a_", Atom("_a_")), (".b.", Atom(".b.")),
    ("light_on", Atom("light_on")), ("trueish", Atom("trueish")), ("xora", Atom("xora")),
    ("Ua", Atom("Ua")), ("aUb", Atom("aUb")), ("Rx", Atom("Rx")), ("Vanille", Atom("Vanille")),
    ('"door open"', Atom("door open")), ('"GFa"', Atom("GFa")), ('"true"', Atom("true")),
    (r'"a\"b"', Atom('a"b')), (r'"back\\slash"', Atom("back\\slash")),
    ('"a < b"', Atom("a < b")), ('"/* not a comment */"', Atom("/* not a comment */")),
    ('"two\nlines"', Atom("two\nlines")),
    # unary operators, all spellings
    ("!a", Not(a)), ("~a", Not(a)), ("X a", Next(a)), ("()a", Next(a)), ("X[!]a", StrongNext(a)),
    ("X[!] a", StrongNext(a)), ("F a", Eventually(a)), ("<>a", Eventually(a)),
    ("G a", Always(a)), ("[]a", Always(a)), ("!!a", Not(Not(a))), ("X(a)", Next(a)),
    # binary operators, all spellings
    ("a & b", And(a, b)), ("a && b", And(a, b)), (r"a /\ b", And(a, b)),
    ("a | b", Or(a, b)), ("a || b", Or(a, b)), (r"a \/ b", Or(a, b)),
    ("a xor b", Xor(a, b)), ("a ^ b", Xor(a, b)),
    ("a -> b", Implies(a, b)), ("a --> b", Implies(a, b)), ("a => b", Implies(a, b)),
    ("a <-> b", Iff(a, b)), ("a <--> b", Iff(a, b)), ("a <=> b", Iff(a, b)),
    ("a U b", Until(a, b)), ("a R b", Release(a, b)), ("a V b", Release(a, b)),
    ("a W b", WeakUntil(a, b)), ("a M b", StrongRelease(a, b)),
    # n-ary flattening
    ("a & b & c", And(a, b, c)), ("(a & b) & c", And(a, b, c)), ("a & (b & c)", And(a, b, c)),
    ("a | b | c | d", Or(a, b, c, d)),
])
def test_rules(text, expected):
    assert parse(text) is expected


@pytest.mark.parametrize("text, expected", [
    # Spot: a name starting with F, G or X is that operator on the rest unless a digit follows
    ("GFa", Always(Eventually(a))), ("FINISHED", Eventually(Atom("INISHED"))),
    ("X0", Atom("X0")), ("F100ZX", Atom("F100ZX")), ("FX100", Eventually(Atom("X100"))),
    ("Fa", Eventually(a)), ("Fab", Eventually(Atom("ab"))),
    ("Ftrue", Eventually(TRUE)), ("XFalse", Next(FALSE)), ("F_1", Eventually(Atom("_1"))),
    ("FFG__GFF", Eventually(Eventually(Always(Atom("__GFF"))))),
    ("X0 U X1", Until(Atom("X0"), Atom("X1"))), ("Fa U b", Until(Eventually(a), b)),
    ('X"X"', Next(Atom("X"))), ('X"U"', Next(Atom("U"))), ("XX[!]a", Next(StrongNext(a))),
    ("GX[!]Fa", Always(StrongNext(Eventually(a)))), ("X[!]X[!]a", StrongNext(StrongNext(a))),
    ("X[!]F a", StrongNext(Eventually(a))), ("G!a", Always(Not(a))),
    # flex's longest match: a constant beats the F of FALSE; a longer atom beats a constant
    ("XFalse", Next(FALSE)), ("FALSE", FALSE), ("Gtruex", Always(Atom("truex"))),
    ("X[]a", Next(Always(a))), ("X [!] a", StrongNext(a)), ("X[ !]a", StrongNext(a)),
    # right after an atom or ')', names cannot start with M U R V W (Spot's not_prop state)
    ("a Ub", Until(a, b)), ("a UFXb", Until(a, Eventually(Next(b)))), ("(a)Rb", Release(a, b)),
    ("a Wb", WeakUntil(a, b)), ("a Mb", StrongRelease(a, b)), ('"a"Ub', Until(a, b)),
    ("a xor b", Xor(a, b)), ("a U1", Until(a, TRUE)),
    # Spot's Unicode operators, plus the sans-serif letters of ltlcore's Unicode printer
    ("□◇a", Always(Eventually(a))), ("¬a ∧ ⊤ ∨ ⊥", Or(And(Not(a), TRUE), FALSE)),
    ("◯a → ○b ↔ c", Implies(Next(a), Iff(Next(b), c))), ("Ⓧa", StrongNext(a)),
    ("a 𝖴 b 𝖱 c 𝖶 d 𝖬 a", Until(a, Release(b, WeakUntil(c, StrongRelease(d, a))))),
    ("a ⊕ b ⇒ c ⇔ d", Implies(Xor(a, b), Iff(c, d))),
])
def test_fgx_lexical_rule(text, expected):
    assert parse(text) is expected


def test_bare_operator_chains():
    assert parse("F b") is Eventually(b)
    assert parse("F(b)") is Eventually(b)
    assert parse("GF b") is Always(Eventually(b))
    assert parse("GFX (a)") is Always(Eventually(Next(a)))
    assert parse("G" * 1000 + "a").height == 1001


@pytest.mark.parametrize("text, expected", [
    ("a & b U c", And(a, Until(b, c))),
    ("F a U b", Until(Eventually(a), b)),
    ("!a U b", Until(Not(a), b)),
    ("a U !b & c", And(Until(a, Not(b)), c)),
    ("a | b ^ c", Or(a, Xor(b, c))),
    ("a ^ b & c", Xor(a, And(b, c))),
    ("a & b ^ c | d", Or(Xor(And(a, b), c), d)),
    ("d | c ^ b & a", Or(d, Xor(c, And(b, a)))),
    ("a ^ b ^ c", Xor(Xor(a, b), c)),
    ("a -> b -> c", Implies(a, Implies(b, c))),
    ("a <-> b <-> c", Iff(a, Iff(b, c))),
    ("a -> b <-> c", Implies(a, Iff(b, c))),
    ("a <-> b -> c", Iff(a, Implies(b, c))),
    ("a | b -> c & d", Implies(Or(a, b), And(c, d))),
    ("a U b U c", Until(a, Until(b, c))),
    ("a U b R c W d", Until(a, Release(b, WeakUntil(c, d)))),
    ("a M b U c", StrongRelease(a, Until(b, c))),
    ("(a U b) U c", Until(Until(a, b), c)),
    ("G a -> F b", Implies(Always(a), Eventually(b))),
    ("X a & b", And(Next(a), b)),
    ("!a & b", And(Not(a), b)),
    ("!(a & b)", Not(And(a, b))),
    ("F G a U X b", Until(Eventually(Always(a)), Next(b))),
    ("a R ome V anille", Release(a, Release(Atom("ome"), Atom("anille")))),
    ("  ab & ac | ad ^ af",
     Or(And(Atom("ab"), Atom("ac")), Xor(Atom("ad"), Atom("af")))),
    ("((([]<>()p12))   )", Always(Eventually(Next(Atom("p12"))))),
])
def test_precedence(text, expected):
    assert parse(text) is expected


@pytest.mark.parametrize("text", [
    "a /* c */ & b", "a /* outer /* inner */ still comment */ & b", "/**/a & b/* end */",
    "a\n/* multi\nline */ &\tb", "a &/* x */b",
])
def test_comments_and_whitespace(text):
    assert parse(text) is And(a, b)


def test_comment_separates_tokens():
    assert parse("G/**/Fa") is Always(Eventually(a))
    with pytest.raises(ParseError):
        parse("a/**/b")


def test_error_message_format():
    with pytest.raises(ParseError) as info:
        parse("a & ( )")
    e = info.value
    assert (e.line, e.column, e.found) == (1, 7, ")")
    assert "atom" in e.expected
    assert str(e) == (
        "line 1, column 7: unexpected ')'; expected a formula "
        "(atom, constant, '(' or a unary operator)\n  a & ( )\n        ^"
    )
    assert isinstance(e, ValueError)


def test_error_on_line_three():
    with pytest.raises(ParseError) as info:
        parse("G(a ->\n   F b) &\n  & c")
    e = info.value
    assert (e.line, e.column, e.found) == (3, 3, "&")
    assert str(e).endswith("\n    & c\n    ^")


@pytest.mark.parametrize("text, line, column, words", [
    ("", 1, 1, "end of input"),
    ("   ", 1, 1, "end of input"),
    ("/* only a comment */", 1, 1, "end of input"),
    ("a &", 1, 4, "end of input"),
    ("(a", 1, 3, "expected ')'"),
    ("a b", 1, 3, "binary operator"),
    ("a )", 1, 3, "unexpected ')'"),
    ("F", 1, 2, "end of input"),
    ("a U", 1, 4, "expected a formula"),
    ("a * b", 1, 3, "unexpected character '*'"),
    ("a /* open", 1, 3, "unterminated comment"),
    ("a /* /* */", 1, 3, "unterminated comment"),
    ('a & "open', 1, 5, "unterminated quoted atom"),
    ('""', 1, 1, "empty quoted atom"),
    ("Fxor b", 1, 2, "unexpected 'xor'"),
    ("a U U b", 1, 5, "unexpected 'U'"),
    ("10", 1, 2, "unexpected '0'"),
    ("a -> -> b", 1, 6, "unexpected '->'"),
    ("a [!]", 1, 3, "unexpected '[!]'"),
    ("X[2] a", 1, 2, "unexpected character '['"),
    ("FALSEx", 1, 6, "unexpected 'x'"),
    ("FALSE2", 1, 6, "unexpected character '2'"),
    ("a aUb", 1, 3, "unexpected 'aUb'"),
    ("\n\n  a b", 3, 5, "unexpected 'b'"),
])
def test_errors(text, line, column, words):
    with pytest.raises(ParseError) as info:
        parse(text)
    assert (info.value.line, info.value.column) == (line, column)
    assert words in str(info.value)


def test_long_line_error_is_windowed():
    text = " & ".join(f"p{i}" for i in range(500)) + " & )"
    with pytest.raises(ParseError) as info:
        parse(text)
    first, excerpt, caret = str(info.value).split("\n")
    assert len(excerpt) < 100 and excerpt.rstrip().endswith(")")
    assert caret.index("^") == excerpt.index(")", len(excerpt) - 5)


@pytest.mark.parametrize("bad", [None, 3, b"a & b", ["a"], Atom("a")])
def test_non_str_is_type_error(bad):
    with pytest.raises(TypeError):
        parse(bad)


def test_no_lark_exception_escapes():
    import lark.exceptions

    for text in ["(", ")", "&", "a &&& b", "[]", "<>", "X[!]", "!", "a U", "\x00", "é"]:
        try:
            parse(text)
        except ParseError as e:
            assert not isinstance(e, lark.exceptions.LarkError)
            assert e.__cause__ is None and (e.__context__ is None or e.__suppress_context__)


def test_is_plain_name():
    for name in ["a", "p0", "X0", "F100ZX", "_x", ".b.", "aUb", "xora"]:
        assert is_plain_name(name), name
    for name in ["Fa", "F", "GF", "U", "R", "V", "W", "M", "xor", "true", "FALSE", "0",
                 "a b", "1a", "", "F_1", "é", "first_match", "Falsey"]:
        assert not is_plain_name(name), name


# --- deep input: no recursion, no crash ------------------------------------------------------

def test_deep_negation():
    f = parse("!" * 50000 + "a")
    assert f.height == 50001 and f.op.name == "NOT"


def test_deep_parentheses():
    assert parse("(" * 30000 + "a" + ")" * 30000) is a


def test_deep_next():
    f = parse("X " * 30000 + "a")
    assert f.height == 30001 and f.op.name == "NEXT"


def test_long_conjunction():
    f = parse(" & ".join(f"p{i}" for i in range(50000)))
    assert f.op.name == "AND" and len(f.children) == 50000


def test_long_until_chain():
    f = parse(" U ".join(["a"] * 20000))
    assert f.height == 20000 and f.children[0] is a


def test_deep_unclosed_is_parse_error():
    with pytest.raises(ParseError) as info:
        parse("(" * 30000 + "a")
    assert info.value.column == 30002


# --- corpus -----------------------------------------------------------------------------------

def _corpus_formulas() -> list[str]:
    texts = [line.split("\t")[1] for line in
             (CORPUS / "formulas.tsv").read_text().splitlines() if line.strip()]
    for line in (CORPUS / "equivalences.tsv").read_text().splitlines():
        if line.strip():
            texts += line.split("\t")[:2]
    return texts


@needs_corpus
def test_corpus_parses_prints_reparses():
    texts = _corpus_formulas()
    assert len(texts) > 1000
    for text in texts:
        f = parse_uncached(text)
        assert parse(str(f)) is f, text


@needs_corpus
def test_corpus_spot_examples():
    assert parse('"a < b" U "process[2]@ok"') is Until(Atom("a < b"), Atom("process[2]@ok"))
    assert parse("G(a --> (b R ~c))") is Always(Implies(a, Release(b, Not(c))))
    assert parse("false V (p10 V (p10 || ([]p5 V p7)))") is Release(
        FALSE, Release(Atom("p10"), Or(Atom("p10"), Release(Always(Atom("p5")), Atom("p7")))))


def test_parse_cache_returns_same_object():
    assert parse("G(a -> F b)") is parse("G(a -> F b)") is parse_uncached("G(a->Fb)")
