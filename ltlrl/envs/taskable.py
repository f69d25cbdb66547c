"""The Taskable MDP wrapper: any gymnasium env + a labelling function + a task sampler.

Each episode draws an LTL task, progresses it with the events of every step, and rewards +1 when
the task progresses to ``TRUE`` and -1 when it progresses to ``FALSE`` (Definition 3.2 of the
paper). The labelling function is evaluated after the base env's step: ``L(env, action)`` sees
the state the action led to, as the paper's event detectors do.
"""

from __future__ import annotations

import random
from typing import Any, Callable, Iterable, Mapping, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ltlcore.formula import FALSE, TRUE, Formula
from ltlcore.progression import progress

from .spaces import FormulaSpace

__all__ = [
    "TaskableEnv", "TASK_OBSERVATIONS", "events_labeller", "as_formula", "resolve_sampler",
    "ChoiceSampler", "Progressor", "myopic_vector",
]

TASK_OBSERVATIONS = ("full", "none", "partial", "drop")
RESET_OPTIONS = ("task",)

Labeller = Callable[[gym.Env, Any], frozenset]


def events_labeller(env: gym.Env, action: Any) -> frozenset:
    """Labelling function of the built-in worlds: the bare world's own ``events()``."""
    return env.unwrapped.events()


def as_formula(task: Formula | str) -> Formula:
    """A task given as a ``Formula`` or as text in ltlcore (Spot) syntax."""
    if isinstance(task, Formula):
        return task
    if isinstance(task, str):
        try:
            from ltlcore.parser import parse
        except ImportError as exc:  # pragma: no cover - only while the parser is missing
            raise ValueError(f"cannot parse task {task!r}: ltlcore.parser is unavailable") from exc
        return parse(task)
    raise ValueError(f"a task must be an ltlcore Formula or a string, got {type(task).__name__}: {task!r}")


class ChoiceSampler:
    """A task sampler that draws uniformly from a fixed list of formulas."""

    def __init__(self, tasks: Iterable[Formula | str], propositions: Iterable[str] | None = None):
        self.tasks = tuple(as_formula(t) for t in tasks)
        if not self.tasks:
            raise ValueError("ChoiceSampler needs at least one task")
        atoms = frozenset().union(*(t.atoms for t in self.tasks))
        self.propositions = tuple(propositions) if propositions is not None else tuple(sorted(atoms))

    def sample(self, rng: random.Random) -> Formula:
        """One task, uniformly at random."""
        return self.tasks[rng.randrange(len(self.tasks))]

    def __repr__(self) -> str:
        return f"ChoiceSampler({[str(t) for t in self.tasks]})"


def resolve_sampler(tasks: Any, propositions: tuple[str, ...]) -> Any:
    """A sampler from a preset name of ``ltlcore.tasks.preset``, a formula, or a sampler object."""
    if hasattr(tasks, "sample"):
        return tasks
    if isinstance(tasks, Formula):
        return ChoiceSampler([tasks], propositions)
    if isinstance(tasks, str):
        try:
            from ltlcore import tasks as task_module
        except ImportError as exc:
            raise ValueError(
                f"task preset {tasks!r} needs ltlcore.tasks, which is not available; "
                "pass a sampler object (with .sample(rng) and .propositions) instead"
            ) from exc
        return task_module.preset(tasks, propositions=propositions)
    raise ValueError(
        f"tasks must be a preset name, a Formula or a sampler with .sample(rng), got {tasks!r}"
    )


def myopic_vector(f: Formula, propositions: tuple[str, ...]) -> np.ndarray:
    """The myopic baseline's per-proposition vector in {1, 0, -1} (from ``ltlcore.tasks``)."""
    from ltlcore.tasks import myopic_vector as core_myopic

    return np.asarray(core_myopic(f, propositions), dtype=np.float32)


class Progressor:
    """Memoized progression keyed on (formula, event index); events come from a fixed alphabet."""

    def __init__(self) -> None:
        self._table: dict[tuple[Formula, frozenset], Formula] = {}

    def __call__(self, f: Formula, events: frozenset) -> Formula:
        key = (f, events)
        nxt = self._table.get(key)
        if nxt is None:
            relevant = events & f.atoms  # progression only looks at f's own atoms
            nxt = self._table.get((f, relevant)) if relevant != events else None
            if nxt is None:
                nxt = progress(f, relevant)
                self._table[(f, relevant)] = nxt
            if len(self._table) > 500_000:
                self._table.clear()
            self._table[key] = nxt
        return nxt


class TaskableEnv(gym.Wrapper):
    """The paper's Taskable MDP: observations carry the task, rewards come from progression."""

    def __init__(
        self,
        env: gym.Env,
        labeller: Labeller,
        sampler: Any,
        task_observation: str = "full",
        propositions: Iterable[str] | None = None,
        max_steps: int | None = None,
    ) -> None:
        super().__init__(env)
        if task_observation not in TASK_OBSERVATIONS:
            raise ValueError(
                f"unknown task_observation {task_observation!r}; allowed: {list(TASK_OBSERVATIONS)}"
            )
        if propositions is None:
            propositions = getattr(env.unwrapped, "propositions", None)
        if propositions is None:
            raise ValueError("propositions must be given (the env has no 'propositions' attribute)")
        self.propositions: tuple[str, ...] = tuple(propositions)
        self._prop_set = frozenset(self.propositions)
        self.labeller = labeller
        self.sampler = resolve_sampler(sampler, self.propositions)
        extra = set(getattr(self.sampler, "propositions", ())) - self._prop_set
        if extra:
            raise ValueError(
                f"the task sampler uses propositions {sorted(extra)} that the env cannot produce; "
                f"allowed: {list(self.propositions)}"
            )
        if max_steps is not None and max_steps <= 0:
            raise ValueError(f"max_steps must be positive or None, got {max_steps!r}")
        self.max_steps = max_steps
        self.task_observation = task_observation
        self._progress = Progressor()
        self._myopic_cache: dict[Formula, np.ndarray] = {}
        self._has_env_obs = getattr(env.unwrapped, "has_observation", True)
        self.observation_space = self._build_observation_space(env.observation_space)
        self._discrete_n = env.action_space.n if isinstance(env.action_space, spaces.Discrete) else None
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
            self._task_rng = random.Random(seed)
        self._task = self.check_task(task) if task is not None else self.sampler.sample(self._task_rng)
        self._formula = self._task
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
            raise ValueError(
                f"task {f} uses propositions {sorted(extra)} that the env cannot produce; "
                f"allowed: {list(self.propositions)}"
            )
        return f

    def step(self, action: Any) -> tuple[dict, SupportsFloat, bool, bool, dict]:
        """Step the world, progress the task with the step's events, add the task reward."""
        if not self._was_reset:
            raise RuntimeError("call reset() before step()")
        if not (type(action) is int and self._discrete_n is not None and 0 <= action < self._discrete_n):
            self._check_action(action)
        obs, reward, terminated, truncated, info = self.env.step(action)
        events = self.labeller(self.env, action)
        if not isinstance(events, frozenset):
            events = frozenset(events)
        if not events <= self._prop_set:
            raise ValueError(
                f"the labelling function returned unknown propositions {sorted(events - self._prop_set)}; "
                f"allowed: {list(self.propositions)}"
            )
        formula = self._formula = self._progress(self._formula, events)
        self._steps += 1
        reward = float(reward)
        if formula is TRUE:
            reward += 1.0
            terminated = True
        elif formula is FALSE:
            reward -= 1.0
            terminated = True
        if self.max_steps is not None and self._steps >= self.max_steps and not terminated:
            truncated = True
        info = dict(info)
        info.update(task=self._task, progressed=formula, events=events)
        if terminated or truncated:
            info["satisfied"] = formula is TRUE
            info["falsified"] = formula is FALSE
        return self._observe(obs), reward, bool(terminated), bool(truncated), info

    def _check_action(self, action: Any) -> None:
        """Raise a clear error for an action outside the action space."""
        try:
            ok = self.action_space.contains(action)
        except Exception:  # noqa: BLE001 - a malformed action is just "not contained"
            ok = False
        if not ok:
            raise ValueError(f"action {action!r} is outside the action space {self.action_space}")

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
                vec = self._myopic_cache[self._formula] = myopic_vector(self._formula, self.propositions)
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
        """The world's picture or text with the task in the caption."""
        frame = self.env.render()
        caption = f"task: {self._task}    now: {self._formula}"
        if isinstance(frame, np.ndarray):
            from .render import add_caption

            return add_caption(frame, caption)
        if isinstance(frame, str):
            return f"{frame}\n{caption}\n"
        return frame
