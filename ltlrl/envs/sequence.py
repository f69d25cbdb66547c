"""Reach-avoid sequences as observations, and the env that trains on them by curriculum.

A reach-avoid sequence (``ltlcore.reach_avoid``: steps with ``reach``/``avoid`` letter sets,
ε-steps, a ``loop`` for infinite tasks) is shown to an agent as an array: one row per step,
its reach and avoid sets as masks over the world's letter slots (slot 0 is the letter with no
proposition true, slot ``1 + i`` the letter ``{propositions[i]}``: one-hot worlds only), then
an ε flag, a loop flag and a valid flag (``SequenceLayout``).

``SequenceEnv`` trains on sequences sampled directly, not on formulas (as DeepLTL does): +1
and the end on completing a finite sequence, +1 per lap of a loop, −1 and the end on a letter
of the current step's avoid set. The sequences come from a ``Curriculum``
(``ltlrl.envs.curriculum``); ``SequenceVectorEnv`` shares one curriculum between its envs and
reports the stage for ``log.csv``.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ltlcore.automata.reach_avoid import LetterSet, ReachAvoid, Step

from ..errors import UserError

# Stage and Task stay importable here: checkpoints pickled before the curriculum had its own
# module name them as ltlrl.envs.sequence.Stage (and .Curriculum, .Task)
from .curriculum import Curriculum, Stage, Task, make_curriculum  # noqa: F401
from .registry import WORLDS
from .vector import TaskSyncVectorEnv

__all__ = ["SequenceLayout", "SequenceEnv", "SequenceVectorEnv", "make_sequence_vec",
           "SEQUENCE_OPTIONS"]

FLAGS = 3  # epsilon, loop, valid


@dataclass(frozen=True)
class SequenceLayout:
    """How a sequence becomes an array of shape ``(max_steps, width)`` over ``propositions``."""

    propositions: tuple[str, ...]
    max_steps: int = 8

    def __post_init__(self) -> None:
        if not isinstance(self.max_steps, int) or self.max_steps < 1:
            raise UserError(f"sequence max_steps must be a positive int, got {self.max_steps!r}")

    @property
    def slots(self) -> int:
        """Letter slots: the empty letter and one per proposition."""
        return len(self.propositions) + 1

    @property
    def width(self) -> int:
        """Features per step: reach mask, avoid mask, ε, loop, valid."""
        return 2 * self.slots + FLAGS

    def space(self) -> spaces.Box:
        """The observation space of an encoded sequence."""
        return spaces.Box(0.0, 1.0, (self.max_steps, self.width), np.float32)

    def letter_mask(self, letters: LetterSet, atoms: Collection[str]) -> np.ndarray:
        """The world's letter slots that ``letters`` (sets of ``atoms``) cover: the empty
        letter also covers every proposition outside ``atoms`` (the task ignores them)."""
        mask = np.zeros(self.slots, dtype=np.float32)
        for letter in letters:
            if len(letter) > 1:
                raise UserError(f"sequence observations need one-hot letters, got {set(letter)}")
            if letter:
                (p,) = letter
                mask[1 + self._index(p)] = 1.0
            else:
                mask[0] = 1.0
                for i, p in enumerate(self.propositions):
                    if p not in atoms:
                        mask[1 + i] = 1.0
        return mask

    def _index(self, p: str) -> int:
        try:
            return self.propositions.index(p)
        except ValueError:
            raise UserError(f"proposition {p!r} is not one of the world's "
                            f"{list(self.propositions)}") from None

    def encode(self, steps: Sequence[Step], loop_from: int | None,
               atoms: Collection[str]) -> np.ndarray:
        """Rows for ``steps`` (those from ``loop_from`` on are the loop), cut at ``max_steps``."""
        out = np.zeros((self.max_steps, self.width), dtype=np.float32)
        s = self.slots
        for k, step in enumerate(steps[:self.max_steps]):
            out[k, :s] = self.letter_mask(step.reach, atoms)
            out[k, s:2 * s] = self.letter_mask(step.avoid, atoms)
            out[k, 2 * s] = float(step.epsilon)
            out[k, 2 * s + 1] = float(loop_from is not None and k >= loop_from)
            out[k, 2 * s + 2] = 1.0
        return out

    def encode_sequence(self, seq: ReachAvoid, atoms: Collection[str]) -> np.ndarray:
        """A whole sequence: its prefix, then its loop (none when the loop is trivial)."""
        loop = () if trivial_loop(seq, atoms, self) else seq.loop
        return self.encode(seq.prefix + loop, len(seq.prefix) if loop else None, atoms)


def trivial_loop(seq: ReachAvoid, atoms: Collection[str], layout: SequenceLayout) -> bool:
    """Whether the loop asks nothing (every letter, nothing avoided): the task is done there,
    so the sequence is finite (a co-safe task's accepting sink)."""
    return bool(seq.loop) and all(
        not s.epsilon and not s.avoid and layout.letter_mask(s.reach, atoms).all()
        for s in seq.loop)


# --------------------------------------------------------------------------- the env

class SequenceEnv(gym.Wrapper):
    """A bare world whose task is a reach-avoid sequence drawn from a ``Curriculum``.

    ## Observation space
    ``{"obs": the world's observation, "sequence": the remaining steps (SequenceLayout)}``.

    ## Rewards
    +1 and the end when the last step of a finite sequence is reached, +1 each time a loop's
    lap is completed (the episode then runs to the time limit; a reach-stay task's laps pay
    nothing until the last of its ``Task.laps``, which pays +1 and ends it), −1 and the end on
    a letter of the current step's avoid set. ε-steps are passed at once (at test time the
    planner takes the automaton's jump). ``info`` at the end: ``satisfied``, ``falsified``,
    ``laps``.
    """

    def __init__(self, env: gym.Env, curriculum: Curriculum, max_steps: int,
                 layout: SequenceLayout) -> None:
        super().__init__(env)
        self.curriculum, self.max_steps, self.layout = curriculum, int(max_steps), layout
        self.propositions = curriculum.propositions
        self.observation_space = spaces.Dict({"obs": env.observation_space,
                                              "sequence": layout.space()})
        self._rng = np.random.default_rng()
        self.sequence = ReachAvoid((), ())
        self.lap_goal: int | None = None
        self._position = self._steps = self.laps = 0

    def reset(self, *, seed: int | None = None,
              options: Mapping[str, Any] | None = None) -> tuple[dict, dict]:
        """Reset the world and draw a task (or take ``options["sequence"]``, and
        ``options["laps"]`` that complete its loop)."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        obs, info = self.env.reset(seed=seed)
        given = (options or {}).get("sequence")
        task = Task(given, (options or {}).get("laps")) if given is not None \
            else self.curriculum.draw(self._rng)
        self.sequence, self.lap_goal = task.sequence, task.laps
        self._position = self._steps = self.laps = 0
        self._skip_epsilon()
        return self._observe(obs), {**info, "curriculum_stage": self.curriculum.stage + 1}

    def step(self, action: Any) -> tuple[dict, SupportsFloat, bool, bool, dict]:
        """One world step; the letter it produced moves along the sequence or breaks it."""
        obs, _, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        letter = self.env.unwrapped.events() & frozenset(self.propositions)  # type: ignore
        step = self._current()
        reward, satisfied, falsified = 0.0, False, False
        if step is not None and letter in step.avoid:
            reward, falsified, terminated = -1.0, True, True
        elif step is not None and letter in step.reach:
            self._position += 1
            if self._position == len(self.sequence):
                if self.sequence.loop:
                    self.laps += 1
                    self._position = len(self.sequence.prefix)
                    if self.lap_goal is None:
                        reward = 1.0
                    elif self.laps >= self.lap_goal:
                        reward, satisfied, terminated = 1.0, True, True
                else:
                    reward, satisfied, terminated = 1.0, True, True
            self._skip_epsilon()
        truncated = bool(truncated or (not terminated and self._steps >= self.max_steps))
        info = dict(info)
        if terminated or truncated:
            laps_count = self.lap_goal is None and bool(self.sequence.loop)
            success = satisfied or (laps_count and self.laps > 0 and not falsified)
            self.curriculum.record(success, self.sequence)
            info.update(satisfied=satisfied, falsified=falsified, laps=self.laps)
        return self._observe(obs), reward, bool(terminated), truncated, info

    def _current(self) -> Step | None:
        steps = self.sequence.steps
        return steps[self._position] if self._position < len(steps) else None

    def _skip_epsilon(self) -> None:
        """Pass ε-steps (a stay loop's jump): the agent has nothing to do for them here."""
        steps = self.sequence.steps
        while self._position < len(steps) and steps[self._position].epsilon:
            self._position += 1

    def remaining(self) -> tuple[tuple[Step, ...], int | None]:
        """The steps still to do, and where the loop starts among them (None: no loop)."""
        prefix, loop, p = self.sequence.prefix, self.sequence.loop, self._position
        if p < len(prefix):
            return prefix[p:] + loop, (len(prefix) - p) if loop else None
        j = p - len(prefix)
        return loop[j:] + loop[:j], 0 if loop else None

    def _observe(self, obs: Any) -> dict:
        steps, loop_from = self.remaining()
        return {"obs": obs, "sequence": self.layout.encode(steps, loop_from, self.propositions)}


class SequenceVectorEnv(TaskSyncVectorEnv):
    """``SequenceEnv``\\ s side by side, sharing one curriculum; ``log_fields`` gives the stage."""

    log_columns = ("curriculum_stage",)

    def __init__(self, env_fns: Sequence[Any], curriculum: Curriculum,
                 seed: int | None = None) -> None:
        super().__init__(env_fns, seed=seed)
        self.curriculum = curriculum
        self.propositions = curriculum.propositions

    def log_fields(self) -> dict[str, int]:
        """What the training log records of the envs: the curriculum's stage."""
        return self.curriculum.log_fields()


SEQUENCE_OPTIONS: Mapping[str, Any] = {"timeout": None, "sequence_steps": 8,
                                       "curriculum": "staged", "threshold": None,
                                       "window": 100}
"""The sequence env's own options (beside the bare world's), with their defaults: the
curriculum's name (``CURRICULA``) and its threshold (None: the curriculum's own)."""


class _SequenceMaker:
    """A ``SequenceEnv`` thunk that shares its vector env's curriculum."""

    def __init__(self, bare_id: str, world: dict[str, Any], curriculum: Curriculum,
                 timeout: int, layout: SequenceLayout) -> None:
        self.bare_id, self.world, self.curriculum = bare_id, world, curriculum
        self.timeout, self.layout = timeout, layout

    def __call__(self) -> SequenceEnv:
        return SequenceEnv(gym.make(self.bare_id, **self.world), self.curriculum, self.timeout,
                           self.layout)


def make_sequence_vec(world: str, num_envs: int, seed: int | None = None,
                      **kwargs: Any) -> SequenceVectorEnv:
    """``num_envs`` sequence envs on the world ``world`` (a short name of ``WORLDS``): the
    world's options, plus ``SEQUENCE_OPTIONS``; LetterWorld draws a new map every episode
    (``map_mode="fresh"``) unless told otherwise."""
    spec = WORLDS.get(world)
    if spec is None or spec.name == "bootcamp":
        raise UserError(f"the sequence env needs a world with an env observation; got {world!r}"
                        f" (allowed: {sorted(w for w in WORLDS if w != 'bootcamp')})")
    own = {k: kwargs.pop(k, v) for k, v in SEQUENCE_OPTIONS.items()}
    if spec.name == "letterworld":
        kwargs.setdefault("map_mode", "fresh")
        if kwargs["map_mode"] == "fixed":
            raise UserError("the sequence env draws a LetterWorld map per episode: map_mode "
                            "'fresh' or 'random', not 'fixed'")
    if spec.world_options is not None:
        unknown = sorted(set(kwargs) - set(spec.world_options))
        if unknown:
            raise UserError(f"unknown option(s) {unknown} for the sequence env on {world}; "
                            f"allowed: {sorted({*spec.world_options, *SEQUENCE_OPTIONS})}")
    probe = gym.make(spec.bare_id, **kwargs)
    props = tuple(probe.unwrapped.propositions)  # type: ignore[attr-defined]
    letters = getattr(probe.unwrapped, "event_letters", "all")
    probe.close()
    if letters != "one-hot":
        raise UserError(f"sequence observations need a one-hot world; {world} says {letters!r}")
    curriculum = make_curriculum(props, str(own["curriculum"]), own["threshold"],
                                 int(own["window"]))
    layout = SequenceLayout(props, int(own["sequence_steps"]))
    maker = _SequenceMaker(spec.bare_id, kwargs, curriculum, own["timeout"] or spec.timeout,
                           layout)
    return SequenceVectorEnv([maker] * num_envs, curriculum, seed=seed)
