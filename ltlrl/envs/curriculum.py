"""Curricula over reach-avoid sequences: what the sequence env draws for training, stage by stage.

A ``Curriculum`` holds ``Stage``s and moves to the next when the recent success rate passes
the stage's threshold. Named curricula (``CURRICULA``): ``staged``, one reach, then longer
ones, then with avoid sets, then loops; ``adaptive``, DeepLTL's LetterWorld stages, with avoid
sets from the start; ``adaptive-zones``, DeepLTL's ZoneEnv stages, with reach-stay tasks. A
listed stage (``Stage.tasks``) draws every task of a kind, the least successful the most often.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ltlcore.automata.reach_avoid import LetterSet, ReachAvoid, Step

from ..errors import UserError

__all__ = ["Stage", "STAGES", "ADAPTIVE_STAGES", "ZONE_STAGES", "CURRICULA", "PASS_RULES",
           "PAIR_MEMORY", "Task", "Curriculum", "listed_tasks", "make_curriculum"]


@dataclass(frozen=True)
class Stage:
    """What sequences one curriculum stage draws."""

    name: str
    steps: tuple[int, int] = (1, 1)
    """Fewest and most reach steps before any loop."""
    reach: tuple[int, int] = (1, 1)
    """Letters per reach set."""
    avoid: tuple[int, int] = (0, 0)
    """Letters per avoid set."""
    loop: float = 0.0
    """Chance that the sequence ends in a loop (an infinite task): half the loops are
    recurrence laps of 1-2 reach steps, half a stay loop (every letter but the avoided ones)
    after an ε-step."""
    pairs: bool = False
    """The old spelling of ``tasks="reach-avoid"`` with one step, kept so that curricula
    pickled in checkpoints before ``tasks`` existed still resume (see ``listed``)."""
    temperature: float = 0.1
    avoid_previous: bool = True
    """Whether an avoid set may hold letters of the step before's reach set (the letter the
    agent stands on when the step begins)."""
    tasks: str | None = None
    """Draw from every task of a kind, those failed most often the most often: a softmax of
    −success / ``temperature`` over each task's last ``PAIR_MEMORY`` episodes (an unseen task
    counts as failed). ``"reach"``: chains of ``steps`` single letters, each unlike the next;
    ``"reach-avoid"``: chains of "reach p, avoiding q" (p ≠ q), each step's p unlike the next
    step's letters."""
    threshold: float | None = None
    """This stage's own success threshold (None: the curriculum's)."""
    aggregate: str = "mean"
    """A ``tasks`` stage passes when the ``mean`` (or the ``min``) of its tasks' recent
    success reaches the threshold."""
    stay: float = 0.0
    """Chance of a reach-stay task instead (DeepLTL's ZoneEnv persistence): reach a letter p
    avoiding ``stay_avoid`` others, then stay on p; ``stay_steps`` steps there succeed, any
    other letter (none included) fails."""
    stay_steps: int = 30
    stay_avoid: tuple[int, int] = (0, 1)

    def __post_init__(self) -> None:
        if self.tasks not in (None, "reach", "reach-avoid"):
            raise UserError(f"stage {self.name!r}: tasks must be 'reach' or 'reach-avoid', "
                            f"got {self.tasks!r}")
        if self.tasks and self.steps[0] != self.steps[1]:
            raise UserError(f"stage {self.name!r}: a tasks stage lists chains of one length, "
                            f"got steps {self.steps}")
        if self.aggregate not in ("mean", "min"):
            raise UserError(f"stage {self.name!r}: aggregate must be 'mean' or 'min', "
                            f"got {self.aggregate!r}")
        if self.stay_steps < 1:
            raise UserError(f"stage {self.name!r}: stay_steps must be >= 1")

    @property
    def listed(self) -> str | None:
        """The kind of task this stage lists (``tasks``, or ``pairs``' reach-avoid), if any."""
        return self.tasks or ("reach-avoid" if self.pairs else None)


STAGES: tuple[Stage, ...] = (
    Stage("reach-1"),
    Stage("reach-3", steps=(1, 3)),
    Stage("avoid", steps=(1, 3), reach=(1, 2), avoid=(1, 2)),
    Stage("loops", steps=(1, 3), reach=(1, 2), avoid=(0, 2), loop=0.5),
)
"""DeepLTL-like stages: one letter, then up to three in order, then with avoid sets, then
infinite tasks. Its first stage is passed by a random walk on LetterWorld (within one update
of 2,048 steps), and the jump to avoid sets then holds every seed for the rest of 1M frames
(docs/results.md)."""

ADAPTIVE_STAGES: tuple[Stage, ...] = (
    Stage("reach-avoid-pairs", tasks="reach-avoid", avoid_previous=False),
    Stage("reach-avoid-1", reach=(1, 2), avoid=(0, 2), avoid_previous=False),
    Stage("reach-avoid-2", steps=(2, 2), reach=(1, 2), avoid=(1, 2), avoid_previous=False),
    Stage("reach-avoid-3-loops", steps=(1, 3), reach=(1, 2), avoid=(0, 3), loop=0.25,
          avoid_previous=False),
)
"""DeepLTL's LetterWorld stages (their paper's curriculum): avoid sets from the first stage,
which a random walk cannot pass (it meets the avoided letter about as often as the goal),
with its pairs drawn by lack of success; then one step of 1-2 letters avoiding 0-2, two steps
avoiding 1-2, and a last stage of up to three steps avoiding 0-3, where this project adds a
quarter of loops so that infinite tasks are trained too (DeepLTL's last stage has none)."""

ZONE_STAGES: tuple[Stage, ...] = (
    Stage("reach-1", tasks="reach", temperature=0.5, threshold=0.8, aggregate="min"),
    Stage("reach-2", steps=(2, 2), tasks="reach", temperature=0.5),
    Stage("reach-avoid-pairs", tasks="reach-avoid", temperature=0.5, avoid_previous=False),
    Stage("reach-avoid-2", steps=(2, 2), tasks="reach-avoid", temperature=0.5, threshold=0.9,
          avoid_previous=False),
    Stage("reach-avoid-1-stay-30", reach=(1, 2), avoid=(0, 2), stay=0.6, stay_steps=30,
          threshold=0.9, avoid_previous=False),
    Stage("reach-avoid-2-stay-60", steps=(2, 2), reach=(1, 2), avoid=(1, 2), stay=0.2,
          stay_steps=60, threshold=0.9, avoid_previous=False),
    Stage("reach-avoid-3-stay-60", steps=(3, 3), reach=(1, 2), avoid=(0, 3), stay=0.2,
          stay_steps=60, stay_avoid=(0, 2), avoid_previous=False),
)
"""DeepLTL's ZoneEnv stages: every single reach (each at least 0.8), every two-letter reach,
every reach-avoid pair, every two-step chain of them, then random reach-avoid sequences of 1,
2 and 3 steps mixed with reach-stay tasks (staying 30, then 60 steps on a zone), which train
the persistence (F G) that its LetterWorld stages cannot: an agent there never stands still."""

CURRICULA: Mapping[str, tuple[tuple[Stage, ...], float]] = {
    "staged": (STAGES, 0.9), "adaptive": (ADAPTIVE_STAGES, 0.95),
    "adaptive-zones": (ZONE_STAGES, 0.95), "deepltl": (ADAPTIVE_STAGES, 0.95),
    "deepltl-zones": (ZONE_STAGES, 0.95)}
"""Curricula by name, with the success threshold each uses unless told another."""

PASS_RULES: Mapping[str, str] = {"deepltl": "batch", "deepltl-zones": "batch"}
"""The curricula that pass a stage by DeepLTL's rule (``Curriculum.pass_rule``); the others
by the sliding ``"window"``."""

PAIR_MEMORY = 5


@dataclass(frozen=True)
class Task:
    """A drawn sequence, and for a loop the laps that complete it (None: every lap pays +1
    until the time limit)."""

    sequence: ReachAvoid
    laps: int | None = None


@dataclass
class Curriculum:
    """Stages of sequences; ``record`` moves to the next when the success rate over the last
    ``window`` episodes of this stage reaches ``threshold``."""

    propositions: tuple[str, ...]
    stages: tuple[Stage, ...] = STAGES
    threshold: float = 0.9
    window: int = 100
    stage: int = 0
    recent: deque = field(default_factory=deque)
    task_outcomes: dict[ReachAvoid, deque] | None = None
    """A listed stage's last episodes per task (None: not begun; a class default, so that
    curricula pickled before it existed still load)."""
    pass_rule: str = "window"
    """How a stage is passed. ``"window"``: a listed stage when the mean (or min) over all its
    tasks of their last ``PAIR_MEMORY`` episodes reaches the threshold, any other when its
    last ``window`` episodes do, checked after every episode. ``"batch"``, DeepLTL's rule (it
    checks once per update): after each block of ``window`` episodes, the mean (or min) over
    the tasks played in that block of their success there. A class default, so that curricula
    pickled before it existed keep the rule they ran with."""

    def __post_init__(self) -> None:
        if not self.stages:
            raise UserError("a curriculum needs at least one stage")
        if self.pass_rule not in ("window", "batch"):
            raise UserError(f"curriculum pass_rule must be 'window' or 'batch', "
                            f"got {self.pass_rule!r}")
        if not 0 < self.threshold <= 1:
            raise UserError(f"curriculum threshold must lie in (0, 1], got {self.threshold!r}")
        if not isinstance(self.window, int) or self.window < 1:
            raise UserError(f"curriculum window must be a positive int, got {self.window!r}")
        if len(self.propositions) < 4:
            raise UserError("the sequence curriculum needs at least 4 propositions")

    @property
    def current(self) -> Stage:
        """The stage sequences are drawn from now."""
        return self.stages[self.stage]

    @property
    def stage_threshold(self) -> float:
        """The success the current stage must reach: its own threshold, else the curriculum's."""
        own = self.current.threshold
        return self.threshold if own is None else own

    def record(self, success: bool, sequence: ReachAvoid | None = None) -> bool:
        """Count one finished episode (of ``sequence``, which a listed stage needs); True when
        this moved the curriculum to the next stage (by ``pass_rule``)."""
        success, listed = bool(success), self.current.listed
        counted = self._record_task(success, sequence) if listed else True
        if not counted:
            passed = False
        elif self.pass_rule == "batch":
            passed = self._batch_passed(success, sequence)
        elif listed:
            rates = [_rate(o) for o in self._tasks().values()]
            passed = self._aggregate(rates) >= self.stage_threshold
        else:
            self.recent.append(success)
            if len(self.recent) > self.window:
                self.recent.popleft()
            passed = len(self.recent) == self.window and \
                sum(self.recent) >= self.stage_threshold * self.window
        if not passed or self.stage == len(self.stages) - 1:
            return False
        self.stage += 1
        self.recent.clear()
        self.task_outcomes = None
        return True

    def _tasks(self) -> dict[ReachAvoid, deque]:
        if self.task_outcomes is None:
            self.task_outcomes = {t: deque(maxlen=PAIR_MEMORY)
                                  for t in listed_tasks(self.current, self.propositions)}
        return self.task_outcomes

    def _record_task(self, success: bool, sequence: ReachAvoid | None) -> bool:
        """Remember a listed task's episode for its drawing weight; False for a sequence that
        is not one of the stage's tasks (drawn before the stage began: not counted)."""
        tasks = self._tasks()
        if sequence not in tasks:
            return False
        tasks[sequence].append(success)
        return True

    def _batch_passed(self, success: bool, sequence: ReachAvoid | None) -> bool:
        """Add the episode to the block; when the block is full, whether the mean (or min)
        over its tasks of their success in it reaches the threshold (and start a new block)."""
        self.recent.append((sequence, success))
        if len(self.recent) < self.window:
            return False
        per_task: dict[Any, list[bool]] = {}
        for seq, won in self.recent:
            per_task.setdefault(seq, []).append(won)
        self.recent.clear()
        return self._aggregate([sum(w) / len(w) for w in per_task.values()]) >= \
            self.stage_threshold

    def _aggregate(self, rates: list[float]) -> float:
        return min(rates) if self.current.aggregate == "min" else float(np.mean(rates))

    def sample(self, rng: np.random.Generator) -> ReachAvoid:
        """A sequence of the current stage (letters are sets of the propositions)."""
        return self.draw(rng).sequence

    def draw(self, rng: np.random.Generator) -> Task:
        """A task of the current stage: its sequence, and the laps that complete a stay."""
        st = self.current
        if st.listed:
            return Task(_least_successful(self._tasks(), st.temperature, rng))
        if st.stay and rng.random() < st.stay:
            return self._stay_task(rng, st)
        return Task(self._random_sequence(rng, st))

    def _stay_task(self, rng: np.random.Generator, st: Stage) -> Task:
        """Reach p avoiding 0-2 other letters, jump, then stay on p (every other letter,
        none included, is avoided) for ``stay_steps`` laps of the one-step loop."""
        props = self.propositions
        p = props[int(rng.integers(len(props)))]
        others = [q for q in props if q != p]
        m = int(rng.integers(st.stay_avoid[0], st.stay_avoid[1] + 1))
        avoid = frozenset(frozenset((others[i],))
                          for i in rng.choice(len(others), size=m, replace=False))
        on_p = frozenset({frozenset((p,))})
        off_p = frozenset({frozenset()} | {frozenset((q,)) for q in others})
        steps = (Step(0, 1, on_p, avoid), Step(1, 2, frozenset(), frozenset(), epsilon=True))
        return Task(ReachAvoid(steps, (Step(2, 2, on_p, off_p, accepting=True),)),
                    laps=st.stay_steps)

    def _random_sequence(self, rng: np.random.Generator, st: Stage) -> ReachAvoid:
        props = self.propositions
        n = int(rng.integers(st.steps[0], st.steps[1] + 1))
        steps: list[Step] = []
        previous: frozenset[str] = frozenset()
        for k in range(n):
            reach, avoid = self._sets(rng, st, exclude=previous)
            steps.append(Step(k, k + 1, reach, avoid))
            previous = frozenset(p for x in reach for p in x)
        if rng.random() >= st.loop:
            return ReachAvoid(tuple(steps), ())
        if rng.random() < 0.5:  # recurrence: laps of 1-2 reach steps
            laps = []
            for k in range(int(rng.integers(1, 3))):
                reach, avoid = self._sets(rng, st, exclude=previous)
                laps.append(Step(n + k, n + k + 1, reach, avoid, accepting=k == 0))
                previous = frozenset(p for x in reach for p in x)
            return ReachAvoid(tuple(steps), tuple(laps))
        bad = rng.choice(len(props), size=int(rng.integers(1, 3)), replace=False)
        avoid = frozenset(frozenset((props[i],)) for i in bad)
        stay = frozenset({frozenset()} | {frozenset((p,)) for p in props}) - avoid
        jump = Step(n, n + 1, frozenset(), frozenset(), epsilon=True)
        return ReachAvoid((*steps, jump), (Step(n + 1, n + 1, stay, avoid, accepting=True),))

    def _sets(self, rng: np.random.Generator, st: Stage, exclude: frozenset[str],
              ) -> tuple[LetterSet, LetterSet]:
        """A reach set and a disjoint avoid set, the reach set avoiding ``exclude``."""
        props = self.propositions
        order = [props[i] for i in rng.permutation(len(props))]
        pool = [p for p in order if p not in exclude]
        k = int(rng.integers(st.reach[0], st.reach[1] + 1))
        rest = [p for p in (order if st.avoid_previous else pool) if p not in pool[:k]]
        reach = pool[:k]
        m = int(rng.integers(st.avoid[0], st.avoid[1] + 1))
        return (frozenset(frozenset((p,)) for p in reach),
                frozenset(frozenset((p,)) for p in rest[:m]))

    def log_fields(self) -> dict[str, int]:
        """The stage for the training log (1-based)."""
        return {"curriculum_stage": self.stage + 1}


def _rate(outcomes: deque) -> float:
    """The success rate of recent episodes; none counts as failed."""
    return sum(outcomes) / len(outcomes) if outcomes else 0.0


def _least_successful(outcomes: Mapping[Any, deque], temperature: float,
                      rng: np.random.Generator) -> Any:
    """A key of ``outcomes`` drawn by a softmax of −(its recent success) / ``temperature``."""
    keys = list(outcomes)
    rates = np.array([_rate(o) for o in outcomes.values()])
    logits = -rates / temperature
    weights = np.exp(logits - logits.max())
    return keys[int(rng.choice(len(keys), p=weights / weights.sum()))]


def listed_tasks(stage: Stage, propositions: Sequence[str]) -> list[ReachAvoid]:
    """Every task of a listed stage, as DeepLTL lists them (``all_reach_tasks``,
    ``all_reach_avoid_tasks``): chains of ``stage.steps[0]`` steps over single letters."""
    props = list(propositions)
    if stage.listed == "reach":
        singles: list[tuple[str, str | None]] = [(p, None) for p in props]
    else:
        singles = [(p, q) for p in props for q in props if p != q]
    chains = [[x] for x in singles]
    for _ in range(stage.steps[0] - 1):
        chains = [[x, *c] for c in chains for x in singles if x[0] not in c[0]]
    out = []
    for chain in chains:
        steps = tuple(Step(k, k + 1, frozenset({frozenset((p,))}),
                           frozenset({frozenset((q,))}) if q else frozenset())
                      for k, (p, q) in enumerate(chain))
        out.append(ReachAvoid(steps, ()))
    return out


def make_curriculum(propositions: Sequence[str], name: str = "staged",
                    threshold: float | None = None, window: int = 100) -> Curriculum:
    """The curriculum ``name`` of ``CURRICULA`` over ``propositions``, at its own threshold
    unless ``threshold`` is given."""
    if name not in CURRICULA:
        raise UserError(f"unknown sequence curriculum {name!r}; allowed: {sorted(CURRICULA)}")
    stages, own = CURRICULA[name]
    return Curriculum(tuple(propositions), stages=stages,
                      threshold=own if threshold is None else float(threshold), window=window,
                      pass_rule=PASS_RULES.get(name, "window"))
