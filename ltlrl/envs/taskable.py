"""The Taskable MDP wrapper: any gymnasium env + a labelling function + a task sampler.

Each episode draws an LTL task, progresses it with the events of every step, and rewards +1 when
the task progresses to ``TRUE`` and -1 when it progresses to ``FALSE`` (Definition 3.2 of the
paper). The labelling function is evaluated after the base env's step: ``L(env, action)`` sees
the state the action led to, as the paper's event detectors do.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ltlcore import ParseError, parse
from ltlcore.formula import TRUE, Formula
from ltlcore.parser import as_formula
from ltlcore.progression import progress
from ltlcore.simplifier import simplify
from ltlcore.tasks import FixedTasks, TaskSampler, preset, preset_names

from ..errors import UserError
from .cosafety import CoSafetyCheck, warn_if_not_cosafe
from .myopic import myopic_vector
from .reward import outcome, task_over, task_reward, timed_out
from .spaces import FormulaSpace

__all__ = ["TaskableEnv", "TASK_OBSERVATIONS", "events_labeller", "resolve_sampler",
           "task_caption"]

TASK_OBSERVATIONS = ("full", "none", "partial", "drop")

Labeller = Callable[[gym.Env, Any], frozenset]


def events_labeller(env: gym.Env, action: Any) -> frozenset:
    """Labelling function of the built-in worlds: the bare world's own ``events()``."""
    return env.unwrapped.events()  # type: ignore[attr-defined]  # the worlds' own method


def resolve_sampler(tasks: TaskSampler | str | Formula | Sequence[Formula | str],
                    propositions: tuple[str, ...]) -> TaskSampler:
    """A task sampler from: a ``TaskSampler`` (``.sample(rng)``), a preset name of
    ``ltlcore.tasks.preset``, one formula (``Formula`` or text) or a list of formulas (uniform)."""
    if isinstance(tasks, TaskSampler):
        return tasks
    if isinstance(tasks, str) and tasks in preset_names():
        return preset(tasks, propositions=propositions)
    if isinstance(tasks, (Formula, str)):
        tasks = [tasks]
    if (
        isinstance(tasks, (list, tuple))
        and tasks
        and all(isinstance(t, (Formula, str)) for t in tasks)
    ):
        formulas = tuple(_formula_or_preset(t, propositions) for t in tasks)
        if len(formulas) == 1 and not isinstance(formulas[0], Formula):
            return formulas[0]
        if all(isinstance(f, Formula) for f in formulas):
            return FixedTasks(formulas, propositions=propositions)
    raise UserError(
        f"tasks must be a preset name ({', '.join(preset_names())}), a formula, a list of "
        f"formulas or a sampler with .sample(rng), got {tasks!r}"
    )


def _formula_or_preset(task: Formula | str, propositions: tuple[str, ...]) -> Any:
    """A formula (given, or text over ``propositions``), else the preset sampler of that name
    (LTL2Action-style names such as ``Eventually_1_5_1_4``); neither is an error naming both."""
    if isinstance(task, Formula):
        return task
    try:
        f = parse(task)
        problem = (
            (
                f"uses propositions {sorted(f.atoms - set(propositions))} that the env cannot "
                f"produce (allowed: {list(propositions)})"
            )
            if not f.atoms <= set(propositions)
            else ""
        )
    except ParseError as exc:
        problem = f"does not parse: {exc}"
    if not problem:
        return f
    try:
        return preset(task, propositions=propositions)
    except ValueError as exc:
        raise UserError(f"{exc}; read as a formula, {task!r} {problem}") from None


def task_caption(task: Formula, progressed: Formula) -> str:
    """The caption of a rendered frame: the progressed task, and the original once it differs."""
    return str(task) if progressed is task else f"{progressed}   (was: {task})"


class TaskableEnv(gym.Wrapper):
    """The paper's Taskable MDP: observations carry the task, rewards come from progression.

    ## Description
    Wraps a bare world with ``propositions`` (Definition 3.2): each episode draws a task from
    ``sampler``, and each step progresses it through the events the ``labeller`` reports.
    Tasks are drawn from a stream seeded by each seeded ``reset``, or by ``task_seed`` when
    given (then envs seeded alike draw the same task sequence whatever their reset seeds).

    ## Action space
    The world's.

    ## Observation space
    ``Dict``: ``"obs"`` the world's observation (absent for worlds without one), ``"task"``
    per ``task_observation``: ``full`` the progressed formula, ``none`` the original task,
    ``partial`` the Myopic vector, ``drop`` no task.

    ## Rewards
    The world's reward plus the task's: +1 when it progresses to true, -1 to false
    (``ltlrl/envs/reward.py``).

    ## Starting state
    The world's reset, a fresh task (or ``reset(options={"task": ...})``), simplified.

    ## Episode end
    Terminated when the task is satisfied or falsified (or the world terminates); truncated
    after ``max_steps`` steps. The last info says which under ``satisfied``/``falsified``.

    ## Arguments
    ``env``, ``labeller`` (``events_labeller`` for the built-in worlds), ``sampler`` (a
    ``TaskSampler``, a preset name, a formula or a list of them), ``task_observation``,
    ``propositions`` (default: the world's), ``max_steps``, ``task_seed``.

    ## Example
    >>> from ltlrl.envs import LTLBootcamp
    >>> env = TaskableEnv(LTLBootcamp("ab"), events_labeller, "F b", max_steps=5)
    >>> obs, info = env.reset(seed=0)
    >>> obs["task"], env.step(1)[1:3], env.progressed
    (parse('F b'), (1.0, True), parse('1'))
    """

    rewards_infinite_tasks = False
    """Whether tasks that are not co-safe earn rewards here (the automaton-tracked env): if
    not, drawing one warns."""

    def __init__(
        self,
        env: gym.Env,
        labeller: Labeller,
        sampler: TaskSampler | str | Formula | Sequence[Formula | str],
        task_observation: str = "full",
        propositions: Iterable[str] | None = None,
        max_steps: int | None = None,
        task_seed: int | None = None,
    ) -> None:
        super().__init__(env)
        if task_observation not in TASK_OBSERVATIONS:
            raise UserError(
                f"unknown task_observation {task_observation!r}; allowed: {list(TASK_OBSERVATIONS)}"
            )
        if propositions is None:
            propositions = getattr(env.unwrapped, "propositions", None)
        if propositions is None:
            raise UserError("propositions must be given (the env has no 'propositions' attribute)")
        self.propositions: tuple[str, ...] = tuple(propositions)
        self._prop_set = frozenset(self.propositions)
        self.labeller = labeller
        self.sampler = resolve_sampler(sampler, self.propositions)
        self._cosafety = CoSafetyCheck(self.sampler, enabled=not self.rewards_infinite_tasks)
        extra = set(getattr(self.sampler, "propositions", ())) - self._prop_set
        if extra:
            raise UserError(
                f"the task sampler uses propositions {sorted(extra)} that the env cannot produce; "
                f"allowed: {list(self.propositions)}"
            )
        if max_steps is not None and max_steps <= 0:
            raise UserError(f"max_steps must be positive or None, got {max_steps!r}")
        self.max_steps = max_steps
        self.task_seed = task_seed
        self.task_observation = task_observation
        self._myopic_cache: dict[Formula, np.ndarray] = {}
        self._has_env_obs = getattr(env.unwrapped, "has_observation", True)
        if not self._has_env_obs and task_observation == "drop":
            raise UserError(
                f"{type(env.unwrapped).__name__} has no observation of its own, so "
                "task_observation='drop' would leave nothing to observe; allowed here: "
                f"{[m for m in TASK_OBSERVATIONS if m != 'drop']}"
            )
        self.observation_space = self._build_observation_space(env.observation_space)
        self._discrete_n = (
            env.action_space.n if isinstance(env.action_space, spaces.Discrete) else None
        )
        self._box_bounds = _flat_box_bounds(env.action_space)
        self._task_rng = random.Random()
        self._task: Formula = TRUE
        self._formula: Formula = TRUE
        self._steps = 0
        self._was_reset = False

    def _build_observation_space(self, env_space: spaces.Space) -> spaces.Dict:
        """``Dict(obs=<env's space>, task=<task space>)`` for the chosen task observation."""
        entries: dict[str, spaces.Space] = {}
        if self._has_env_obs:
            entries["obs"] = env_space
        if self.task_observation in ("full", "none"):
            entries["task"] = FormulaSpace(self.propositions, sampler=self.sampler)
        elif self.task_observation == "partial":
            entries["task"] = spaces.Box(-1.0, 1.0, (len(self.propositions),), np.float32)
        return spaces.Dict(entries)

    # --- the episode ------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict, dict]:
        """Reset the world and draw a task (or take ``options["task"]``)."""
        options = dict(options or {})
        task = options.pop("task", None)
        obs, info = self.env.reset(seed=seed, options=options or None)
        if seed is not None:
            self._task_rng = random.Random(seed if self.task_seed is None else self.task_seed)
        if task is not None:
            self._task = self.check_task(task)
            if not self.rewards_infinite_tasks:
                warn_if_not_cosafe(self._task)
        else:
            self._task = self.sampler.sample(self._task_rng)
            self._cosafety.drawn(self._task)
        # the progressed formula is always in simplified normal form, from the first step on
        self._formula = simplify(self._task)
        self._steps = 0
        self._was_reset = True
        info = dict(info)
        info.update(task=self._task, progressed=self._formula, events=frozenset())
        return self._observe(obs), info

    def check_task(self, task: Formula | str) -> Formula:
        """The task as a Formula; error if it mentions propositions the env cannot produce."""
        f = as_formula(task)
        extra = f.atoms - self._prop_set
        if extra:
            raise UserError(
                f"task {f} uses propositions {sorted(extra)} that the env cannot produce; "
                f"allowed: {list(self.propositions)}"
            )
        return f

    def step(self, action: Any) -> tuple[dict, SupportsFloat, bool, bool, dict]:
        """Step the world, progress the task with the step's events, add the task reward."""
        obs, reward, terminated, truncated, info = self._world_step(action)
        formula = self._formula
        reward = float(reward) + task_reward(formula)
        terminated = terminated or task_over(formula)
        truncated = truncated or bool(not terminated and timed_out(self._steps, self.max_steps))
        if terminated or truncated:
            info.update(outcome(formula))
        return self._observe(obs), reward, bool(terminated), bool(truncated), info

    def _world_step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        """Step the world with a checked action, read its events and progress the task: the
        world's observation, reward, end flags and the info with task, progressed and events."""
        if not self._was_reset:
            raise RuntimeError("call reset() before step()")
        if not (
            type(action) is int and self._discrete_n is not None and 0 <= action < self._discrete_n
        ) and not self._inside_box(action):
            self._check_action(action)
        obs, reward, terminated, truncated, info = self.env.step(action)
        events = self.labeller(self.env, action)
        if not isinstance(events, frozenset):
            events = frozenset(events)
        if not events <= self._prop_set:
            raise ValueError(
                "the labelling function returned unknown propositions "
                f"{sorted(events - self._prop_set)}; "
                f"allowed: {list(self.propositions)}"
            )
        formula = self._formula = progress(self._formula, events)
        self._steps += 1
        info = dict(info)
        info.update(task=self._task, progressed=formula, events=events)
        return obs, float(reward), bool(terminated), bool(truncated), info

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Unpickle (checkpoints hold their envs), filling in what older pickles lack."""
        self.__dict__.update(state)
        if "_box_bounds" not in state:
            self._box_bounds = _flat_box_bounds(self.env.action_space)

    def _inside_box(self, action: Any) -> bool:
        """Whether ``action`` is, plainly, inside a 1-D Box action space: an array of its
        dtype and shape within its bounds (what ``Box.contains`` says, without its numpy
        calls per step; anything else goes to ``_check_action``)."""
        bounds = self._box_bounds
        if bounds is None or type(action) is not np.ndarray:
            return False
        low, high, shape, dtype = bounds
        if action.shape != shape or action.dtype != dtype:
            return False
        return all(lo <= v <= hi for lo, v, hi in zip(low, action.tolist(), high))

    def _check_action(self, action: Any) -> None:
        """Raise a clear error for an action outside the world's action space."""
        space = self.env.action_space
        try:
            ok = space.contains(action)
        except Exception:  # noqa: BLE001 - a malformed action is just "not contained"
            ok = False
        if not ok:
            raise ValueError(f"action {action!r} is outside the action space {space}")

    def _observe(self, obs: Any) -> dict:
        """The Dict observation for the configured task observation mode."""
        out: dict[str, Any] = {"obs": obs} if self._has_env_obs else {}
        mode = self.task_observation
        if mode == "full":
            out["task"] = self._formula
        elif mode == "none":
            out["task"] = self._task
        elif mode == "partial":
            vec = self._myopic_cache.get(self._formula)
            if vec is None:
                vec = self._myopic_cache[self._formula] = np.array(
                    myopic_vector(self._formula, self.propositions), dtype=np.float32)
            out["task"] = vec.copy()
        return out

    # --- accessors and rendering ------------------------------------------------------------
    @property
    def task(self) -> Formula:
        """The episode's original task."""
        return self._task

    @property
    def progressed(self) -> Formula:
        """The task progressed through the events so far."""
        return self._formula

    def render(self) -> Any:
        """The world's picture or text with the task as caption (fixed-size frames).

        A bare world with ``set_caption(text)`` (ZoneEnv) draws the caption itself; for the other
        worlds a fixed-height caption band is added under the picture.
        """
        text = task_caption(self._task, self._formula)
        bare = self.env.unwrapped
        if hasattr(bare, "set_caption"):
            bare.set_caption(text)
            return self.env.render()
        frame = self.env.render()
        if isinstance(frame, np.ndarray):
            from .render import add_caption

            return add_caption(frame, f"task: {text}")
        if isinstance(frame, str):
            return f"{frame}\ntask: {text}\n"
        return frame


def _flat_box_bounds(space: gym.Space) -> tuple[list[float], list[float], tuple[int, ...],
                                                  np.dtype] | None:
    """A 1-D Box's bounds as lists, with its shape and dtype, for ``_inside_box`` (None: no
    such space)."""
    if not isinstance(space, spaces.Box) or len(space.shape) != 1:
        return None
    return space.low.tolist(), space.high.tolist(), space.shape, space.dtype
