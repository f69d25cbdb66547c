"""``predict``: an actor's actions for observations exactly as gymnasium returns them.

Stable-Baselines3's convention: ``predict(observation, state=None, episode_start=None,
deterministic=False) -> (action, state)``. One observation (from ``env.reset()`` or
``env.step()`` of a single env) gives one action; a batch (from a vector env) gives one action
per row. A task may be a ``Formula`` or its text. The recurrent state comes back as a numpy
array (batch first; None for a policy without memory) and goes in as one.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from ltlcore.formula import Formula
from ltlcore.parser import as_formula

from ..errors import UserError
from .policy import Actor

__all__ = ["ObservationGuard", "PolicyWarning", "as_batch", "predict"]


class PolicyWarning(UserWarning):
    """A policy is used where it was not trained to act (another LetterWorld map, ...)."""


@dataclass
class ObservationGuard:
    """Warns once when an ``"obs"`` entry is none of the observations a policy trained on."""

    known: frozenset[bytes]
    """Raw bytes (float32) of every env observation the policy can have seen."""
    message: str
    """The warning, saying what was trained on and what to expect elsewhere."""
    warned: bool = False

    def check(self, env_obs: np.ndarray) -> None:
        """Warn (once) if a row of the batch ``env_obs`` is not a known observation."""
        if self.warned:
            return
        rows = np.ascontiguousarray(env_obs, dtype=np.float32).reshape(len(env_obs), -1)
        if any(row.tobytes() not in self.known for row in rows):
            self.warned = True
            warnings.warn(self.message, PolicyWarning, stacklevel=4)


def _is_single_task(task: Any, space: gym.Space | None) -> bool:
    """Whether a ``"task"`` entry is one task (a formula, its text, one vector)."""
    if isinstance(task, (Formula, str)):
        return True
    if isinstance(space, gym.spaces.Box):
        return np.ndim(task) == len(space.shape)
    return False


def _formulas(tasks: Sequence[Any]) -> tuple[Formula, ...]:
    """Tasks as formulas (text parsed with ltlcore)."""
    return tuple(as_formula(t) for t in tasks)


def as_batch(obs: Any, space: gym.spaces.Dict) -> tuple[dict[str, Any], bool]:
    """``(batch, single)``: ``obs`` as a batch-first dict, and whether it was one observation."""
    if not isinstance(obs, Mapping):
        raise UserError(f"predict expects the env's Dict observation (keys {sorted(space.spaces)}),"
                        f" got {type(obs).__name__}")
    missing = sorted(set(space.spaces) - set(obs))
    if missing:
        raise UserError(f"observation lacks {missing} (it has {sorted(obs)}; the policy was "
                        f"trained on {sorted(space.spaces)})")
    env_space, task_space = space.spaces.get("obs"), space.spaces.get("task")
    if env_space is not None:
        x = np.asarray(obs["obs"], dtype=np.float32)
        want = tuple(env_space.shape or ())
        if x.shape == want:
            single = True
        elif x.shape[1:] == want:
            single = False
        else:
            raise UserError(f"observation 'obs' has shape {x.shape}; the policy takes {want} "
                            f"(one observation) or (N, *{want}) (a batch)")
    else:
        single = _is_single_task(obs["task"], task_space)
    out: dict[str, Any] = {}
    if env_space is not None:
        out["obs"] = x[None] if single else x
    if task_space is not None:
        task = obs["task"]
        if isinstance(task_space, gym.spaces.Box):
            vec = np.asarray(task, dtype=np.float32)
            out["task"] = vec[None] if single else vec
        else:
            out["task"] = _formulas([task] if single else list(task))
    return out, single


def _state_in(actor: Actor, state: Any, batch: int) -> torch.Tensor | None:
    """The recurrent state for ``batch`` rows (zeros when None is given)."""
    if state is None:
        return actor.initial_state(batch)
    tensor = torch.as_tensor(np.asarray(state), dtype=torch.float32)
    return tensor[None] if tensor.ndim == 1 else tensor


def _state_out(state: torch.Tensor | None, single: bool) -> np.ndarray | None:
    """The new recurrent state as numpy (one row for one observation)."""
    if state is None:
        return None
    out = state.detach().cpu().numpy()
    return out[0] if single else out


def predict(actor: Actor, observation_space: gym.spaces.Dict, observation: Any,
            state: Any = None, episode_start: Any = None, deterministic: bool = False,
            guard: ObservationGuard | None = None) -> tuple[Any, np.ndarray | None]:
    """``(action, state)`` for one observation or a batch, as ``env.step`` takes it."""
    batch, single = as_batch(observation, observation_space)
    if guard is not None and "obs" in batch:
        guard.check(batch["obs"])
    n = len(batch["obs"]) if "obs" in batch else len(batch["task"])
    mask = None if episode_start is None else np.asarray(episode_start, dtype=bool).reshape(n)
    with torch.no_grad():
        result = actor.act(batch, _state_in(actor, state, n), mask, deterministic=deterministic)
    actions = actor.clip_actions(result.actions)
    if single:
        action = actions[0]
        return (int(action) if np.ndim(action) == 0 else action), _state_out(result.state, True)
    return actions, _state_out(result.state, False)
