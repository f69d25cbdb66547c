"""bench/avoid_probe.py's first-move probe, on the shipped LetterWorld seq agent."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from avoid_probe import first_move  # noqa: E402

SHIPPED = "shipped:letterworld-seq-1m"


def test_first_move_asks_each_task_on_the_same_maps():
    rows = first_move(SHIPPED, 30)
    assert [name for name, *_ in rows] == ["reach a, avoid X", "reach a", "reach X"]
    counts = {n for _, n, _, _ in rows}
    assert len(counts) == 1 and 0 < counts.pop() <= 30
    assert all(0.0 <= p <= 1.0 for _, _, p, _ in rows)


def test_first_move_sees_the_trained_agent_step_onto_its_goal():
    probs = {name: p for name, _, p, _ in first_move(SHIPPED, 30)}
    assert probs["reach X"] > 2 * probs["reach a"]   # X is the goal: it steps there
