"""The PPO training loop: batched rollouts, GAE, updates, logging, checkpoints and resume.

``train(config) -> Run`` is the whole API a notebook needs; ``ltlrl train`` only builds the
config. Envs come from ``ltlrl.envs.make_vec`` and models from ``ltlrl.agents.model.build_model``
unless factories are passed in (tests and experiments can plug in their own).

The model is driven through four methods (the contract with ``ltlrl/agents/model.py``):
``initial_state(n)`` (None for feed-forward models), ``act(obs, state, done_mask,
deterministic)`` → a result with ``actions``, ``log_probs``, ``values``, ``state`` (and
``clip_actions(actions)`` for what is sent to a Box-action env);
``evaluate_actions(obs, actions, state, done_mask)`` →
(log_probs, entropy, values, new_state); and ``clear_cache()`` (drop formula embeddings computed
with the previous weights). Recurrent states are batch-first tensors; ``done_mask[i]`` (here:
"row i starts a new episode") tells the model to zero row i's state before using it.
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from .. import shipped
from ..agents.policy import Actor, ActResult, Policy
from ..agents.ppo import (
    PPOSettings,
    Rollout,
    compute_gae,
    ppo_update,
    select_obs,
    select_state,
)
from ..errors import RunFileError, UserError
from ..runformat import note_migrated
from . import checkpoint as ckpt
from .config import TrainConfig
from .logging import TrainLogger, read_log

if TYPE_CHECKING:
    from ..agents.model import ActorCritic
from .runfiles import (
    load_weights,
    model_config_of,
    read_config,
    read_model_file,
    save_model,
    with_saved_model_config,
    write_config,
)

EnvFactory = Callable[[TrainConfig, int], Any]        # (config, seed) -> VectorEnv
ModelFactory = Callable[[TrainConfig, Any], Any]      # (config, envs) -> model


@dataclass
class Run:
    """A trained (or loaded) run: its config, model, directory, counters and log rows."""

    config: TrainConfig
    model: Actor  # the trained Policy, or a stand-in such as evaluation.RandomPolicy
    path: Path
    frames: int = 0
    updates: int = 0
    log: list[dict[str, float]] = field(default_factory=list)


# --------------------------------------------------------------------------- factories


def make_envs(config: TrainConfig, seed: int):
    """The run's vector env from ``ltlrl.envs.make_vec`` (short env names mapped to ids)."""
    from ..envs import WORLDS, make_vec

    kwargs: dict[str, Any] = dict(tasks=config.env_tasks,
                                  task_observation=config.spec.task_observation)
    if config.task_streams == "shared":
        kwargs["task_seed"] = seed
    kwargs.update(config.env_kwargs)
    return make_vec(WORLDS[config.env].env_id, config.num_envs, seed=seed, **kwargs)


def propositions_of(envs) -> tuple[str, ...]:
    """The env's propositions, from the vector env or its first sub-env."""
    props = getattr(envs, "propositions", None)
    if props is None and hasattr(envs, "get_attr"):
        props = envs.get_attr("propositions")[0]
    if props is None:
        raise ValueError("the environment does not expose `propositions`")
    return tuple(props)


def model_config(config: TrainConfig):
    """The ``ModelConfig`` for the run's method (plus ``config.model`` overrides)."""
    from ..agents.model import ModelConfig
    spec = config.spec
    return ModelConfig(encoder=spec.encoder, recurrent=spec.recurrent, **config.model)


def make_model(config: TrainConfig, envs):
    """The run's actor-critic via ``build_model`` (+ the pretrained LTL module if given), on
    ``config.device``."""
    from ..agents.model import build_model
    device = resolve_device(config.device)
    model = build_model(envs.single_observation_space, envs.single_action_space,
                        propositions_of(envs), model_config(config))
    if config.pretrained:
        load_pretrained(model, config.pretrained, config.freeze_ltl)
    return model.to(device)


def resolve_device(name: str) -> torch.device:
    """``torch.device(name)``, refusing names torch does not know and unavailable devices."""
    try:
        device = torch.device(name)
    except (RuntimeError, TypeError) as exc:
        raise UserError(
            f"unknown device {name!r} ({exc}); use e.g. 'cpu', 'cuda', 'cuda:0'"
        ) from None
    if device.type == "cuda":
        if not torch.cuda.is_available():
            raise UserError(f"device {name!r} requested but CUDA is not available here; use 'cpu'")
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise UserError(f"device {name!r} requested but only {torch.cuda.device_count()} "
                             "CUDA device(s) exist")
    elif device.type == "mps":
        if not (hasattr(torch.backends, "mps") and torch.backends.mps.is_available()):
            raise UserError(f"device {name!r} requested but MPS is not available here; use 'cpu'")
    elif device.type != "cpu":
        raise UserError(f"device {name!r} is not supported; use 'cpu', 'cuda[:N]' or 'mps'")
    return device


def make_optimizer(params, ppo) -> torch.optim.Adam:
    """Adam with the run's lr/eps; the fused implementation where torch has one (same update
    rule, one kernel for all parameters instead of a dozen small ops per tensor)."""
    try:
        return torch.optim.Adam(params, lr=ppo.lr, eps=ppo.adam_eps, fused=True)
    except (RuntimeError, TypeError, ValueError):  # fused unsupported for this device/dtype
        return torch.optim.Adam(params, lr=ppo.lr, eps=ppo.adam_eps)


def load_pretrained(model, path: str, freeze: bool) -> None:
    """Load an LTL module saved by ``ltlrl pretrain`` (or a shipped one, ``shipped:<name>``)
    into ``model``, optionally frozen."""
    from ..agents import transfer
    file = shipped.resolve(path)
    if not file.is_file():
        raise RunFileError(path, "no such file (the --pretrained LTL module)")
    transfer.load_ltl_module(model, file, freeze=freeze)


# --------------------------------------------------------------------------- live state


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


def seed_everything(seed: int) -> np.random.Generator:
    """Seed torch, numpy and python; return the trainer's own minibatch generator."""
    torch.manual_seed(seed)
    np.random.seed(seed % 2**32)
    random.seed(seed)
    return np.random.default_rng(seed)


def fresh_live(envs, model, num_envs: int, seed: int) -> Live:
    """Reset ``envs`` with ``seed``; zero the episode counters."""
    obs, _ = envs.reset(seed=seed)
    return Live(envs, obs, model.initial_state(num_envs), np.ones(num_envs, dtype=bool),
                np.zeros(num_envs), np.zeros(num_envs), np.zeros(num_envs, dtype=np.int64))


# --------------------------------------------------------------------------- rollouts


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


def collect_rollout(model: Policy, live: Live, steps: int, cfg, stats: dict[str, list]) -> Rollout:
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


# --------------------------------------------------------------------------- the loop


def _stats_row(stats: dict[str, list]) -> dict[str, float]:
    """Means of the episodes finished during one update (NaN when none finished)."""
    def mean(key: str) -> float:
        vals = [v for v in stats[key] if not math.isnan(v)]
        return float(np.mean(vals)) if vals else math.nan
    return {"return_mean": mean("return"), "discounted_return_mean": mean("disc"),
            "length_mean": mean("len"), "satisfied_rate": mean("sat"),
            "episodes": len(stats["return"])}


def _ppo_settings(config: TrainConfig) -> PPOSettings:
    """The update's knobs from the config."""
    p = config.ppo
    return PPOSettings(epochs=p.epochs, minibatch_size=p.minibatch_size, clip=p.clip,
                       entropy_coef=p.entropy_coef, value_coef=p.value_coef,
                       max_grad_norm=p.max_grad_norm, clip_value=p.clip_value,
                       normalize_advantages=p.normalize_advantages, recurrence=p.recurrence)


def train(config: TrainConfig, resume: bool = False, env_factory: EnvFactory | None = None,
          model_factory: ModelFactory | None = None, max_updates: int | None = None,
          on_update: Callable[[dict[str, Any]], None] | None = None) -> Run:
    """Train with PPO as ``config`` says; with ``resume`` continue from ``out/checkpoint.pt``.

    ``max_updates`` stops early after that many updates in this call (used to simulate a kill);
    ``on_update(row)`` is called after each update with its log row (a sweep's progress bar).
    """
    config.validate()
    resolve_device(config.device)
    out = Path(config.out)
    env_factory = env_factory or make_envs
    model_factory = model_factory or make_model
    torch.set_num_threads(config.threads)
    data = _checked_resume(config, out) if resume else None
    if not resume:
        _check_fresh(out)
    rng = seed_everything(config.seed)
    envs = env_factory(config, config.seed)
    model = model_factory(config, envs)
    if config.progress_bar:
        print(describe_parameters(model))
    params = [p for p in model.parameters() if p.requires_grad]
    optimizer = make_optimizer(params, config.ppo)
    frames = updates = 0
    if data is None:
        live = fresh_live(envs, model, config.num_envs, config.seed)
        write_config(config, out)
        _remove_stale(out)
    else:
        live, frames, updates = _restore(data, model, optimizer, rng, envs, config, out)
    logger = TrainLogger(out, config.frames, frames, updates, config.tensorboard,
                         config.progress_bar)
    evaluate = evaluate_fn(model)
    settings = _ppo_settings(config)
    done_here = 0
    try:
        while frames < config.frames and (max_updates is None or done_here < max_updates):
            start = time.perf_counter()
            stats: dict[str, list] = {"return": [], "disc": [], "len": [], "sat": []}
            model.eval()
            rollout = collect_rollout(model, live, config.steps_per_env, config.ppo, stats)
            model.train()
            losses = ppo_update(evaluate, params, optimizer, rollout, settings, rng)
            _clear_cache(model)
            frames += config.ppo.steps_per_update
            updates += 1
            done_here += 1
            elapsed = time.perf_counter() - start
            row = {"update": updates, "frames": frames, "time": elapsed,
                   "fps": config.ppo.steps_per_update / elapsed, **_stats_row(stats), **losses}
            if updates % config.log_every == 0:
                logger.log(row)
            logger.progress(frames, row["fps"], row["return_mean"], row["discounted_return_mean"])
            if updates % config.checkpoint_every == 0 or frames >= config.frames:
                _checkpoint(out, config, model, optimizer, rng, live, frames, updates)
            if on_update is not None:
                on_update(row)
        if frames >= config.frames:
            save_model(model, config, out / "model.pt", frames, updates)
    finally:
        logger.close()
        live.envs.close()
    return Run(config, model, out, frames, updates, read_log(out))


def describe_parameters(model: ActorCritic) -> str:
    """One line with the model's trainable parameter counts per module (the paper's ~10^4 LTL)."""
    counts = model.parameter_counts
    names = {"env": "env module", "ltl": "LTL module", "memory": "memory", "rl": "RL module",
             "total": "total"}
    return "model parameters: " + ", ".join(f"{names.get(k, k)} {v:,}" for k, v in counts().items())


def _clear_cache(model: Policy) -> None:
    """Tell the model its weights changed (drop cached formula embeddings)."""
    model.clear_cache()


_RUN_FILES = ("checkpoint.pt", ckpt.PREVIOUS, "model.pt")


def _check_fresh(out: Path) -> None:
    """Refuse to start a fresh run over an existing one (it would be overwritten)."""
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out} is a file, not a run directory")
    if any((out / name).exists() for name in _RUN_FILES):
        raise UserError(f"{out} already holds a run; pass --resume to continue it or choose "
                         "another --out")
    return None


def _remove_stale(out: Path) -> None:
    """A fresh run starts from an empty log (old checkpoints/models would mislead)."""
    for name in ("log.csv", *_RUN_FILES):
        (out / name).unlink(missing_ok=True)


def _load_resumable(out: Path) -> dict[str, Any]:
    """``out/checkpoint.pt``, or an error that names the last good checkpoint if it is
    damaged (a resume never starts over silently)."""
    path = out / "checkpoint.pt"
    try:
        return ckpt.load_checkpoint(path)
    except ckpt.CheckpointError as exc:
        if not path.exists():
            raise
        good = ckpt.last_good(out)
        if good is None:
            raise ckpt.CheckpointError(path, f"{exc.problem}; cannot resume, and there is no "
                                             "earlier good checkpoint (nothing was changed)"
                                       ) from None
        prev, data = good
        raise ckpt.CheckpointError(path, f"{exc.problem}; cannot resume from it. The last good "
                                         f"checkpoint is {prev} (update {data['updates']}, "
                                         f"{data['frames']:,} frames): move it to {path} to "
                                         "resume from there (nothing was changed)") from None


def _checked_resume(config: TrainConfig, out: Path) -> dict[str, Any]:
    """Load ``out/checkpoint.pt`` and check that it belongs to the same configuration."""
    data = _load_resumable(out)
    path = out / "checkpoint.pt"
    try:
        saved = TrainConfig.from_dict(data["config"])
    except UserError as exc:
        raise ckpt.CheckpointError(path, f"its config is invalid: {exc}") from None
    note_migrated(path, [("checkpoint.pt", data["run_format"])])
    mine, theirs = config.to_dict(), saved.to_dict()
    ignored = {"frames", "progress_bar", "tensorboard", "out", "config_version"}
    diff = sorted(k for k in mine if k not in ignored and mine[k] != theirs.get(k))
    if diff:
        raise UserError(f"cannot resume {out}: the config differs from the checkpoint's in {diff}")
    return data


def _checkpoint(out: Path, config: TrainConfig, model, optimizer, rng, live: Live,
                frames: int, updates: int) -> None:
    """Write ``checkpoint.pt`` atomically with everything :func:`_restore` needs."""
    env_bytes = ckpt.pickle_or_none(live.envs)
    ckpt.save_checkpoint(
        out / "checkpoint.pt", config=config.to_dict(), model_config=model_config_of(model),
        model=model.state_dict(),
        optimizer=optimizer.state_dict(), rng=ckpt.rng_states(rng), frames=frames,
        updates=updates, envs=env_bytes, obs=ckpt.pickle_or_none(live.obs) if env_bytes else None,
        state=live.state, episode_start=live.episode_start, ep_return=live.ep_return,
        ep_disc=live.ep_disc, ep_len=live.ep_len)


def _restore(data: dict, model, optimizer, rng, envs, config: TrainConfig, out: Path):
    """Put a checkpoint back: weights, optimizer, RNGs, env and episodes in flight."""
    import pickle
    load_weights(model, data["model"], out / "checkpoint.pt", data, config, None)
    optimizer.load_state_dict(data["optimizer"])
    if data["envs"] is not None:
        envs.close()
        envs = pickle.loads(data["envs"])
        live = Live(envs, pickle.loads(data["obs"]), data["state"], data["episode_start"],
                    data["ep_return"], data["ep_disc"], data["ep_len"])
    else:  # env not picklable: a reproducible re-seed from (seed, update)
        live = fresh_live(envs, model, config.num_envs, config.seed + 7919 * data["updates"])
    ckpt.restore_rng_states(data["rng"], rng)
    return live, data["frames"], data["updates"]


# --------------------------------------------------------------------------- loading runs


def load_run(path: str | Path, env_factory: EnvFactory | None = None,
             model_factory: ModelFactory | None = None) -> Run:
    """Rebuild a run's model from ``config.json`` + ``model.pt`` (else ``checkpoint.pt``).

    Every file is checked (see ``ltlrl.training.runfiles``): a missing, damaged, foreign or
    too new one raises a ``RunFileError`` naming it; older run formats are read with a note.
    ``shipped:<name>`` loads a policy that ships with the package.
    """
    path = shipped.resolve(path)
    config, config_format = read_config(path)
    weights = path / "model.pt"
    if weights.is_file():
        data, fmt = read_model_file(weights)
    elif (path / "checkpoint.pt").is_file():
        weights = path / "checkpoint.pt"
        data = ckpt.load_checkpoint(weights)
        fmt = data["run_format"]
    else:
        raise RunFileError(path, "has config.json but neither model.pt nor checkpoint.pt (the "
                                 "run ended before its first checkpoint, or they were not copied)")
    note_migrated(path, [("config.json", config_format), (weights.name, fmt)])
    loaded = with_saved_model_config(dataclass_replace_pretrained(config),
                                     data.get("model_config"), weights, data)
    factory = model_factory or make_model
    envs = (env_factory or make_envs)(loaded, loaded.seed)
    try:
        model = factory(loaded, envs)
        build = None if model_factory is not None else (lambda c: factory(c, envs))
        load_weights(model, data["model"], weights, data, loaded, build)
    finally:
        envs.close()
    model.eval()
    log = read_log(path) if (path / "log.csv").is_file() else []
    return Run(config, model, path, int(data["frames"]), int(data["updates"]), log)


def dataclass_replace_pretrained(config: TrainConfig) -> TrainConfig:
    """The config without the pretrained path (the weights come from the run itself)."""
    import dataclasses
    return dataclasses.replace(config, pretrained=None, freeze_ltl=False)


def pretrain(config: TrainConfig, resume: bool = False, **kwargs: Any) -> tuple[Run, Path]:
    """Train on LTLBootcamp and save the LTL module alone as ``out/ltl_module.pt``."""
    from ..agents import transfer
    if config.env != "bootcamp":
        raise UserError(f"pretraining runs on bootcamp, not {config.env!r}")
    run = train(config, resume=resume, **kwargs)
    path = Path(config.out) / "ltl_module.pt"
    assert isinstance(run.model, transfer.ActorCritic)  # train() returns the trained model
    transfer.save_ltl_module(run.model, path)
    return run, path
