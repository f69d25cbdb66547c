"""The published corpus against the lasso semantics and progression.

Every pair of equivalences.tsv is decided on lasso words: ``equivalent`` pairs must agree on
all small lassos over their atoms (exhaustive up to a budget) and on random ones; for ``not``
pairs a distinguishing lasso must be found. Every formula of formulas.tsv must satisfy the
progression theorem on a few random lassos.
"""

from __future__ import annotations

import functools
import random

from corpus import CORPUS, needs_corpus

from ltlcore.formula import Atom, Formula
from ltlcore.parser import parse
from ltlcore.progression import Progressor, progress
from ltlcore.semantics import Lasso, LassoBatch, all_lassos, evaluate

EXHAUSTIVE_BUDGET = 20_000  # lassos per pair, before the random ones
RANDOM_LASSOS = 1000

pytestmark = [
    needs_corpus,
]


def read_tsv(name: str) -> list[list[str]]:
    lines = (CORPUS / name).read_text(encoding="utf-8").splitlines()
    return [line.split("\t") for line in lines if line.strip()]


def exhaustive_shape(n_atoms: int) -> tuple[int, int]:
    """The longest, then most balanced, ``(max_prefix, max_loop)`` whose lassos fit the budget."""
    letters = 2 ** n_atoms
    best = (0, 1)
    for p in range(10):
        for m in range(1, 10):
            count = sum(letters ** i for i in range(p + 1)) * sum(
                letters ** j for j in range(1, m + 1))
            if count <= EXHAUSTIVE_BUDGET and (p + m, min(p, m)) > (sum(best), min(best)):
                best = (p, m)
    return best


def random_lassos(atoms: list[str], rng: random.Random, count: int) -> list[Lasso]:
    def letter() -> set[str]:
        return {x for x in atoms if rng.random() < 0.5}

    return [
        Lasso([letter() for _ in range(rng.randint(0, 5))],
              [letter() for _ in range(rng.randint(1, 5))])
        for _ in range(count)
    ]


@functools.cache
def batches(n_atoms: int) -> tuple[LassoBatch, LassoBatch]:
    """Exhaustive and random lassos over the atoms x0..x{n-1} (shared by all pairs)."""
    names = [f"x{i}" for i in range(n_atoms)]
    exhaustive = LassoBatch(all_lassos(names, *exhaustive_shape(n_atoms)))
    rng = random.Random(n_atoms)
    return exhaustive, LassoBatch(random_lassos(names, rng, RANDOM_LASSOS))


def canonical_atoms(f: Formula, g: Formula) -> tuple[Formula, Formula, int]:
    """Rename the pair's atoms to x0, x1, ... (equivalence is invariant under renaming)."""
    atoms = sorted(f.atoms | g.atoms)
    mapping = {Atom(a): Atom(f"x{i}") for i, a in enumerate(atoms)}
    return f.substitute(mapping), g.substitute(mapping), len(atoms)


PAIRS = read_tsv("equivalences.tsv") if CORPUS.is_dir() else []
FORMULAS = read_tsv("formulas.tsv") if CORPUS.is_dir() else []


def test_corpus_is_complete():
    assert len(PAIRS) == 543 and {p[2] for p in PAIRS} == {"equivalent", "not"}
    assert len(FORMULAS) == 335


def test_equivalences():
    """Each pair's verdict (for infinite words) is reproduced by the lasso semantics."""
    failures = []
    for line, (left, right, verdict) in enumerate(PAIRS):
        f, g, n_atoms = canonical_atoms(parse(left), parse(right))
        exhaustive, rand = batches(n_atoms)
        found = exhaustive.counterexample(f, g) or rand.counterexample(f, g)
        if verdict == "equivalent" and found is not None:
            failures.append(f"line {line + 1}: {left!r} vs {right!r} differ on {found}")
        elif verdict == "not" and found is None:
            failures.append(f"line {line + 1}: {left!r} vs {right!r}: no distinguishing lasso")
        if found is not None:
            assert evaluate(f, found) != evaluate(g, found)
    assert not failures, "\n".join(failures)


RAW = Progressor(simplify=False)


def test_progression_theorem_on_corpus_formulas():
    """sigma |= f iff sigma[1:] |= prog(f, sigma[0]) for every corpus formula."""
    failures = []
    for line, (_source, text) in enumerate(FORMULAS):
        f = parse(text)
        rng = random.Random(1000 + line)
        for word in random_lassos(sorted(f.atoms), rng, 4):
            expected = evaluate(f, word)
            tail, first = word.tail(), word.letter(0)
            for name, p in (("raw", RAW.progress), ("simplified", progress)):
                if evaluate(p(f, first), tail) != expected:
                    failures.append(f"line {line + 1} ({name}): {text!r} on {word}")
    assert not failures, "\n".join(failures[:20])
