"""The ``adaptive-zones`` curriculum (DeepLTL's ZoneEnv stages): listed tasks drawn by lack of
success, per-stage thresholds, and reach-stay tasks that train persistence."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest
from letter_pad import PROPS, LetterPad, letters

from ltlcore import parse
from ltlcore.automata.reach_avoid import ReachAvoid, Step
from ltlrl.agents.planner import candidate_sequences
from ltlrl.envs.automaton import task_automaton
from ltlrl.envs.curriculum import ZONE_STAGES, Curriculum, Stage, listed_tasks, make_curriculum
from ltlrl.envs.sequence import SequenceEnv, SequenceLayout
from ltlrl.errors import UserError

COLOURS = ("blue", "green", "yellow", "magenta")


def _chain(task: ReachAvoid) -> list[tuple[str, str | None]]:
    out = []
    for step in task.prefix:
        (p,), = step.reach
        q = next(iter(next(iter(step.avoid)))) if step.avoid else None
        out.append((p, q))
    return out


def test_listed_tasks_are_deepltls_lists():
    one = listed_tasks(Stage("r", tasks="reach"), COLOURS)
    assert sorted(_chain(t)[0][0] for t in one) == sorted(COLOURS)
    two = listed_tasks(Stage("r2", steps=(2, 2), tasks="reach"), COLOURS)
    assert len(two) == 4 * 3 and all(c[0][0] != c[1][0] for c in map(_chain, two))
    pairs = listed_tasks(Stage("p", tasks="reach-avoid"), COLOURS)
    assert len(pairs) == 12 and all(p != q for (p, q), in map(_chain, pairs))
    chains = [_chain(t) for t in listed_tasks(Stage("p2", steps=(2, 2), tasks="reach-avoid"),
                                               COLOURS)]
    # each first step's letter is neither the next step's goal nor its avoided letter
    expected = [(a, b) for a in [(p, q) for p in COLOURS for q in COLOURS if p != q]
                for b in [(p, q) for p in COLOURS for q in COLOURS if p != q]
                if a[0] not in b]
    assert sorted(map(tuple, chains)) == sorted(expected) and len(chains) == 12 * 6


def test_a_min_stage_waits_for_its_weakest_task():
    cur = Curriculum(PROPS, stages=(Stage("reach-1", tasks="reach", threshold=0.8,
                                          aggregate="min"), Stage("next")))
    tasks = listed_tasks(cur.current, PROPS)
    for task in tasks[:-1]:
        for _ in range(5):
            assert not cur.record(True, task)
    assert cur.stage == 0  # one task never played: its rate counts as 0
    assert not cur.record(False, tasks[-1])
    for _ in range(3):
        assert not cur.record(True, tasks[-1])  # 3 of 4 at most: below 0.8
    assert cur.record(True, tasks[-1])  # 4 of its last 5: the weakest task reaches 0.8
    assert cur.stage == 1 and cur.task_outcomes is None


def test_a_listed_stage_draws_its_failed_tasks_most():
    rng = np.random.default_rng(0)
    cur = Curriculum(PROPS, stages=(Stage("r", tasks="reach", temperature=0.1), Stage("n")),
                     threshold=0.99)
    tasks = listed_tasks(cur.current, PROPS)
    for task in tasks[1:]:
        for _ in range(5):
            cur.record(True, task)
    drawn = [cur.draw(rng) for _ in range(200)]
    assert all(t.laps is None for t in drawn)
    share = sum(t.sequence == tasks[0] for t in drawn) / len(drawn)
    assert share > 0.9  # softmax(-rate / 0.1): the unseen task's weight is e^10 the others'


def test_stage_thresholds_override_the_curriculums():
    cur = Curriculum(PROPS, stages=(Stage("a", threshold=0.5), Stage("b")), threshold=0.9,
                     window=10)
    assert cur.stage_threshold == 0.5
    for x in [True] * 5 + [False] * 4:
        cur.record(x)
    assert cur.record(False) and cur.stage_threshold == 0.9


def test_stay_tasks_reach_a_letter_jump_and_stay_on_it():
    rng = np.random.default_rng(1)
    st = Stage("s", stay=1.0, stay_steps=30, stay_avoid=(0, 2))
    cur = Curriculum(COLOURS, stages=(st,))
    for _ in range(50):
        task = cur.draw(rng)
        reach_step, jump = task.sequence.prefix
        (loop,) = task.sequence.loop
        assert task.laps == 30 and jump.epsilon and loop.accepting
        assert loop.reach == reach_step.reach and len(reach_step.reach) == 1
        every = frozenset({frozenset()} | {frozenset((c,)) for c in COLOURS})
        assert loop.avoid == every - loop.reach  # anything else, no zone included, fails
        assert len(reach_step.avoid) <= 2 and not (reach_step.avoid & reach_step.reach)


def test_a_stay_pays_once_after_its_laps_and_fails_on_leaving():
    stay = ReachAvoid((Step(0, 1, letters("a"), letters("c")),
                       Step(1, 2, frozenset(), frozenset(), epsilon=True)),
                      (Step(2, 2, letters("a"), letters("", "b", "c", "d", "e"), accepting=True),))
    env = SequenceEnv(LetterPad(), Curriculum(PROPS), 20, SequenceLayout(PROPS, 4))
    env.reset(seed=0, options={"sequence": stay, "laps": 3})
    out = [env.step(a) for a in [5, 0, 0, 0, 0]]  # none, a (reached), then 3 laps on a
    assert [o[1] for o in out] == [0.0, 0.0, 0.0, 0.0, 1.0]
    assert [o[2] for o in out] == [False] * 4 + [True]
    assert out[4][4]["satisfied"] and out[4][4]["laps"] == 3
    env.reset(seed=0, options={"sequence": stay, "laps": 3})
    out = [env.step(a) for a in [0, 0, 5]]  # a, one lap, then off a: lost
    assert out[-1][1] == -1.0 and out[-1][4]["falsified"]
    env.reset(seed=0, options={"sequence": stay, "laps": 30})
    cur = env.curriculum
    before = len(cur.recent)
    for _ in range(20):
        *_, trunc, info = env.step(0)
    assert trunc and info["laps"] == 19 and not info["satisfied"]
    assert len(cur.recent) == before + 1 and not cur.recent[-1]  # laps short of 30: failed


def test_the_planners_persistence_sequence_is_what_a_stay_task_trains():
    """F G blue's plan (reach blue, jump, stay on blue) encodes as a drawn stay task does."""
    layout = SequenceLayout(COLOURS, 8)
    ldba = task_automaton(parse("F G blue"), "one-hot")
    (plan,) = candidate_sequences(ldba, ldba.initial, 16)
    planned = layout.encode_sequence(plan, ldba.atoms)
    cur = Curriculum(COLOURS, stages=(Stage("s", stay=1.0, stay_avoid=(0, 0)),))
    rng = np.random.default_rng(0)
    trained = next(t.sequence for t in iter(lambda: cur.draw(rng), None)
                   if t.sequence.prefix[0].reach == letters("blue"))
    drawn = layout.encode_sequence(trained, COLOURS)
    assert np.array_equal(planned, drawn)


def test_the_zone_curriculum_is_deepltls_stage_list():
    cur = make_curriculum(COLOURS, "adaptive-zones")
    assert cur.stages == ZONE_STAGES and len(ZONE_STAGES) == 7
    thresholds = []
    for k in range(len(ZONE_STAGES)):
        cur.stage = k
        thresholds.append(cur.stage_threshold)
    assert thresholds == [0.8, 0.95, 0.95, 0.9, 0.9, 0.9, 0.95]
    assert [s.stay for s in ZONE_STAGES] == [0, 0, 0, 0, 0.6, 0.2, 0.2]
    assert [s.stay_steps for s in ZONE_STAGES[4:]] == [30, 60, 60]


def test_bad_stages_are_refused():
    with pytest.raises(UserError, match="tasks must be"):
        Stage("x", tasks="patrol")
    with pytest.raises(UserError, match="chains of one length"):
        Stage("x", steps=(1, 2), tasks="reach")
    with pytest.raises(UserError, match="aggregate"):
        Stage("x", aggregate="max")



def test_the_batch_rule_passes_on_each_block_of_episodes_not_on_a_sliding_window():
    stages = (Stage("one"), Stage("two"))
    window = Curriculum(PROPS, stages=stages, threshold=1.0, window=4)
    batch = Curriculum(PROPS, stages=stages, threshold=1.0, window=4, pass_rule="batch")
    outcomes = [False, True, True, True, True]
    assert [window.record(w) for w in outcomes] == [False] * 4 + [True]
    assert [batch.record(w) for w in outcomes] == [False] * 5   # block 1 is 3 of 4
    assert [batch.record(True) for _ in range(3)] == [False, False, True]   # block 2: 4 of 4


def test_the_batch_rule_ignores_stale_task_memories_and_aggregates_over_a_blocks_tasks():
    stages = (Stage("pairs", tasks="reach-avoid"), Stage("next"))
    window = Curriculum(PROPS, stages=stages, threshold=1.0, window=6)
    batch = Curriculum(PROPS, stages=stages, threshold=0.9, window=6, pass_rule="batch")
    tasks = listed_tasks(stages[0], PROPS)
    for t in tasks[:-1]:
        for _ in range(5):   # every task but one remembered as won five times
            assert not window.record(True, t)
    assert window.record(True, tasks[-1])      # the remembered mean passes at once
    batch.task_outcomes = {t: deque([True] * 5, maxlen=5) for t in tasks}
    assert not any(batch.record(False, tasks[0]) for _ in range(6))   # a block of failures
    # a block over 2 tasks: one won 3 of 3, the other 2 of 3: mean 0.83 < 0.9
    assert not any(batch.record(w, t) for t, w in [(tasks[1], True)] * 3 +
                   [(tasks[2], True), (tasks[2], True), (tasks[2], False)])
    assert batch.stage == 0
    assert [batch.record(True, tasks[3]) for _ in range(6)][-1] and batch.stage == 1


def test_deepltl_curricula_pass_by_the_batch_rule_and_old_curricula_keep_the_window():
    assert make_curriculum(PROPS, "deepltl").pass_rule == "batch"
    assert make_curriculum(PROPS, "deepltl").stages == make_curriculum(PROPS, "adaptive").stages
    assert make_curriculum(COLOURS, "deepltl-zones").stages == ZONE_STAGES
    assert make_curriculum(PROPS, "adaptive").pass_rule == "window"
    old = make_curriculum(PROPS, "adaptive")
    del old.__dict__["pass_rule"]   # as unpickled from a checkpoint made before the field
    assert old.pass_rule == "window"
    with pytest.raises(UserError, match="pass_rule must be 'window' or 'batch'"):
        Curriculum(PROPS, pass_rule="update")
