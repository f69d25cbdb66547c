"""What a policy must implement for the trainer and the evaluation: two ``typing.Protocol``\\ s.

``Actor`` is what playing an episode needs (evaluation, the random baseline); ``Policy`` adds
what PPO needs to learn. ``ltlrl.agents.model.ActorCritic`` is the one ``Policy`` here; any
class with these methods can be trained or evaluated, without inheriting from anything.
All methods take batch-first data; ``state`` is None for a policy without memory.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any, NamedTuple, Protocol

import numpy as np
import torch

__all__ = ["ActResult", "EvalResult", "Actor", "Policy"]


class ActResult(NamedTuple):
    """Output of ``Actor.act`` (numpy, batch first)."""

    actions: np.ndarray  # as sampled, unclipped for Box spaces (see ``clip_actions``)
    log_probs: np.ndarray
    values: np.ndarray
    state: torch.Tensor | None


class EvalResult(NamedTuple):
    """Output of ``Policy.evaluate_actions`` (tensors with gradients)."""

    log_probs: torch.Tensor
    entropy: torch.Tensor
    values: torch.Tensor
    state: torch.Tensor | None


class Actor(Protocol):
    """Chooses actions for a batch of observations, carrying a recurrent state."""

    def initial_state(self, batch: int) -> torch.Tensor | None:
        """The state before the first step of ``batch`` episodes (None without memory)."""
        ...

    def act(self, obs: Mapping[str, Any], state: torch.Tensor | None = None,
            done_mask: Any = None, deterministic: bool = False) -> ActResult:
        """Actions for a batch, without gradients; ``done_mask[i]``: ``obs[i]`` starts an
        episode, so row i's state restarts from zero."""
        ...

    def clip_actions(self, actions: np.ndarray) -> np.ndarray:
        """Sampled actions made valid for the env (clipped into a Box; else as they are)."""
        ...


class Policy(Actor, Protocol):
    """An ``Actor`` that PPO can train."""

    def evaluate_actions(self, obs: Mapping[str, Any], actions: Any,
                         state: torch.Tensor | None = None,
                         done_mask: Any = None) -> EvalResult:
        """Log-probs, entropies and values of given actions, with gradients."""
        ...

    def start_update(self, obs: Mapping[str, Any]) -> None:
        """Called with the rollout's observations before the PPO epochs over them."""
        ...

    def clear_cache(self) -> None:
        """Forget anything computed from the weights (called after each update)."""
        ...

    def parameters(self) -> Iterator[torch.nn.Parameter]:
        """The trainable weights (``torch.nn.Module.parameters``)."""
        ...
