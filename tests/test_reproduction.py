"""bench/reproduction.py: the issue's runs, as trial patterns of the shipped experiments."""

import fnmatch
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from reproduction import REQUIRED  # noqa: E402

from ltlrl.experiments.files import expand, load_experiment  # noqa: E402


@pytest.mark.parametrize("item, name, patterns", REQUIRED)
def test_each_run_the_issue_asks_for_is_three_seeds_of_a_local_trial(item, name, patterns):
    trials = expand(load_experiment(ROOT / "experiments" / f"{name}.toml", "local"))
    for pattern in patterns:
        matched = [t for t in trials if fnmatch.fnmatchcase(t.name, pattern)]
        assert matched, f"{item}: {pattern} matches no trial of {name}"
        seeds = {t.seed for t in matched}
        assert seeds == {1, 2, 3}, f"{item}: {pattern} has seeds {sorted(seeds)}"
