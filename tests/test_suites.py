"""The shipped formula suites (experiments/suites/): each parses, speaks only its world's
propositions, and DeepLTL's suites are exactly the formulas of their published results."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from ltlcore.formula_file import read_formula_file
from ltlrl.envs.letterworld import LETTERS
from ltlrl.envs.zones import DEFAULT_COLOURS

ROOT = Path(__file__).resolve().parent.parent
SUITES = ROOT / "experiments" / "suites"
PUBLISHED = ROOT / "results" / "reference" / "deepltl-benchmark.csv"


def world_of(path: Path) -> str:
    return "zones" if "zones" in path.stem else "letterworld"


@pytest.mark.parametrize("path", sorted(SUITES.glob("*.ltl")), ids=lambda p: p.name)
def test_a_suite_parses_and_names_only_its_world_s_propositions(path: Path) -> None:
    lines = read_formula_file(path)
    assert lines, f"{path.name} holds no formula"
    allowed = set(DEFAULT_COLOURS if world_of(path) == "zones" else LETTERS)
    for line in lines:
        assert line.formula.atoms <= allowed, (path.name, line.line, line.text)


@pytest.mark.parametrize("world", ["letterworld", "zones"])
@pytest.mark.parametrize("horizon", ["finite", "infinite"])
def test_deepltl_suites_are_the_formulas_of_the_published_results(world: str,
                                                                  horizon: str) -> None:
    with PUBLISHED.open(newline="") as handle:
        rows = [r for r in csv.DictReader(handle)
                if r["env"] == world and r["horizon"] == horizon]
    published = list(dict.fromkeys(r["formula"] for r in rows))
    suite = [line.text for line in read_formula_file(SUITES / f"deepltl-{world}-{horizon}.ltl")]
    assert suite == published
    for formula in published:   # every formula has DeepLTL's own five seeds
        deepltl = [r for r in rows if r["formula"] == formula and r["method"] == "DeepLTL"]
        assert len(deepltl) == 1 and deepltl[0]["seeds"] == "5"
    metric = "success_rate" if horizon == "finite" else "accepting_visits"
    assert {r["metric"] for r in rows} == {metric}
