"""The seeded random-formula generator."""

from __future__ import annotations

import pytest

from ltlcore import random_formulas
from ltlcore.formula import Op
from ltlcore.simplifier import simplify


def test_same_seed_same_formulas_different_seed_different():
    a = random_formulas(["a", "b", "c"], 20, size=12, seed=7)
    assert a == random_formulas(["a", "b", "c"], 20, size=12, seed=7)
    assert a != random_formulas(["a", "b", "c"], 20, size=12, seed=8)


def test_size_atoms_and_filters():
    fs = random_formulas(["p", "q"], 50, size=(5, 9), seed=1)
    assert len(fs) == 50
    keys = [simplify(f) for f in fs]
    assert len(set(keys)) == 50 and not any(k.is_constant for k in keys)
    assert all(f.atoms <= {"p", "q"} for f in fs)
    exact = random_formulas(["p"], 30, size=1, seed=0, allow_trivial=True, unique=False)
    assert all(f.size == 1 for f in exact)


def test_weights_switch_operators_off():
    fs = random_formulas(["a", "b"], 40, size=10, seed=3,
                         weights={"U": 0, "R": 0, "W": 0, "M": 0, "X": 0, "true": 0,
                                  "false": 0})
    ops = {g.op for f in fs for g in f.subformulas()}
    assert not ops & {Op.UNTIL, Op.RELEASE, Op.WEAK_UNTIL, Op.STRONG_RELEASE, Op.NEXT,
                      Op.TRUE, Op.FALSE}
    only_f = random_formulas(["a"], 5, size=4, seed=0, allow_trivial=True, unique=False,
                             weights={k: 0 for k in ("!", "X", "G", "true", "false")} | {
                                 k: 0 for k in ("&", "|", "xor", "->", "<->", "U", "R",
                                                "W", "M")})
    assert [str(f) for f in only_f] == ["FFF a"] * 5


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown operator"):
        random_formulas(["a"], 1, weights={"until": 1})
    with pytest.raises(ValueError, match="no leaf"):
        random_formulas(["a"], 1, weights={"ap": 0, "true": 0, "false": 0})
    with pytest.raises(ValueError, match="only 1 of 3"):
        random_formulas(["a"], 3, size=1)
    with pytest.raises(ValueError, match="non-empty"):
        random_formulas([], 3)
