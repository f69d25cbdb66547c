"""Collecting a rollout: step the vector env with the policy, track episodes, fill in GAE.

``Live`` is what carries over between updates (the env, its current observation and the
policy's state, the episodes in flight); ``collect_rollout`` turns ``steps`` steps of it into
the ``Rollout`` that ``ppo_update`` trains on, and ``summarize_episodes`` gives the log row of
the episodes that ended meanwhile.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from ..agents.policy import ActResult, Policy
from ..agents.ppo import PPOConfig, Rollout, compute_gae, select_obs, select_state

__all__ = ["Live", "fresh_live", "new_stats", "collect_rollout", "final_obs_rows",
           "evaluate_fn", "summarize_episodes"]

@dataclass
class Live:
    """What carries over between updates: the env, current obs/state, episodes in flight."""

    envs: Any
    obs: Any
    state: Any
    episode_start: np.ndarray
    ep_return: np.ndarray
    ep_disc: np.ndarray
    ep_len: np.ndarray


def fresh_live(envs, model, num_envs: int, seed: int) -> Live:
    """Reset ``envs`` with ``seed``; zero the episode counters."""
    obs, _ = envs.reset(seed=seed)
    return Live(envs, obs, model.initial_state(num_envs), np.ones(num_envs, dtype=bool),
                np.zeros(num_envs), np.zeros(num_envs), np.zeros(num_envs, dtype=np.int64))


def new_stats() -> dict[str, list]:
    """Empty per-update episode statistics (returns, discounted returns, lengths, satisfied)."""
    return {"return": [], "disc": [], "len": [], "sat": []}


def _np(x) -> np.ndarray:
    """A numpy copy of a tensor or array."""
    return x.detach().cpu().numpy() if isinstance(x, torch.Tensor) else np.asarray(x)


def final_obs_rows(infos: dict, rows: np.ndarray) -> Any:
    """The final observations of envs ``rows`` from same-step-autoreset ``infos``, batched."""
    final = infos["final_obs"]
    if isinstance(final, dict):                       # already batched: key -> (N, ...)
        return select_obs(final, rows)
    items = [final[i] for i in rows]                  # per-env entries (gymnasium Sync/Async)
    if isinstance(items[0], dict):
        out = {}
        for key in items[0]:
            values = [item[key] for item in items]
            out[key] = np.stack(values) if isinstance(values[0], np.ndarray) else tuple(values)
        return out
    return np.stack(items)


def _final_values(model, infos: dict, rows: np.ndarray, new_state) -> np.ndarray:
    """V(final observation) for the envs in ``rows`` (those that timed out this step)."""
    obs = final_obs_rows(infos, rows)
    state = select_state(new_state, torch.as_tensor(rows)) if new_state is not None else None
    with torch.no_grad():
        values = model.act(obs, state, np.zeros(len(rows), dtype=bool), deterministic=True).values
    return _np(values).astype(np.float64)


def _satisfied(infos: dict, i: int) -> float:
    """Whether env i's finished episode satisfied its task (NaN when the env does not say)."""
    sat = infos.get("satisfied")
    if sat is not None:
        return float(bool(np.asarray(sat)[i]))
    final = infos.get("final_info")
    if isinstance(final, dict) and "satisfied" in final:
        return float(bool(np.asarray(final["satisfied"])[i]))
    if final is not None and not isinstance(final, dict) and final[i] is not None:
        return float(bool(final[i].get("satisfied", math.nan)))
    return math.nan


def collect_rollout(model: Policy, live: Live, steps: int, cfg: PPOConfig,
                    stats: dict[str, list]) -> Rollout:
    """Step all envs ``steps`` times with ``model`` and return the rollout with GAE filled in."""
    n = live.episode_start.shape[0]
    obs_steps, actions, log_probs, values, starts, states = [], [], [], [], [], []
    rewards = np.zeros((steps, n)); terminated = np.zeros((steps, n), dtype=bool)
    truncated = np.zeros((steps, n), dtype=bool); final_values = np.zeros((steps, n))
    for t in range(steps):
        states.append(live.state)
        starts.append(live.episode_start)
        with torch.no_grad():
            res = model.act(live.obs, live.state, live.episode_start)
        new_state = res.state
        obs_steps.append(_copy_obs(live.obs))
        actions.append(_np(res.actions)); log_probs.append(_np(res.log_probs))
        values.append(_np(res.values))
        obs, reward, term, trunc, infos = live.envs.step(_env_actions(model, res))
        reward = np.asarray(reward, dtype=np.float64)
        term = np.asarray(term, dtype=bool); trunc = np.asarray(trunc, dtype=bool) & ~term
        rewards[t], terminated[t], truncated[t] = reward, term, trunc
        if cfg.truncation_bootstrap and trunc.any():
            final_values[t, trunc] = _final_values(model, infos, np.flatnonzero(trunc), new_state)
        _track(live, reward, term | trunc, cfg.discount, infos, stats)
        live.obs, live.state, live.episode_start = obs, new_state, term | trunc
    with torch.no_grad():
        last = model.act(live.obs, live.state, live.episode_start, deterministic=True).values
    values_arr = np.stack(values).astype(np.float64)
    adv, ret = compute_gae(rewards, values_arr, terminated, truncated, _np(last), final_values,
                           cfg.discount, cfg.gae_lambda, cfg.truncation_bootstrap)
    dev = _device_of(model)
    return Rollout(
        obs=_flatten_obs(obs_steps),
        actions=torch.as_tensor(np.concatenate(actions), device=dev),
        log_probs=torch.as_tensor(np.concatenate(log_probs), dtype=torch.float32, device=dev),
        values=torch.as_tensor(values_arr.reshape(-1), dtype=torch.float32, device=dev),
        advantages=torch.as_tensor(adv.reshape(-1), device=dev),
        returns=torch.as_tensor(ret.reshape(-1), device=dev),
        episode_start=torch.as_tensor(np.concatenate(starts)),
        states=_cat_states(states), num_envs=n, num_steps=steps)


def _device_of(model: Policy) -> torch.device:
    """The device of the policy's parameters (CPU for a policy without any)."""
    first = next(iter(model.parameters()), None)
    return first.device if first is not None else torch.device("cpu")


def _env_actions(model: Policy, res: ActResult) -> np.ndarray:
    """The actions to send to the env: sampled ones, clipped into a Box action space."""
    return model.clip_actions(_np(res.actions))


def _copy_obs(obs: Any) -> Any:
    """A copy of a batched observation (envs may reuse their output buffers)."""
    if isinstance(obs, dict):
        return {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in obs.items()}
    return np.array(obs, copy=True)


def _track(live: Live, reward: np.ndarray, done: np.ndarray, gamma: float, infos: dict,
           stats: dict[str, list]) -> None:
    """Accumulate per-env returns (plain and discounted) and record finished episodes."""
    live.ep_return += reward
    live.ep_disc += reward * gamma ** live.ep_len
    live.ep_len += 1
    for i in np.flatnonzero(done):
        stats["return"].append(float(live.ep_return[i]))
        stats["disc"].append(float(live.ep_disc[i]))
        stats["len"].append(float(live.ep_len[i]))
        stats["sat"].append(_satisfied(infos, int(i)))
        live.ep_return[i] = live.ep_disc[i] = 0.0
        live.ep_len[i] = 0


def _flatten_obs(steps: list) -> Any:
    """Per-step batched observations → one step-major flattened dict (or array)."""
    if not isinstance(steps[0], dict):
        return {"__array__": np.concatenate(steps)}
    out: dict[str, Any] = {}
    for key in steps[0]:
        parts = [s[key] for s in steps]
        if isinstance(parts[0], np.ndarray):
            out[key] = np.concatenate(parts)
        else:
            out[key] = [x for p in parts for x in p]
    return out


def _cat_states(states: list) -> Any:
    """Stack per-step batch-first states into one (T*N, ...) state (None stays None)."""
    if states[0] is None:
        return None
    if isinstance(states[0], torch.Tensor):
        return torch.cat(states, dim=0)
    return type(states[0])(_cat_states([s[k] for s in states]) for k in range(len(states[0])))


def evaluate_fn(model: Policy) -> Callable:
    """``(obs, actions, state, episode_start) -> (log_probs, entropy, values, state)`` for PPO."""
    def evaluate(obs, actions, state, episode_start):
        if "__array__" in obs and len(obs) == 1:
            obs = obs["__array__"]
        return model.evaluate_actions(obs, actions, state, episode_start.numpy())
    return evaluate


def summarize_episodes(stats: dict[str, list]) -> dict[str, float]:
    """Means of the episodes finished during one update (NaN when none finished)."""
    def mean(key: str) -> float:
        vals = [v for v in stats[key] if not math.isnan(v)]
        return float(np.mean(vals)) if vals else math.nan
    return {"return_mean": mean("return"), "discounted_return_mean": mean("disc"),
            "length_mean": mean("len"), "satisfied_rate": mean("sat"),
            "episodes": len(stats["return"])}
