"""Tests for ltlcore.simplifier: every rule by example, soundness (lassos and finite traces),
idempotence, size, the corpus, the paper's task families and deep/large inputs."""

from __future__ import annotations

import random

import pytest
from corpus import CORPUS, needs_corpus
from hypothesis import given
from hypothesis import strategies as st
from strategies import finite_traces, formulas, lassos

from ltlcore.formula import FALSE, TRUE, And, Atom, Eventually, Next, Not, Op, Or
from ltlcore.parser import parse
from ltlcore.progression import progress_raw
from ltlcore.semantics import evaluate, evaluate_finite
from ltlcore.simplifier import (
    _FINITE,
    _INFINITE,
    _Simplifier,
    clear_caches,
    implies,
    normalizer,
    simplify,
)
from ltlcore.tasks import preset

# (input, expected on infinite words, expected on finite traces or None if the same)
RULES = [
    # constants
    ("a & 1", "a", None), ("a & 0", "0", None), ("a | 1", "1", None), ("a | 0", "a", None),
    ("!1", "0", None), ("!0", "1", None), ("!!a", "a", None),
    ("X 1", "1", None), ("X 0", "0", "X 0"), ("X[!] 0", "0", None), ("X[!] 1", "1", "X[!] 1"),
    ("X[!] a", "X a", "X[!] a"),
    ("F 1", "1", None), ("F 0", "0", None), ("G 1", "1", None), ("G 0", "0", None),
    ("a U 1", "1", None), ("a U 0", "0", None), ("0 U a", "a", None), ("1 U a", "F a", None),
    ("a R 1", "1", None), ("a R 0", "0", None), ("1 R a", "a", None), ("0 R a", "G a", None),
    ("a W 1", "1", None), ("a W 0", "G a", None), ("0 W a", "a", None), ("1 W a", "1", None),
    ("a M 1", "F a", None), ("a M 0", "0", None), ("1 M a", "a", None), ("0 M a", "0", None),
    ("a -> 1", "1", None), ("0 -> a", "1", None), ("1 -> a", "a", None), ("a -> 0", "!a", None),
    ("a xor 1", "!a", None), ("a xor 0", "a", None), ("a <-> 1", "a", None),
    ("a <-> 0", "!a", None),
    # idempotence, complements, flattening and order
    ("a & a", "a", None), ("a | a", "a", None), ("b & (a & b)", "a & b", None),
    ("a & !a", "0", None), ("a | !a", "1", None), ("a U a", "a", None), ("a R a", "a", None),
    ("a W a", "a", None), ("a M a", "a", None), ("a xor a", "0", None), ("a <-> a", "1", None),
    ("a -> a", "1", None), ("c & b & a", "a & b & c", None),
    # negation normal form (only where not larger) and the boolean binaries
    ("!X a", "X !a", "X[!] !a"), ("!X[!] a", "X !a", "X !a"), ("!F a", "G !a", None),
    ("!G a", "F !a", None), ("!(a U !b)", "!a R b", None), ("!(!a R b)", "a U !b", None),
    ("!(a W !b)", "!a M b", None), ("!(!a M b)", "a W !b", None), ("!(!a & b)", "a | !b", None),
    ("!(!a | !b)", "a & b", None), ("!(a U b)", "!(a U b)", None),
    ("!(a xor b)", "a <-> b", None), ("!(a <-> b)", "a xor b", None),
    ("!a xor b", "a <-> b", None), ("!a <-> b", "a xor b", None),
    ("!(a -> b)", "a & !b", None), ("!a -> b", "a | b", None), ("a -> b", "a -> b", None),
    ("a -> a | b", "1", None), ("b xor a", "a xor b", None),
    # temporal idempotence and nesting
    ("F F a", "F a", None), ("G G a", "G a", None), ("F G F a", "G F a", None),
    ("G F G a", "F G a", None), ("X G F a", "G F a", "X G F a"),
    ("F(a U b)", "F b", None), ("G(a R b)", "G b", None), ("F(a M b)", "F(a & b)", None),
    ("G(a W b)", "G(a | b)", None), ("F(a | F b)", "F(a | b)", None),
    ("G(a & G b)", "G(a & b)", None), ("F X a", "X F a", "F X a"), ("G X a", "X G a", "G X a"),
    ("G F(a | X b)", "G F(a | b)", "G F(a | X b)"), ("F G(a & X b)", "F G(a & b)", "F G(a & X b)"),
    ("a U (a U b)", "a U b", None), ("(a U b) U b", "a U b", None),
    ("a R (a R b)", "a R b", None), ("(a R b) R b", "a R b", None),
    ("a W (a W b)", "a W b", None), ("(a W b) W b", "a W b", None),
    ("a M (a M b)", "a M b", None), ("(a M b) M b", "a M b", None),
    ("a U (a W b)", "a W b", None), ("a W (a U b)", "a W b", None),
    ("a R (a M b)", "a M b", None), ("a M (a R b)", "a M b", None),
    ("a U G a", "G a", None), ("a U (b | G a)", "a W b", None),
    ("a R F a", "F a", None), ("a R (b & F a)", "a M b", None), ("!a M a", "0", None),
    ("X a U X b", "X(a U b)", "X a U X b"), ("X a R X b", "X(a R b)", "X a R X b"),
    # U / R / W / M with implied or eventual / universal operands
    ("a U F b", "F b", None), ("a R G b", "G b", None), ("(a & b) U b", "b", None),
    ("a R (a & b)", "a & b", None), ("(a & b) W b", "b", None), ("a M (a & b)", "a & b", None),
    # merging operands
    ("X a & X b", "X(a & b)", None), ("X a | X b", "X(a | b)", None),
    ("X[!] a & X[!] b", "X(a & b)", "X[!](a & b)"),
    ("F a | F b", "F(a | b)", None), ("G a & G b", "G(a & b)", None),
    ("G F a | G F b", "G F(a | b)", None), ("F G a & F G b", "F G(a & b)", None),
    ("(a U c) & (b U c)", "(a & b) U c", None), ("(a U b) | (a U c)", "a U (b | c)", None),
    ("(a R b) & (a R c)", "a R (b & c)", None), ("(a R c) | (b R c)", "(a | b) R c", None),
    ("(a W c) & (b W c)", "(a & b) W c", None), ("(a W b) | (a W c)", "a W (b | c)", None),
    ("(a M b) & (a M c)", "a M (b & c)", None), ("(a M c) | (b M c)", "(a | b) M c", None),
    # fusing two operands
    ("F b & a W b", "a U b", None), ("F a & a R b", "a M b", None),
    ("G a | a U b", "a W b", None), ("G b | a M b", "a R b", None),
    ("a & X G a", "G a", None), ("a | X F a", "F a", "a | X F a"), ("a | X[!] F a", "F a", "F a"),
    # syntactic implication (absorption, contradiction)
    ("a & (a | b)", "a", None), ("a | (a & b)", "a", None), ("F a & F(a & b)", "F(a & b)", None),
    ("F a | F(a & b)", "F a", None), ("a & F a", "a", None), ("a | F a", "F a", None),
    ("G a & a", "G a", None), ("G a | a", "a", None), ("(a U b) | F b", "F b", None),
    ("(a U b) & F b", "a U b", None), ("F(b & F c) | F(a & F(b & F c))", "F(b & F c)", None),
    ("F(a & F b) & F b", "F(a & F b)", None), ("F a & G !a", "0", None),
    ("G a | F !a", "1", None), ("X F a | F a", "F a", "F a | X F a"),
    ("(a U b) & (a U b | c)", "a U b", None), ("G a & (a R b)", "G a & (a R b)", None),
]


def _mode(finite: bool) -> str:
    return "finite" if finite else "infinite"


@pytest.mark.parametrize("text, expected, expected_finite", RULES)
def test_rule_examples(text: str, expected: str, expected_finite: str | None) -> None:
    f = parse(text)
    assert simplify(f) is parse(expected), f"{text}: got {simplify(f)}"
    want = parse(expected if expected_finite is None else expected_finite)
    assert simplify(f, finite=True) is want, f"{text} (finite): got {simplify(f, True)}"


@pytest.mark.parametrize("text, expected, expected_finite", RULES)
def test_rule_examples_sound(text: str, expected: str, expected_finite: str | None) -> None:
    """Each example's input and output agree on many random words (guards the table itself)."""
    f = parse(text)
    rng = random.Random(text)
    atoms = sorted(f.atoms) or ["a"]
    for _ in range(200):
        word = [_letter(rng, atoms) for _ in range(rng.randint(0, 4))]
        loop = [_letter(rng, atoms) for _ in range(rng.randint(1, 4))]
        assert evaluate(f, word, loop) == evaluate(simplify(f), word, loop)
        trace = word + loop
        assert evaluate_finite(f, trace) == evaluate_finite(simplify(f, True), trace)


def _letter(rng: random.Random, atoms: list[str]) -> frozenset[str]:
    return frozenset(a for a in atoms if rng.random() < 0.5)


# --------------------------------------------------------------------------- properties
@given(formulas(), st.lists(lassos(), min_size=1, max_size=8))
def test_sound_on_lassos(f, words) -> None:
    g = simplify(f)
    for prefix, loop in words:
        assert evaluate(f, prefix, loop) == evaluate(g, prefix, loop), (str(f), str(g))


@given(formulas(), st.lists(finite_traces(), min_size=1, max_size=8))
def test_sound_on_finite_traces(f, traces) -> None:
    g = simplify(f, finite=True)
    for trace in traces:
        assert evaluate_finite(f, trace) == evaluate_finite(g, trace), (str(f), str(g))


@given(formulas(), st.booleans())
def test_idempotent_and_never_larger(f, finite: bool) -> None:
    g = simplify(f, finite)
    assert g.size <= f.size
    assert simplify(g, finite) is g
    clear_caches()  # the fixpoint must not be an artefact of the cache
    assert simplify(g, finite) is g
    assert simplify(f, finite) is g


@given(formulas(), formulas())
def test_implies_is_sound(f, g) -> None:
    if implies(f, g):
        rng = random.Random(str(f) + str(g))
        for _ in range(30):
            prefix = [_letter(rng, ["a", "b", "c"]) for _ in range(rng.randint(0, 3))]
            loop = [_letter(rng, ["a", "b", "c"]) for _ in range(rng.randint(1, 3))]
            assert not evaluate(f, prefix, loop) or evaluate(g, prefix, loop)


def test_rejects_non_formula() -> None:
    with pytest.raises(TypeError, match="Formula"):
        simplify("a & b")  # type: ignore[arg-type]


# --------------------------------------------------------------------------- corpus
def _corpus_formulas() -> list[str]:
    return [line.rstrip("\n").split("\t")[1] for line in open(CORPUS / "formulas.tsv")]


@needs_corpus
def test_corpus_formulas_simplify_soundly() -> None:
    rng = random.Random(0)
    for text in _corpus_formulas():
        f = parse(text)
        for finite in (False, True):
            g = simplify(f, finite)
            assert g.size <= f.size and simplify(g, finite) is g, text
        g, gf = simplify(f), simplify(f, True)
        atoms = sorted(f.atoms) or ["a"]
        for _ in range(40):
            prefix = [_letter(rng, atoms) for _ in range(rng.randint(0, 4))]
            loop = [_letter(rng, atoms) for _ in range(rng.randint(1, 4))]
            assert evaluate(f, prefix, loop) == evaluate(g, prefix, loop), (text, str(g))
            trace = prefix + loop
            assert evaluate_finite(f, trace) == evaluate_finite(gf, trace), (text, str(gf))


@needs_corpus
def test_corpus_equivalences() -> None:
    """Inequivalent pairs never meet; report how many equivalent pairs become one object."""
    same = total = 0
    for line in open(CORPUS / "equivalences.tsv"):
        a, b, verdict = line.rstrip("\n").split("\t")
        fa, fb = simplify(parse(a)), simplify(parse(b))
        if verdict == "equivalent":
            total += 1
            same += fa is fb
        else:
            assert fa is not fb, f"{a} and {b} are not equivalent but simplify to {fa}"
    print(f"\nequivalent pairs simplified to the same formula: {same}/{total}")
    assert same >= total // 2  # strength regression guard (measured 289/462)


# --------------------------------------------------------------------------- tasks
def _closure(task, max_states: int = 5000):
    letters = [frozenset()] + [frozenset({a}) for a in sorted(task.atoms)]
    start = simplify(task)
    seen, frontier = {start}, [start]
    while frontier and len(seen) < max_states:
        nxt = []
        for f in frontier:
            for letter in letters:
                g = simplify(progress_raw(f, letter))
                if g not in seen:
                    seen.add(g)
                    nxt.append(g)
        frontier = nxt
    return seen


@pytest.mark.parametrize("family", ["partially-ordered", "avoidance"])
def test_task_progression_stays_canonical(family: str) -> None:
    rng = random.Random(5)
    sampler = preset(family)
    for _ in range(15):
        task = sampler.sample(rng)
        assert simplify(task).size <= task.size
        states = _closure(task)
        if family == "partially-ordered":
            assert max(f.size for f in states) <= task.size
            assert FALSE not in states  # partially-ordered tasks cannot be violated
        assert TRUE in states


@pytest.mark.parametrize("family", ["partially-ordered", "avoidance"])
def test_task_progression_verdicts(family: str) -> None:
    """Along random LetterWorld traces the progressed task is TRUE exactly when the trace
    already satisfies it (then idling forever is fine) and FALSE only when it cannot be
    satisfied any more."""
    rng = random.Random(11)
    sampler = preset(family)
    empty = frozenset()
    for _ in range(40):
        task = sampler.sample(rng)
        letters = [empty] + [frozenset({a}) for a in sorted(task.atoms)]
        trace: list[frozenset[str]] = []
        f = task
        for _ in range(12):
            letter = rng.choice(letters)
            trace.append(letter)
            f = simplify(progress_raw(f, letter))
            assert (f is TRUE) == evaluate(task, trace, [empty]), (str(task), trace, str(f))
            if f is FALSE:
                for _ in range(5):
                    loop = [rng.choice(letters) for _ in range(rng.randint(1, 6))]
                    assert not evaluate(task, trace, loop)
                break
            if f is TRUE:
                break


def test_partially_ordered_closure_counts_suffix_states() -> None:
    """One sequence of depth d progresses through exactly its d suffixes and TRUE."""
    seq = parse("F(a & F(b & F(c & F d)))")
    assert len(_closure(seq)) == 5
    two = parse("F(a & F b) & F(c & F d)")
    assert len(_closure(two)) == 9


def test_avoidance_closure_and_verdicts() -> None:
    task = parse("!a U (b & (!c U d))")
    states = _closure(task)
    inner = parse("!c U d")
    assert simplify(progress_raw(task, frozenset({"b"}))) is simplify(Or(inner, task))
    assert simplify(progress_raw(task, frozenset({"a"}))) is FALSE
    assert simplify(progress_raw(inner, frozenset({"d"}))) is TRUE
    assert states == {task, inner, simplify(Or(inner, task)), TRUE, FALSE}


# --------------------------------------------------------------------------- deep / large
def _nest(build, depth: int):
    f = Atom("a")
    for _ in range(depth):
        f = build(f)
    return f


def test_deep_nesting_does_not_recurse() -> None:
    assert simplify(_nest(Not, 50_000)) is Atom("a")
    assert simplify(_nest(Not, 50_001)) is Not(Atom("a"))
    deep_x = _nest(Next, 50_000)
    assert simplify(deep_x) is deep_x
    assert simplify(_nest(lambda f: Not(Next(f)), 10_000)) is _nest(Next, 10_000)
    chain = _nest(lambda f: Eventually(And(Atom("p"), f)), 20_000)
    assert simplify(chain).size <= chain.size
    assert simplify(_nest(Next, 50_000), finite=True) is deep_x


def test_large_conjunction() -> None:
    atoms = [Atom(f"p{i}") for i in range(50_000)]
    big = And(*atoms)
    assert simplify(big) is And(*sorted(atoms, key=lambda f: f.sort_key()))
    assert simplify(And(big, Not(atoms[123]))) is FALSE
    assert simplify(Or(*[Eventually(a) for a in atoms])) is Eventually(
        Or(*sorted(atoms, key=lambda f: f.sort_key())))


# --------------------------------------------------------------------------- pre-filters
_REFERENCE = {fin: _Simplifier(fin, prefilter=False) for fin in (False, True)}


@given(formulas(), formulas(), st.booleans())
def test_prefilters_never_change_results(f, g, finite: bool) -> None:
    """The cheap necessary conditions (all-true/all-false words, needed atoms, walk skips)
    only skip checks that would fail: same implications, same normal forms."""
    ref = _REFERENCE[finite]
    engine = _FINITE if finite else _INFINITE
    nf, ng = engine.simplify(f), engine.simplify(g)
    assert ref.simplify(f) is nf and ref.simplify(g) is ng
    assert ref.implies(nf, ng) == engine.implies(nf, ng), (str(nf), str(ng))
    both = And(nf, ng)
    assert ref.simplify(both) is engine.simplify(both)
    assert ref.simplify(Or(nf, ng)) is engine.simplify(Or(nf, ng))


def test_prefilters_on_task_conjunctions() -> None:
    rng = random.Random(3)
    for family in ("partially-ordered", "avoidance"):
        sampler = preset(family)
        parts = [simplify(sampler.sample(rng)) for _ in range(12)]
        for x, y in zip(parts, parts[1:]):
            for build in (And, Or):
                assert _REFERENCE[False].simplify(build(x, y)) is simplify(build(x, y))


def test_normalizer_keeps_normal_forms() -> None:
    """The smart constructor over normal operands gives what simplify gives."""
    norm = normalizer()
    x, y = simplify(parse("F(a & F b)")), simplify(parse("F(c & F(a & F b))"))
    assert norm(Op.OR, (x, y)) is simplify(Or(x, y)) is x
    assert norm(Op.AND, (x, y)) is simplify(And(x, y)) is y
    got = norm(Op.UNTIL, (simplify(parse("!a")), y))
    assert simplify(got) is got


def test_conjunction_of_200_sequences_is_fast() -> None:
    """No blow-up on large conjunctions (issue: milliseconds); generous bound for CI."""
    import time

    rng = random.Random(1)
    letters = "abcdefghijkl"
    seqs = []
    for _ in range(200):
        props = [rng.choice(letters) for _ in range(rng.randint(3, 5))]
        seq = Eventually(Atom(props[-1]))
        for p in reversed(props[:-1]):
            seq = Eventually(And(Atom(p), seq))
        seqs.append(seq)
    big = And(*seqs)
    clear_caches()
    start = time.process_time()
    out = simplify(big)
    assert time.process_time() - start < 0.5
    assert out.size <= big.size and simplify(out) is out
