"""bench/path_probe.py, on the shipped LetterWorld seq agent: no path beats the search's."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from path_probe import TASKS, first_step, paths  # noqa: E402

SHIPPED = "shipped:letterworld-seq-1m"


def test_no_successful_episode_is_shorter_than_the_fewest_moves_on_its_map():
    for greedy in (False, True):
        rows = paths(SHIPPED, 12, greedy)
        assert [name for name, *_ in rows] == list(TASKS)
        for name, win, moves, fewest in rows:
            assert 0.0 <= win <= 1.0
            if win:       # the search is the minimum: an agent that beat it would expose a bug
                assert moves >= fewest >= 1, (name, greedy)


def test_first_step_gives_a_probability_over_the_maps_it_could_use():
    used, good, entropy = first_step(SHIPPED, 20)
    assert 0 < used <= 20
    assert 0.0 <= good <= 1.0 and 0.0 <= entropy <= 1.3863   # at most log 4
