"""``ltlrl.load(ref)``: a trained policy ready to act on gymnasium observations.

``load("runs/x")`` or ``load("shipped:letterworld-avoidance-gnn")`` gives an :class:`Agent`:
``agent.predict(obs)`` takes what ``env.reset()``/``env.step()`` return (one observation or a
vector env's batch) and ``agent.make_env()`` builds the env the way the run trained on it. A
LetterWorld run trained on one map (``map_mode="fixed"``, the authors' protocol) warns once
when it is shown another map, where it was never trained to act.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from .agents.predict import ObservationGuard, predict
from .training.checkpoint import Run, load_run
from .training.config import TrainConfig

__all__ = ["Agent", "load"]


@dataclass
class Agent:
    """A loaded run's policy with Stable-Baselines3's ``predict``."""

    run: Run
    """The run: its config, the policy (``run.model``), directory and log."""
    observation_space: gym.spaces.Dict
    """The Taskable env's observation space the policy takes."""
    action_space: gym.Space
    """The env's action space."""
    guard: ObservationGuard | None = None
    """Warns when the observations are not of the map the run trained on (fixed-map runs)."""
    training_map: np.ndarray | None = None
    """The LetterWorld map of a fixed-map run (``pinned_map`` plays on it); None otherwise."""

    @property
    def config(self) -> TrainConfig:
        """The run's training config."""
        return self.run.config

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = False) -> tuple[Any, np.ndarray | None]:
        """``(action, state)`` for one observation or a batch (see ``ltlrl.agents.predict``)."""
        return predict(self.run.model, self.observation_space, observation, state,
                       episode_start, deterministic, self.guard)

    def make_env(self, **options: Any) -> gym.Env:
        """The single Taskable env as the run trained on it (its map, tasks and task
        observation); ``options`` override any of them (``render_mode="ansi"`` ...)."""
        from .envs import WORLDS
        config = self.config
        kwargs: dict[str, Any] = {"tasks": config.env_tasks,
                                  "task_observation": config.spec.task_observation,
                                  **config.env_kwargs, **options}
        if self.training_map is not None and not {"map_seed", "pinned_map", "map_mode"} & \
                set(options):
            kwargs.pop("map_seed", None)  # the map it drew is pinned instead
            kwargs["pinned_map"] = self.training_map
        return gym.make(WORLDS[config.env].env_id, **kwargs)


def _map_guard(run: Run, grid: np.ndarray, label: str) -> ObservationGuard:
    """The guard that knows every view of a LetterWorld map (one per agent square)."""
    from .envs.letterworld import all_views, onehot_squares
    model: Any = run.model  # an ActorCritic: it knows the env's propositions
    n_letters = len(model.propositions)
    size = grid.shape[0]
    views = all_views(onehot_squares(grid, n_letters), size).reshape(size * size, -1)
    message = (f"{label} was trained on a single LetterWorld map (map_mode 'fixed', the "
               "paper's protocol) and is now shown another map, on which it was never trained "
               "to act; expect far fewer tasks solved. Play it on its map with "
               "agent.make_env() (gym.make(..., pinned_map=agent.training_map)), or measure it "
               "on new maps with `ltlrl evaluate RUN --maps fresh`")
    return ObservationGuard(frozenset(v.astype(np.float32).tobytes() for v in views), message)


def load(ref: str | Path, device: str = "cpu") -> Agent:
    """The policy of a run directory or a shipped one (``shipped:<name>``), on ``device``."""
    from .evaluation import training_maps
    from .training.factories import resolve_device
    run = load_run(ref)
    model: Any = run.model  # load_run builds an ActorCritic
    model.to(resolve_device(device))
    maps = training_maps(run)
    grid = maps[0] if maps else None
    guard = _map_guard(run, grid, str(ref)) if grid is not None else None
    return Agent(run, model.observation_space, model.action_space, guard, grid)
