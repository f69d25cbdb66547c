"""The automaton-tracked Taskable MDP: a task's limit-deterministic Büchi automaton (LDBA) run
beside the environment, so that infinite-horizon tasks (``G F a``, ``F G a``, ``G !c``) earn
rewards.

``AutomatonRun`` keeps the LDBA state of the episode's task, counts its accepting transitions
and takes the ε-jumps the agent chooses. ``AutomatonTaskableEnv`` is the Taskable env with one:
its extra action is the ε-jump, its reward rule is written in ``ltlrl.envs.reward``. The
automata come from ``ltlcore.to_ldba``, built once per task and letter set.
"""

from __future__ import annotations

import dataclasses
import functools
from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ltlcore import to_ldba
from ltlcore.automata.ldba import LDBA, StateLabel
from ltlcore.formula import Formula
from ltlcore.hierarchy import is_cosafe

from ..errors import UserError
from .reward import accepting_reward, outcome, task_over, task_reward, timed_out
from .spaces import FormulaSpace
from .taskable import TaskableEnv

__all__ = ["AutomatonOptions", "AutomatonRun", "AutomatonTaskableEnv", "Transition",
           "accepting_distance", "event_letters", "task_automaton"]

AUTOMATON_CACHE = 4096
"""Tasks whose automaton is kept (a task distribution repeats its tasks)."""


@functools.lru_cache(maxsize=AUTOMATON_CACHE)
def task_automaton(task: Formula, letters: str | tuple[frozenset[str], ...] | None) -> LDBA:
    """The task's LDBA over ``letters`` (``"one-hot"``, ``"all"`` or the letters themselves)."""
    return to_ldba(task, letters=letters)


@functools.lru_cache(maxsize=AUTOMATON_CACHE)
def accepting_distance(ldba: LDBA) -> tuple[float, ...]:
    """Per state, the fewest letters to read before an accepting edge (ε-jumps free; ``inf``
    where none is reachable): how close each state is to scoring."""
    n = len(ldba)
    back: list[set[int]] = [set() for _ in range(n)]
    dist = [float("inf")] * n
    frontier: deque[int] = deque()
    for q in ldba.states:
        for (target, accepting), _ in ldba.successors(q).items():
            back[target].add(q)
            if accepting and dist[q] > 1:
                dist[q] = 1
                frontier.append(q)
        for target in ldba.epsilon(q):
            back[target].add(-1 - q)  # an ε-edge: costs nothing
    while frontier:
        t = frontier.popleft()
        for code in back[t]:
            q, cost = (-1 - code, 0) if code < 0 else (code, 1)
            if dist[t] + cost < dist[q]:
                dist[q] = dist[t] + cost
                (frontier.appendleft if cost == 0 else frontier.append)(q)
    return tuple(dist)


@functools.lru_cache(maxsize=AUTOMATON_CACHE)
def jump_order(ldba: LDBA) -> tuple[tuple[int, ...], ...]:
    """Per state, its ε-jump targets nearest to an accepting edge first (then by state): the
    order of the ε-actions, computed once per automaton rather than at every step."""
    distance = accepting_distance(ldba)
    return tuple(tuple(sorted(ldba.epsilon(q), key=lambda t: (distance[t], t)))
                 for q in ldba.states)


@functools.lru_cache(maxsize=AUTOMATON_CACHE)
def label_texts(ldba: LDBA) -> tuple[str, ...]:
    """Every state's label printed once, for the env's info."""
    return tuple(str(label) for label in ldba.labels)


@dataclass(frozen=True)
class Transition:
    """What one letter (or ε-jump) did to the run: the edge was accepting; the run is lost."""

    accepting: bool
    sink: bool


class AutomatonRun:
    """The run of one episode's task on its LDBA: state, accepting visits and ε-jumps."""

    def __init__(self, ldba: LDBA) -> None:
        self.ldba = ldba
        self._targets = jump_order(ldba)
        self.state = ldba.initial
        self.visits = 0

    @property
    def label(self) -> StateLabel:
        """What the current state stands for (printable as formulas)."""
        return self.ldba.labels[self.state]

    @property
    def lost(self) -> bool:
        """Whether the run is in the rejecting sink: no continuation satisfies the task."""
        return self.ldba.is_sink(self.state)

    def jump_targets(self) -> tuple[int, ...]:
        """The ε-jumps open from here, nearest to an accepting edge first (then by state)."""
        return self._targets[self.state]

    @property
    def label_text(self) -> str:
        """The current state's label as printed (once per state and automaton)."""
        return label_texts(self.ldba)[self.state]

    def jump(self, choice: int = 0) -> Transition:
        """Take the ``choice``-th ε-jump of :meth:`jump_targets`; ValueError where there is
        none (the ε-action is illegal in this state)."""
        targets = self.jump_targets()
        if not 0 <= choice < len(targets):
            raise ValueError(f"no ε-jump {choice} from automaton state {self.state} "
                             f"({len(targets)} open: {list(targets)})")
        self.state = targets[choice]
        return Transition(False, self.lost)

    def step(self, letter: Iterable[str]) -> Transition:
        """Read one letter (the set of true propositions)."""
        self.state, accepting = self.ldba.transition(self.state, frozenset(letter))
        self.visits += accepting
        return Transition(accepting, self.lost)


@dataclass(frozen=True)
class AutomatonOptions:
    """How the automaton-tracked env runs (``gym.make(id, automaton={...})``; ``True``: these
    defaults)."""

    letters: str | None = None
    """The letters the world's labelling produces: ``one-hot`` (at most one proposition true,
    as in LetterWorld, LTLBootcamp, the door world and ZoneEnv), ``all``, or None: what the
    world says (its ``event_letters``), else ``all``."""
    epsilon_actions: int = 1
    """ε-actions added to a Discrete action space; action ``n + i`` takes the ``i``-th open
    ε-jump, nearest to an accepting edge first. A Box gets one more component: > 0 jumps."""
    eventual_discount: float | None = None
    """Discount the k-th accepting visit by this ** k (Voloshin et al. 2023); None: +1 each."""
    observe_state: bool = False
    """Add ``obs["automaton"]``: the LDBA state's label formula (the progressed formula stays
    in ``obs["task"]``)."""
    observe_run: bool = False
    """Add ``obs["automaton_task"]`` (the episode's original task, whose LDBA the env runs:
    ``task_automaton(task, letters)``) and ``obs["automaton_state"]`` (the run's state; -1 for
    a co-safe task, which runs no automaton), so that a planner can follow the run."""
    strict_epsilon: bool = False
    """An ε-action where the automaton has no jump raises ValueError (else it is a no-op that
    still counts as a step)."""
    eager_epsilon: bool = False
    """The env takes the first open ε-jump itself, at once, after the reset and after every
    world step: for a policy without ε-actions (one trained on co-safe tasks, a random walk),
    whose run would otherwise never leave the LDBA's initial part. Jumping at once is right for
    tasks under ``G`` and can be early for ``F G`` ones."""

    def __post_init__(self) -> None:
        if self.letters not in (None, "one-hot", "all"):
            raise UserError(f"automaton letters must be 'one-hot', 'all' or None, got "
                            f"{self.letters!r}")
        if not isinstance(self.epsilon_actions, int) or self.epsilon_actions < 1:
            raise UserError(f"epsilon_actions must be an int >= 1, got {self.epsilon_actions!r}")
        d = self.eventual_discount
        if d is not None and not (isinstance(d, (int, float)) and 0 < d <= 1):
            raise UserError(f"eventual_discount must lie in (0, 1] or be None, got {d!r}")

    @classmethod
    def of(cls, value: Any) -> AutomatonOptions:
        """From ``True``, a mapping of field names, or an ``AutomatonOptions``."""
        if isinstance(value, AutomatonOptions):
            return value
        if value is True:
            return cls()
        if isinstance(value, Mapping):
            names = {f.name for f in dataclasses.fields(cls)}
            unknown = sorted(set(value) - names)
            if unknown:
                raise UserError(f"unknown automaton option(s) {unknown}; allowed: {sorted(names)}")
            return cls(**value)
        raise UserError(f"automaton must be True or a mapping of {AutomatonOptions.__name__} "
                        f"fields, got {value!r}")


def event_letters(env: gym.Env) -> str:
    """The letters a world's labelling produces, as it declares them (``all`` if it does not)."""
    return str(getattr(env.unwrapped, "event_letters", "all"))


class AutomatonTaskableEnv(TaskableEnv):
    """The Taskable MDP tracking each task's LDBA: infinite-horizon tasks earn rewards.

    ## Description
    As ``TaskableEnv``, and beside progression the episode's task runs on its LDBA. Co-safe
    tasks keep the Taskable rule (+1 on progressing to true, -1 to false). Other tasks earn +1
    for each accepting transition and -1, ending the episode, when the run enters the
    rejecting sink; they end otherwise only by the time limit.

    ## Action space
    The world's plus the ε-jump: ``Discrete(n + epsilon_actions)``, or a ``Box`` with one more
    component (> 0: jump; an action of the world's own shape never jumps). An ε-jump does not
    step the world but counts toward the time limit.
    ``info["action_mask"]`` (Discrete) marks which actions are legal now.

    ## Observation space
    The Taskable env's, plus ``"automaton"`` (the state's label formula) with ``observe_state``,
    and ``"automaton_task"``/``"automaton_state"`` (the task the LDBA is of, the run's state)
    with ``observe_run``.

    ## Info
    ``automaton_state``, ``automaton_label``, ``accepting`` (this step's edge),
    ``accepting_visits`` (so far), ``epsilon`` (this step took a jump), ``epsilon_jumps`` (open
    now), ``epsilon_illegal`` (on an ε-action with no jump open), and at the end
    ``satisfied``/``falsified``.
    """

    rewards_infinite_tasks = True

    def __init__(self, env: gym.Env, labeller: Any, sampler: Any, task_observation: str = "full",
                 propositions: Iterable[str] | None = None, max_steps: int | None = None,
                 task_seed: int | None = None, automaton: Any = True) -> None:
        super().__init__(env, labeller, sampler, task_observation, propositions, max_steps,
                         task_seed)
        self.options = AutomatonOptions.of(automaton)
        self.letters = self.options.letters or event_letters(env)
        world = env.action_space
        if isinstance(world, spaces.Discrete):
            self._epsilon_base = int(world.n)
            self.action_space = spaces.Discrete(int(world.n) + self.options.epsilon_actions)
        elif isinstance(world, spaces.Box) and len(world.shape) == 1:
            if self.options.epsilon_actions != 1:
                raise UserError("a Box action space takes one ε component: epsilon_actions=1")
            self._epsilon_base = -1
            low = np.append(world.low, -1.0).astype(world.dtype)
            high = np.append(world.high, 1.0).astype(world.dtype)
            self.action_space = spaces.Box(low, high, dtype=world.dtype)  # type: ignore[arg-type]
        else:
            raise UserError(f"the automaton-tracked env needs a Discrete or 1-d Box action space, "
                            f"got {world!r}")
        extra: dict[str, spaces.Space] = {}
        if self.options.observe_state:
            extra["automaton"] = FormulaSpace(self.propositions)
        if self.options.observe_run:
            extra["automaton_task"] = FormulaSpace(self.propositions)
            extra["automaton_state"] = spaces.Box(-1, np.iinfo(np.int64).max, (), np.int64)
        if extra:
            assert isinstance(self.observation_space, spaces.Dict)
            self.observation_space = spaces.Dict({**self.observation_space.spaces, **extra})
        self.run: AutomatonRun | None = None
        self._last_obs: Any = None

    # --- the episode ------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: Mapping[str, Any] | None = None) -> tuple[dict, dict]:
        """Reset as the Taskable env; a task that is not co-safe gets its LDBA run."""
        obs, info = super().reset(seed=seed, options=options)
        task = self.task
        self.run = None if is_cosafe(task) else AutomatonRun(task_automaton(task, self.letters))
        self._jump_eagerly()
        self._last_obs = obs.get("obs")
        info.update(self._automaton_info(False, False))
        return self._with_state(obs), info

    def step(self, action: Any) -> tuple[dict, SupportsFloat, bool, bool, dict]:
        """A world step (progression, and the LDBA's letter) or an ε-jump."""
        choice = self._epsilon_choice(action)
        if choice is not None:
            return self._jump(choice)
        obs, reward, terminated, truncated, info = self._world_step(self._world_action(action))
        self._last_obs = obs
        formula, run = self._formula, self.run
        if run is None:  # a co-safe task: the Taskable rule
            reward += task_reward(formula)
            terminated = terminated or task_over(formula)
            accepting = False
        else:
            visits = run.visits
            moved = run.step(info["events"])
            accepting = moved.accepting
            reward += accepting_reward(accepting, moved.sink, visits,
                                       self.options.eventual_discount)
            terminated = terminated or moved.sink
            if not terminated:
                self._jump_eagerly()
        return self._finish(obs, reward, terminated, truncated, info, accepting, False)

    def _jump_eagerly(self) -> None:
        """With ``eager_epsilon``, take the first open ε-jump (an LDBA jumps only from its
        initial part, once, into a deterministic accepting part, so one suffices)."""
        run = self.run
        if self.options.eager_epsilon and run is not None and run.jump_targets():
            run.jump(0)

    def _jump(self, choice: int) -> tuple[dict, SupportsFloat, bool, bool, dict]:
        """Take ε-jump ``choice`` (or, where none is open, a no-op step) without moving the
        world."""
        if not self._was_reset:
            raise RuntimeError("call reset() before step()")
        run = self.run
        legal = run is not None and choice < len(run.jump_targets())
        if not legal and self.options.strict_epsilon:
            raise ValueError(f"ε-action {choice} is illegal here: the automaton has "
                             f"{0 if run is None else len(run.jump_targets())} open jump(s)")
        self._steps += 1
        reward, terminated = 0.0, False
        if legal:
            assert run is not None
            moved = run.jump(choice)
            reward = accepting_reward(False, moved.sink, run.visits)
            terminated = moved.sink
        info = {"task": self._task, "progressed": self._formula, "events": frozenset()}
        info["epsilon_illegal"] = not legal
        last = self._last_obs
        world_obs = last.copy() if isinstance(last, np.ndarray) else last  # new data each call
        return self._finish(world_obs, reward, terminated, False, info, False, legal)

    def _finish(self, obs: Any, reward: float, terminated: bool, truncated: bool, info: dict,
                accepting: bool, epsilon: bool) -> tuple[dict, SupportsFloat, bool, bool, dict]:
        """The time limit, the automaton's info and, at the end, the outcome."""
        truncated = truncated or bool(not terminated and timed_out(self._steps, self.max_steps))
        info.update(self._automaton_info(accepting, epsilon))
        if terminated or truncated:
            info.update(self._outcome())
        return (self._with_state(self._observe(obs)), reward, bool(terminated), bool(truncated),
                info)

    def _outcome(self) -> dict[str, bool]:
        """satisfied/falsified: by progression for co-safe tasks; an infinite task is falsified
        when lost and never "satisfied" by a finite episode."""
        if self.run is None:
            return outcome(self._formula)
        return {"satisfied": False, "falsified": self.run.lost}

    # --- actions ----------------------------------------------------------------------------
    def _epsilon_choice(self, action: Any) -> int | None:
        """Which ε-jump the action asks for, or None for a world action."""
        if self._epsilon_base >= 0:
            a = int(action) if isinstance(action, (int, np.integer)) else None
            if a is None:
                arr = np.asarray(action)
                if arr.shape != () or not np.issubdtype(arr.dtype, np.integer):
                    raise ValueError(f"action {action!r} is outside the action space "
                                     f"{self.action_space}")
                a = int(arr)
            if not 0 <= a < self.action_space.n:  # type: ignore[attr-defined]
                raise ValueError(f"action {action!r} is outside the action space "
                                 f"{self.action_space}")
            return a - self._epsilon_base if a >= self._epsilon_base else None
        arr = np.asarray(action, dtype=np.float64)
        if arr.shape == self.env.action_space.shape:  # a world action (a policy without ε)
            return None
        if arr.shape != self.action_space.shape:
            raise ValueError(f"action {action!r} is outside the action space {self.action_space}")
        return 0 if arr[-1] > 0 else None

    def _world_action(self, action: Any) -> Any:
        """The part of ``action`` the world takes."""
        if self._epsilon_base >= 0:
            return int(action)
        arr = np.asarray(action, dtype=self.env.action_space.dtype)
        return arr if arr.shape == self.env.action_space.shape else arr[:-1]

    def action_mask(self) -> np.ndarray:
        """Legal actions now (Discrete): every world action, and the ε-actions with a jump."""
        n = int(self.action_space.n)  # type: ignore[attr-defined]
        mask = np.ones(n, dtype=np.int8)
        open_jumps = 0 if self.run is None else len(self.run.jump_targets())
        mask[self._epsilon_base + open_jumps:] = 0
        return mask

    # --- what the agent sees ----------------------------------------------------------------
    def _automaton_info(self, accepting: bool, epsilon: bool) -> dict[str, Any]:
        """The automaton's part of ``info``."""
        run = self.run
        info: dict[str, Any] = {"accepting": accepting, "epsilon": epsilon,
                                "accepting_visits": 0 if run is None else run.visits,
                                "automaton_state": None if run is None else run.state,
                                "automaton_label": None if run is None else run.label_text,
                                "epsilon_jumps": 0 if run is None else len(run.jump_targets())}
        if self._epsilon_base >= 0:
            info["action_mask"] = self.action_mask()
        return info

    def _with_state(self, obs: dict) -> dict:
        """``obs`` with the automaton's label formula, where it is observed."""
        if self.options.observe_state:
            obs["automaton"] = self._formula if self.run is None else self.run.label.formula
        if self.options.observe_run:
            obs["automaton_task"] = self._task
            obs["automaton_state"] = np.int64(-1 if self.run is None else self.run.state)
        return obs
