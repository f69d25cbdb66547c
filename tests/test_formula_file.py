"""Formula files: one formula per line, '#' comments, errors naming the file and line."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlcore import parse
from ltlcore.formula_file import FormulaFileError, parse_formula_lines, read_formula_file
from ltlcore.hierarchy import is_cosafe

SUITES = Path(__file__).resolve().parents[1] / "experiments" / "suites"


def test_comments_and_blank_lines_are_skipped_and_lines_numbered(tmp_path):
    path = tmp_path / "tasks.ltl"
    path.write_text("# a suite\n\nG F a  # patrol\n   \nF (b & F c)\n")
    lines = read_formula_file(path)
    assert [(x.line, x.text, x.formula) for x in lines] == [
        (3, "G F a", parse("G F a")), (5, "F (b & F c)", parse("F (b & F c)"))]


def test_a_bad_formula_names_the_file_and_line(tmp_path):
    path = tmp_path / "bad.ltl"
    path.write_text("F a\n# fine so far\nF (a &\n")
    with pytest.raises(FormulaFileError, match=rf"^{path}:3: not a formula .*: F \(a &$"):
        read_formula_file(path)


@pytest.mark.parametrize("text, message",
                         [("", "no formula"), ("# only a comment\n", "no formula")])
def test_a_file_without_formulas_is_an_error(tmp_path, text, message):
    path = tmp_path / "empty.ltl"
    path.write_text(text)
    with pytest.raises(FormulaFileError, match=message):
        read_formula_file(path)


def test_a_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(FormulaFileError, match="no such formula file"):
        read_formula_file(tmp_path / "nope.ltl")
    with pytest.raises(FormulaFileError, match=r"^<formulas>:1:"):
        parse_formula_lines(["G F"])


@pytest.mark.parametrize("world, prefix, letters", [
    ("letterworld", "", set("abcdefghijkl")),
    ("zones", "zones-", {"blue", "green", "yellow", "magenta"})])
def test_the_shipped_suites_are_finite_and_infinite_as_named(world, prefix, letters):
    finite, infinite = (read_formula_file(SUITES / f"{prefix}{n}.ltl")
                        for n in ("finite", "infinite"))
    assert len(finite) >= 9 and all(is_cosafe(x.formula) for x in finite)
    assert len(infinite) >= 6 and not any(is_cosafe(x.formula) for x in infinite)
    assert len({x.formula for x in finite + infinite}) == len(finite) + len(infinite)
    assert set().union(*(x.formula.atoms for x in finite + infinite)) <= letters
