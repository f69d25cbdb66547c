"""Native batched (numpy) Taskable envs for LetterWorld and LTLBootcamp, and ``make_vec``.

They implement ``gymnasium.vector.VectorEnv`` with same-step autoreset and reproduce, sub-env by
sub-env, the trajectories of the single Taskable env seeded alike (sub-env ``i`` of a reset with
``seed=s`` behaves as ``gym.make(id).reset(seed=s + i)``). Progression is ``ltlcore.progress``
(memoized there); observations of all sub-envs are gathered with one numpy operation.
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv
from gymnasium.vector.utils import batch_space

from ltlcore.formula import TRUE, Formula
from ltlcore.parser import as_formula
from ltlcore.progression import progress
from ltlcore.simplifier import simplify

from ..errors import UserError
from .cosafety import CoSafetyCheck, warn_if_not_cosafe
from .letterworld import (
    EMPTY,
    LETTERS,
    MAP_MODES,
    MOVES,
    all_views,
    check_exclusions,
    check_world,
    draw_map,
    egocentric_batch,
    onehot_squares,
    pinned_grid,
    uniform_map,
)
from .myopic import myopic_vector
from .registry import WORLDS, find_world
from .reward import OUTCOME_KEYS, batch_outcome, timed_out
from .spaces import FormulaSpace
from .taskable import TASK_OBSERVATIONS, resolve_sampler

__all__ = ["BatchedTaskableEnv", "LetterWorldVectorEnv", "BootcampVectorEnv", "make_vec"]

_TABLE_LIMIT = 200_000


class BatchedTaskableEnv(VectorEnv):
    """Shared machinery: tasks, progression, rewards, time-outs and same-step autoreset."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}
    single_action_space: spaces.Discrete  # set by each world before this __init__ runs

    def __init__(
        self,
        num_envs: int,
        propositions: Sequence[str],
        tasks: Any,
        task_observation: str,
        max_steps: int | None,
        env_space: spaces.Space | None,
        seed: int | None,
        task_seed: int | None = None,
    ) -> None:
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise UserError(f"num_envs must be a positive integer, got {num_envs!r}")
        if task_observation not in TASK_OBSERVATIONS:
            raise UserError(
                f"unknown task_observation {task_observation!r}; allowed: {list(TASK_OBSERVATIONS)}"
            )
        if max_steps is not None and max_steps <= 0:
            raise UserError(f"max_steps must be positive or None, got {max_steps!r}")
        self.num_envs = int(num_envs)
        self.propositions = tuple(propositions)
        self.sampler = resolve_sampler(tasks, self.propositions)
        self._cosafety = CoSafetyCheck(self.sampler)
        extra = set(getattr(self.sampler, "propositions", ())) - set(self.propositions)
        if extra:
            raise UserError(
                f"the task sampler uses propositions {sorted(extra)} that the env cannot "
                f"produce; allowed: {list(self.propositions)}"
            )
        self.task_observation = task_observation
        self.max_steps = max_steps
        self.task_seed = task_seed
        # event index k < P: proposition k alone; k == P: nothing true
        self._event_sets = tuple(frozenset((p,)) for p in self.propositions) + (frozenset(),)
        # In front of ltlcore.progress (memoized itself): formula -> successors by event index.
        # A hit is a dict look-up and a list index, ~0.1 us against ~0.28 us for a progress()
        # call; with warm progression (bench/envs.py "make_vec x64, 200 fixed tasks") that made
        # stepping ~6% faster (median of 5 interleaved runs, 553k vs 521k steps/CPU-s). The
        # single-env wrapper gains nothing from such a table and calls progress() directly.
        # Cleared past _TABLE_LIMIT formulas, as the table keeps its formulas alive.
        self._table: dict[Formula, list[Formula | None]] = {}
        self._myopic: dict[Formula, np.ndarray] = {}
        entries: dict[str, spaces.Space] = {}
        if env_space is None and task_observation == "drop":
            raise UserError(
                "this env has no observation of its own, so task_observation='drop' would "
                "leave nothing to observe; allowed here: "
                f"{[m for m in TASK_OBSERVATIONS if m != 'drop']}"
            )
        if env_space is not None:
            entries["obs"] = env_space
        if task_observation in ("full", "none"):
            entries["task"] = FormulaSpace(self.propositions, sampler=self.sampler)
        elif task_observation == "partial":
            entries["task"] = spaces.Box(-1.0, 1.0, (len(self.propositions),), np.float32)
        self.single_observation_space = spaces.Dict(entries)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._pending_seed = seed
        n = self.num_envs
        self._rngs: list[np.random.Generator | None] = [None] * n
        self._task_rngs = [random.Random() for _ in range(n)]
        self._tasks: list[Formula] = [TRUE] * n
        self._formulas: list[Formula] = [TRUE] * n
        self._steps = np.zeros(n, dtype=np.int64)
        self._ready = False

    # --- hooks for the worlds ---------------------------------------------------------------
    def _reset_world(self, i: int, seeded: bool) -> None:
        raise NotImplementedError

    def _step_world(self, actions: np.ndarray) -> np.ndarray:
        """Advance every world; return the (N,) event indices."""
        raise NotImplementedError

    def _world_obs(self) -> np.ndarray | None:
        raise NotImplementedError

    def _rng(self, i: int) -> np.random.Generator:
        """Sub-env ``i``'s world generator (from entropy if never seeded)."""
        rng = self._rngs[i]
        if rng is None:
            rng = self._rngs[i] = seeding.np_random()[0]
        return rng

    # --- VectorEnv API ----------------------------------------------------------------------
    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict | None = None) -> tuple[dict, dict]:
        """Reset every sub-env; ``seed`` an int (sub-env i gets seed+i) or one per sub-env."""
        if seed is None and self._pending_seed is not None:
            seed = self._pending_seed
        self._pending_seed = None
        seeds = self._split_seeds(seed)
        options = dict(options or {})
        task = options.pop("task", None)
        if options:
            raise UserError(f"unknown reset options {sorted(options)}; allowed: ['task']")
        tasks = self._split_tasks(task)
        for i in range(self.num_envs):
            self._reset_one(i, seeds[i], tasks[i])
        self._ready = True
        return self._observe(), self._reset_infos()

    def _split_seeds(self, seed: Any) -> list[int | None]:
        """One seed (or None) per sub-env."""
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"got {len(seeds)} seeds for {self.num_envs} sub-envs")
        return seeds

    def _split_tasks(self, task: Any) -> Sequence[Formula | None]:
        """``options["task"]``: one task for all sub-envs, or a sequence of one per sub-env."""
        if task is None:
            return [None] * self.num_envs
        if isinstance(task, (Formula, str)):
            task = [task] * self.num_envs
        tasks = [as_formula(t) for t in task]
        if len(tasks) != self.num_envs:
            raise ValueError(f"got {len(tasks)} tasks for {self.num_envs} sub-envs")
        allowed = frozenset(self.propositions)
        for f in tasks:
            if not f.atoms <= allowed:
                raise UserError(
                    f"task {f} uses propositions {sorted(f.atoms - allowed)} that the env "
                    f"cannot produce; allowed: {list(self.propositions)}"
                )
        return tasks

    def _reset_one(self, i: int, seed: int | None, task: Formula | None = None) -> None:
        """Reset sub-env ``i`` exactly as the single Taskable env resets."""
        if seed is not None:
            self._rngs[i] = seeding.np_random(seed)[0]
            self._task_rngs[i] = random.Random(seed if self.task_seed is None else self.task_seed)
        self._reset_world(i, seed is not None)
        if task is None:
            f = self.sampler.sample(self._task_rngs[i])
            self._cosafety.drawn(f)
        else:
            f = task
            warn_if_not_cosafe(f)
        self._tasks[i], self._formulas[i] = f, simplify(f)  # as TaskableEnv.reset
        self._steps[i] = 0

    def step(self, actions: Any) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, dict]:
        """Step all sub-envs; ended ones reset within the step (``final_obs``/``final_info``)."""
        if not self._ready:
            raise RuntimeError("call reset() before step()")
        events = self._step_world(self._check_actions(actions)).tolist()
        event_sets = self._event_sets
        formulas = self._formulas = self._progress_all(events)
        rewards, satisfied, falsified = batch_outcome(formulas)
        terminated = satisfied | falsified
        self._steps += 1
        truncated = np.logical_and(timed_out(self._steps, self.max_steps), ~terminated)
        done = terminated | truncated
        step_events = tuple(map(event_sets.__getitem__, events))
        infos: dict[str, Any] = {"task": tuple(self._tasks), "progressed": tuple(formulas),
                                 "events": step_events}
        for key, values in zip(OUTCOME_KEYS, (satisfied, falsified)):
            infos[key], infos[f"_{key}"] = values, done
        if done.any():
            self._finish(infos, done, step_events)
            # as in SyncVectorEnv, an ended sub-env's infos are those of its reset
            infos["task"], infos["progressed"] = tuple(self._tasks), tuple(self._formulas)
            infos["events"] = tuple(
                frozenset() if d else e for d, e in zip(done.tolist(), step_events)
            )
        return self._observe(), rewards, terminated, truncated, infos

    def _progress_all(self, events: list[int]) -> list[Formula]:
        """Every sub-env's formula progressed by its event (an index into ``_event_sets``)."""
        table, event_sets, width = self._table, self._event_sets, len(self._event_sets)
        if len(table) > _TABLE_LIMIT:
            table.clear()
        get = table.get
        out = []
        for f, k in zip(self._formulas, events):
            row = get(f)
            if row is None:
                row = table[f] = [None] * width
            nxt = row[k]
            if nxt is None:
                nxt = row[k] = progress(f, event_sets[k])
            out.append(nxt)
        return out

    def _finish(self, infos: dict, done: np.ndarray, step_events: tuple) -> None:
        """Set ended sub-envs' ``final_obs``/``final_info`` (as SyncVectorEnv), then reset them."""
        ended = np.flatnonzero(done).tolist()
        last = self._observe()
        final_obs = np.full(self.num_envs, None, dtype=object)
        for i in ended:
            final_obs[i] = {key: value[i] for key, value in last.items()}
        final_info: dict[str, Any] = {}
        for key, values in (
            ("task", self._tasks),
            ("progressed", self._formulas),
            ("events", step_events),
        ):
            column = np.full(self.num_envs, None, dtype=object)
            for i in ended:
                column[i] = values[i]
            final_info[key], final_info[f"_{key}"] = column, done
        for key in OUTCOME_KEYS:
            final_info[key], final_info[f"_{key}"] = infos[key] & done, done
        infos["final_obs"], infos["_final_obs"] = final_obs, done
        infos["final_info"], infos["_final_info"] = final_info, done
        for i in ended:
            self._reset_one(i, None)

    def _check_actions(self, actions: Any) -> np.ndarray:
        """The actions as an (N,) int array; a clear error for anything outside the action space."""
        acts = np.asarray(actions)
        n_actions = self.single_action_space.n
        if acts.shape != (self.num_envs,) or not np.issubdtype(acts.dtype, np.integer):
            raise ValueError(f"actions must be {self.num_envs} integers in 0..{n_actions - 1} "
                             f"(action space {self.action_space}), got {actions!r}")
        if acts.min() < 0 or acts.max() >= n_actions:
            bad = acts[(acts < 0) | (acts >= n_actions)]
            raise ValueError(
                f"action(s) {bad.tolist()} outside the action space Discrete({n_actions}) "
                f"of each sub-env (allowed 0..{n_actions - 1})"
            )
        return acts.astype(np.int64, copy=False)

    def _reset_infos(self) -> dict:
        """The infos of a reset: tasks, progressed formulas (the same), no events, nothing ended."""
        none = np.zeros(self.num_envs, dtype=bool)
        infos: dict[str, Any] = {"task": tuple(self._tasks), "progressed": tuple(self._formulas),
                                 "events": (frozenset(),) * self.num_envs}
        for key in OUTCOME_KEYS:
            infos[key], infos[f"_{key}"] = none, none
        return infos

    def _observe(self) -> dict:
        """The batched Dict observation."""
        out: dict[str, Any] = {}
        world = self._world_obs()
        if world is not None:
            out["obs"] = world
        mode = self.task_observation
        if mode == "full":
            out["task"] = tuple(self._formulas)
        elif mode == "none":
            out["task"] = tuple(self._tasks)
        elif mode == "partial":
            rows = []
            for f in self._formulas:
                vec = self._myopic.get(f)
                if vec is None:
                    vec = self._myopic[f] = np.array(
                        myopic_vector(f, self.propositions), dtype=np.float32
                    )
                rows.append(vec)
            out["task"] = np.stack(rows)
        return out


def _no_automaton(world: str, automaton: Any) -> None:
    """The native batches know only the co-safe rule: a clear error when asked for more."""
    if automaton:
        raise UserError(f"the batched {world} has no automaton-tracked mode; "
                        "ltlrl.envs.make_vec(..., automaton=...) batches single envs instead")


class LetterWorldVectorEnv(BatchedTaskableEnv):
    """N LetterWorlds stepped together with numpy (see ``ltlrl.envs.letterworld.LetterWorld``).

    In ``fixed`` mode all sub-envs share one map, as in the authors' runs: the map a single env
    would draw at ``reset(seed=s)`` for the seed ``s`` of sub-env 0 (or ``map_seed``'s map).
    """

    def __init__(self, num_envs: int, tasks: Any = "avoidance", task_observation: str = "full",
                 timeout: int | None = 76, size: int = 7, letters: Sequence[str] | str = LETTERS,
                 copies: int = 2, map_mode: str = "fixed", map_seed: int | None = None,
                 seed: int | None = None, render_mode: str | None = None,
                 exclude_maps: Sequence[np.ndarray] | None = None, task_seed: int | None = None,
                 pinned_map: np.ndarray | None = None, automaton: Any = False) -> None:
        _no_automaton("LetterWorld", automaton)
        if map_mode not in MAP_MODES:
            raise UserError(f"unknown map_mode {map_mode!r}; allowed: {list(MAP_MODES)}")
        if render_mode is not None:
            raise UserError(
                f"the batched LetterWorld does not render (render_mode={render_mode!r}); "
                "use gym.make('ltlrl/LetterWorld-v0', render_mode=...)"
            )
        self.size, letters, self.copies = check_world(size, letters, copies)
        self.map_mode, self.map_seed = map_mode, map_seed
        self.exclude_maps = check_exclusions(map_mode, exclude_maps, self.size)
        pinned = pinned_grid(map_seed, pinned_map, self.size, len(letters), self.copies)
        self._pinned = pinned is not None
        self.single_action_space = spaces.Discrete(4)
        n_ch = len(letters) + 1
        env_space = spaces.Box(0.0, 1.0, (self.size, self.size, n_ch), np.float32)
        super().__init__(
            num_envs, letters, tasks, task_observation, timeout, env_space, seed, task_seed
        )
        cells = self.size * self.size
        self._maps = np.full((self.num_envs, cells), EMPTY, dtype=np.int64)
        self._onehot = np.zeros((self.num_envs, cells, n_ch), dtype=np.float32)
        # Maps that stay (fixed mode) get all their views precomputed, ~3x faster to gather per
        # step (8 MB for 64 sub-envs); fresh maps per episode are gathered from the one-hot rows.
        self._views = (
            np.zeros((self.num_envs, cells, self.size, self.size, n_ch), dtype=np.float32)
            if map_mode == "fixed" or self._pinned
            else None
        )
        self._has_map = np.zeros(self.num_envs, dtype=bool)
        self._pos = np.zeros(self.num_envs, dtype=np.int64)
        self._moves = MOVES
        self._rows = np.arange(self.num_envs)
        if pinned is not None:
            for i in range(self.num_envs):
                self._install(i, pinned)

    def _install(self, i: int, grid: np.ndarray) -> None:
        """Give sub-env ``i`` a map."""
        self._maps[i] = grid.reshape(-1)
        self._onehot[i] = onehot_squares(grid, len(self.propositions))
        if self._views is not None:
            self._views[i] = all_views(self._onehot[i], self.size)
        self._has_map[i] = True

    def _reset_world(self, i: int, seeded: bool) -> None:
        if not self._pinned:
            if self.map_mode != "fixed":
                self._install(i, draw_map(self._rng(i), self.size, len(self.propositions),
                                          self.copies, self.exclude_maps))
            elif i == 0 and (seeded or not self._has_map[0]):
                grid = uniform_map(self._rng(0), self.size, len(self.propositions), self.copies)
                for k in range(self.num_envs):
                    self._install(k, grid)
        self._pos[i] = 0

    def _step_world(self, actions: np.ndarray) -> np.ndarray:
        size = self.size
        r, c = np.divmod(self._pos, size)
        d = self._moves[actions]
        self._pos = ((r + d[:, 0]) % size) * size + (c + d[:, 1]) % size
        ev = self._maps[self._rows, self._pos]
        return np.where(ev < 0, len(self.propositions), ev)

    def _world_obs(self) -> np.ndarray:
        if self._views is not None:
            return self._views[self._rows, self._pos]
        return egocentric_batch(self._onehot, self._pos, self.size)

    def maps(self) -> np.ndarray:
        """The sub-envs' current maps, ``(N, size, size)`` (letter index or -1)."""
        return self._maps.reshape(self.num_envs, self.size, self.size).copy()


class BootcampVectorEnv(BatchedTaskableEnv):
    """N LTLBootcamps: action i makes proposition i true; no env observation."""

    def __init__(self, num_envs: int, tasks: Any = "avoidance", task_observation: str = "full",
                 timeout: int | None = 76, propositions: Sequence[str] | str = LETTERS,
                 seed: int | None = None, render_mode: str | None = None,
                 task_seed: int | None = None, automaton: Any = False) -> None:
        _no_automaton("LTLBootcamp", automaton)
        if render_mode is not None:
            raise UserError(
                f"the batched LTLBootcamp does not render (render_mode={render_mode!r})"
            )
        props = tuple(propositions)
        self.single_action_space = spaces.Discrete(len(props))
        super().__init__(num_envs, props, tasks, task_observation, timeout, None, seed, task_seed)

    def _reset_world(self, i: int, seeded: bool) -> None:
        if seeded:
            self._rng(i)

    def _step_world(self, actions: np.ndarray) -> np.ndarray:
        return actions

    def _world_obs(self) -> None:
        return None


class TaskSyncVectorEnv(SyncVectorEnv):
    """``SyncVectorEnv`` (same-step autoreset) that seeds its first reset and lifts
    ``satisfied``/``falsified`` of ended episodes to top-level (N,) arrays, as the native envs
    do."""

    def __init__(self, env_fns: Iterable, seed: int | None = None) -> None:
        super().__init__(list(env_fns), autoreset_mode=AutoresetMode.SAME_STEP)
        self._pending_seed = seed

    def reset(self, *, seed: Any = None, options: dict | None = None):
        if seed is None and self._pending_seed is not None:
            seed = self._pending_seed
        self._pending_seed = None
        return super().reset(seed=seed, options=options)

    def step(self, actions: Any):
        obs, rewards, terminated, truncated, infos = super().step(actions)
        done = np.asarray(terminated) | np.asarray(truncated)
        final = infos.get("final_info", {})
        for key in OUTCOME_KEYS:
            values = np.zeros(self.num_envs, dtype=bool)
            if key in final:
                values[:] = np.asarray(final[key], dtype=bool) & done
            infos[key], infos[f"_{key}"] = values, done.copy()
        return obs, rewards, terminated, truncated, infos


def make_vec(env_id: str, num_envs: int, seed: int | None = None, native: bool = True,
             **kwargs: Any) -> VectorEnv:
    """A batched Taskable env: the world's native numpy one (``gym.make_vec``) where it has
    one and ``native``, else a ``TaskSyncVectorEnv`` of single envs (always for the
    automaton-tracked env, ``automaton=...``).

    ``env_id`` is a registered id or a short name of ``WORLDS``; ``seed`` seeds the first reset
    (sub-env ``i`` gets ``seed + i``, as gymnasium's vector envs do).
    """
    world = find_world(env_id)
    env_id = world.env_id if world is not None else env_id
    if env_id not in gym.registry or not env_id.startswith("ltlrl/"):
        raise UserError(f"unknown env id {env_id!r}; allowed: {sorted(WORLDS)} or "
                        f"{sorted(w.env_id for w in WORLDS.values())}")
    if kwargs.get("automaton"):  # the native batches know only the co-safe rule
        native = False
    if native and world is not None and world.vector_class is not None:
        return gym.make_vec(env_id, num_envs, seed=seed, **kwargs)
    if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise UserError(f"num_envs must be a positive integer, got {num_envs!r}")
    if (world is WORLDS["letterworld"] and kwargs.get("map_mode", "fixed") == "fixed"
            and kwargs.get("map_seed") is None and kwargs.get("pinned_map") is None
            and seed is not None):
        kwargs = {**kwargs, "map_seed": seed}  # one map per run, as the native env shares it
    gym.make(env_id, **kwargs).close()  # fail early, with the env's own message, on bad options
    return TaskSyncVectorEnv([_Maker(env_id, kwargs) for _ in range(num_envs)], seed=seed)


class _Maker:
    """A picklable ``gym.make(env_id, **kwargs)`` thunk."""

    def __init__(self, env_id: str, kwargs: dict) -> None:
        self.env_id, self.kwargs = env_id, kwargs

    def __call__(self) -> gym.Env:
        return gym.make(self.env_id, **self.kwargs)
