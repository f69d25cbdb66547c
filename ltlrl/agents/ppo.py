"""Proximal Policy Optimization pieces: GAE, the clipped losses and the minibatch/epoch update.

The update follows torch-ac's PPO (the implementation the paper used): clipped surrogate,
clipped value loss, entropy bonus, Adam, global gradient-norm clipping, and for recurrent
models truncated back-propagation through ``recurrence`` consecutive steps of one env.

The model is used through one call, ``model.evaluate_actions(obs, actions, state, episode_start)``
returning ``(log_probs, entropy, values, new_state)`` (see :func:`evaluate`), so this module
knows nothing about formulas or environments. ``ppo_update`` reads its knobs from a
:class:`PPOConfig`, owned here (the algorithm's hyperparameters) and composed by the training
config (``TrainConfig.ppo``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn


@dataclass
class PPOConfig:
    """PPO hyperparameters (names follow the paper's tables)."""

    steps_per_update: int = 2048
    """Env steps per update, all envs together."""
    epochs: int = 4
    """Passes over each rollout."""
    minibatch_size: int = 256
    """Steps per gradient step."""
    discount: float = 0.94
    """Discount factor gamma."""
    lr: float = 3e-4
    """Adam learning rate."""
    gae_lambda: float = 0.95
    """GAE's lambda."""
    entropy_coef: float = 0.01
    """Weight of the entropy bonus."""
    value_coef: float = 0.5
    """Weight of the value loss."""
    max_grad_norm: float = 0.5
    """Gradients are clipped to this global norm."""
    clip: float = 0.2
    """PPO's clip range epsilon."""
    adam_eps: float = 1e-8
    """Adam's epsilon."""
    clip_value: bool = True
    """Clip the value loss with the same epsilon (torch-ac does)."""
    normalize_advantages: bool = False
    """Normalise advantages per minibatch (torch-ac does not)."""
    recurrence: int = 1
    """BPTT length in steps: 4 for the recurrent baselines."""
    truncation_bootstrap: bool = False
    """Bootstrap time-outs from the value; False treats them as terminal (value 0), as torch-ac."""


# --------------------------------------------------------------------------- advantages


def compute_gae(
    rewards: np.ndarray,
    values: np.ndarray,
    terminated: np.ndarray,
    truncated: np.ndarray,
    last_values: np.ndarray,
    final_values: np.ndarray | None,
    gamma: float,
    lam: float,
    truncation_bootstrap: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """GAE(λ) advantages and returns for a (T, N) rollout collected with same-step autoreset.

    ``values[t]`` is V(s_t); ``last_values`` is V of the observation after the last step.
    Where an episode ends at step t the next observation is already the next episode's, so
    the chain is cut there: a termination bootstraps 0, a truncation (time-out) bootstraps
    ``final_values[t]`` = V(final observation) unless ``truncation_bootstrap`` is False
    (then a time-out counts as terminal, as in the paper's code).
    """
    rewards = np.asarray(rewards, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    steps = rewards.shape[0]
    terminated = np.asarray(terminated, dtype=bool)
    truncated = np.asarray(truncated, dtype=bool) & ~terminated
    if truncation_bootstrap and truncated.any() and final_values is None:
        raise ValueError("final_values are required to bootstrap truncated episodes")
    advantages = np.zeros_like(rewards)
    next_adv = np.zeros(rewards.shape[1:], dtype=np.float64)
    for t in reversed(range(steps)):
        next_value = np.asarray(last_values, dtype=np.float64) if t == steps - 1 else values[t + 1]
        ended = terminated[t] | truncated[t]
        bootstrap = np.where(ended, 0.0, next_value)
        if truncation_bootstrap and final_values is not None:
            bootstrap = np.where(
                truncated[t], np.asarray(final_values[t], dtype=np.float64), bootstrap
            )
        delta = rewards[t] + gamma * bootstrap - values[t]
        next_adv = delta + gamma * lam * np.where(ended, 0.0, next_adv)
        advantages[t] = next_adv
    return advantages.astype(np.float32), (advantages + values).astype(np.float32)


# --------------------------------------------------------------------------- losses


def clipped_surrogate(log_probs: torch.Tensor, old_log_probs: torch.Tensor,
                      advantages: torch.Tensor, clip: float) -> torch.Tensor:
    """PPO's clipped policy loss: -mean(min(ρA, clip(ρ, 1-ε, 1+ε)A))."""
    ratio = torch.exp(log_probs - old_log_probs)
    unclipped = ratio * advantages
    clipped = torch.clamp(ratio, 1.0 - clip, 1.0 + clip) * advantages
    return -torch.min(unclipped, clipped).mean()


def value_loss(values: torch.Tensor, old_values: torch.Tensor, returns: torch.Tensor,
               clip: float | None) -> torch.Tensor:
    """Squared-error value loss, clipped around the rollout values as in torch-ac when ``clip``."""
    loss = (values - returns).pow(2)
    if clip is not None:
        clipped = old_values + torch.clamp(values - old_values, -clip, clip)
        loss = torch.max(loss, (clipped - returns).pow(2))
    return loss.mean()


def ppo_loss(log_probs: torch.Tensor, entropy: torch.Tensor, values: torch.Tensor,
             batch: Minibatch, cfg: PPOConfig) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """Total loss = policy − entropy_coef·entropy + value_coef·value, plus its parts."""
    adv = batch.advantages
    if cfg.normalize_advantages and adv.numel() > 1:
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    policy = clipped_surrogate(log_probs, batch.log_probs, adv, cfg.clip)
    value = value_loss(values, batch.values, batch.returns, cfg.clip if cfg.clip_value else None)
    ent = entropy.mean()
    total = policy - cfg.entropy_coef * ent + cfg.value_coef * value
    return total, {"policy_loss": policy, "value_loss": value, "entropy": ent}


# --------------------------------------------------------------------------- rollout data


@dataclass
class Rollout:
    """One rollout, flattened step-major: sample ``t * num_envs + n`` is env n at step t."""

    obs: dict[str, Any]            # key -> np.ndarray (T*N, ...) or list of T*N objects
    actions: torch.Tensor          # (T*N, ...)
    log_probs: torch.Tensor        # (T*N,)
    values: torch.Tensor           # (T*N,)
    advantages: torch.Tensor       # (T*N,)
    returns: torch.Tensor          # (T*N,)
    episode_start: torch.Tensor    # (T*N,) bool: the step began a new episode (reset the memory)
    states: Any                    # recurrent state before each step, batch-first, or None
    num_envs: int
    num_steps: int


@dataclass
class Minibatch:
    """Rows of a :class:`Rollout` selected by index."""

    obs: dict[str, Any]
    actions: torch.Tensor
    log_probs: torch.Tensor
    values: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor
    episode_start: torch.Tensor


def select_obs(obs: dict[str, Any], idx: np.ndarray) -> dict[str, Any]:
    """Rows ``idx`` of a flattened observation dict (arrays indexed, object lists gathered)."""
    out: dict[str, Any] = {}
    for key, value in obs.items():
        if isinstance(value, np.ndarray):
            out[key] = value[idx]
        else:
            out[key] = tuple(value[i] for i in idx)
    return out


def select_state(state: Any, idx: np.ndarray | torch.Tensor) -> Any:
    """Rows ``idx`` of a batch-first recurrent state (a tensor or a tuple of tensors)."""
    if state is None:
        return None
    if isinstance(state, torch.Tensor):
        return state[idx]
    return type(state)(select_state(s, idx) for s in state)


def minibatch(rollout: Rollout, idx: np.ndarray) -> Minibatch:
    """The minibatch of rollout rows ``idx``."""
    t_idx = torch.as_tensor(idx, dtype=torch.long, device=rollout.log_probs.device)
    return Minibatch(
        obs=select_obs(rollout.obs, idx),
        actions=rollout.actions[t_idx],
        log_probs=rollout.log_probs[t_idx],
        values=rollout.values[t_idx],
        advantages=rollout.advantages[t_idx],
        returns=rollout.returns[t_idx],
        episode_start=rollout.episode_start[torch.as_tensor(idx, dtype=torch.long)],
    )


def sequence_starts(num_steps: int, num_envs: int, recurrence: int) -> np.ndarray:
    """Flat indices where the length-``recurrence`` sequences of each env begin."""
    if num_steps % recurrence:
        raise ValueError(
            f"steps per env ({num_steps}) must be a multiple of recurrence ({recurrence})"
        )
    starts_t = np.arange(0, num_steps, recurrence)
    return (starts_t[:, None] * num_envs + np.arange(num_envs)[None, :]).reshape(-1)


# --------------------------------------------------------------------------- update


EvaluateFn = Callable[[dict, torch.Tensor, Any, torch.Tensor], tuple]


def ppo_update(
    evaluate: EvaluateFn,
    parameters: Sequence[nn.Parameter],
    optimizer: torch.optim.Optimizer,
    rollout: Rollout,
    cfg: PPOConfig,
    rng: np.random.Generator,
) -> dict[str, float]:
    """Run ``cfg.epochs`` epochs of minibatch PPO on ``rollout``; return the mean loss parts.

    ``evaluate(obs, actions, state, episode_start) -> (log_probs, entropy, values, new_state)``.
    Recurrent models (``cfg.recurrence > 1``) are unrolled over ``recurrence`` consecutive
    steps from the state stored at the sequence start (truncated BPTT, as in torch-ac).
    """
    rec = max(1, cfg.recurrence)
    starts = sequence_starts(rollout.num_steps, rollout.num_envs, rec)
    per_batch = max(1, cfg.minibatch_size // rec)
    params = [p for p in parameters if p.requires_grad]
    sums: dict[str, float] = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0,
                              "grad_norm": 0.0, "approx_kl": 0.0, "clip_fraction": 0.0}
    count = 0
    for _ in range(cfg.epochs):
        order = starts[rng.permutation(len(starts))]
        for lo in range(0, len(order), per_batch):
            idx = order[lo:lo + per_batch]
            loss, parts = _sequence_loss(evaluate, rollout, idx, rec, cfg)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            grad_norm = nn.utils.clip_grad_norm_(params, cfg.max_grad_norm, foreach=True)
            optimizer.step()
            for key, value in parts.items():
                sums[key] += float(value)
            sums["grad_norm"] += float(grad_norm)
            count += 1
    return {key: value / max(count, 1) for key, value in sums.items()}


def _sequence_loss(evaluate: EvaluateFn, rollout: Rollout, starts: np.ndarray, rec: int,
                   cfg: PPOConfig) -> tuple[torch.Tensor, dict[str, float]]:
    """Loss averaged over the ``rec`` steps of the sequences beginning at ``starts``."""
    state = select_state(rollout.states, starts)
    total = torch.zeros((), device=rollout.log_probs.device)
    parts = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0, "approx_kl": 0.0,
             "clip_fraction": 0.0}
    for i in range(rec):
        batch = minibatch(rollout, starts + i * rollout.num_envs)
        log_probs, entropy, values, state = evaluate(batch.obs, batch.actions, state,
                                                     batch.episode_start)
        loss, pieces = ppo_loss(log_probs, entropy, values, batch, cfg)
        total = total + loss
        with torch.no_grad():
            log_ratio = log_probs - batch.log_probs
            parts["approx_kl"] += float(((log_ratio.exp() - 1) - log_ratio).mean())
            parts["clip_fraction"] += float(((log_ratio.exp() - 1).abs() > cfg.clip).float().mean())
        for key, value in pieces.items():
            parts[key] += float(value.detach())
    return total / rec, {key: value / rec for key, value in parts.items()}
