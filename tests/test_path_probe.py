"""bench/path_probe.py, on the shipped LetterWorld seq agent: no path beats the search's."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from path_probe import TASKS, first_step, greedy_loops, paths  # noqa: E402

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


def test_greedy_loops_account_for_every_map_and_every_failure():
    rows, failures, swings, swing_distance = greedy_loops(SHIPPED, 20)
    assert sum(count for _, count, _ in rows) == 20   # "reach a" is always reachable
    assert [d for d, _, _ in rows] == sorted(d for d, _, _ in rows) and rows[0][0] >= 1
    assert failures == round(sum(count * (1 - win) for _, count, win in rows))
    assert 0 <= swings <= failures
    if swings:
        assert 1 <= swing_distance <= 6   # the farthest square of a 7x7 torus is 6 moves away
