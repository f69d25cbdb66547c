"""The PPO training loop, readable top to bottom: seed, build, then rollout -> update -> log ->
checkpoint until the frame budget is spent.

``train(config) -> Run`` is the whole API a notebook needs; ``ltlrl train`` only builds the
config. The pieces live beside it: ``factories`` builds the env, the model and the optimiser,
``rollout`` collects experience, ``ltlrl.agents.ppo`` updates, ``logging`` writes the log and
``checkpoint`` saves, resumes and loads runs. What the model must implement is the ``Policy``
protocol of ``ltlrl.agents.policy``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

from ..agents.ppo import ppo_update
from ..errors import UserError
from .checkpoint import (
    Run,
    check_fresh,
    checked_resume,
    load_run,
    remove_stale,
    restore,
    started_from,
    write_checkpoint,
)
from .config import TrainConfig
from .factories import (
    EnvFactory,
    ModelFactory,
    describe_parameters,
    make_envs,
    make_model,
    make_optimizer,
    pretrained_digest,
    resolve_device,
    seed_everything,
)
from .logging import TrainLogger, read_log
from .periodic_eval import evaluation_of
from .rollout import collect_rollout, evaluate_fn, fresh_live, new_stats, summarize_episodes
from .runfiles import save_model, write_config

__all__ = ["Run", "train", "pretrain", "load_run"]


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
    data = checked_resume(config, out) if resume else None
    module_sha = started_from(data) if data is not None else pretrained_digest(config.pretrained)
    if not resume:
        check_fresh(out)
    rng = seed_everything(config.seed)
    envs = env_factory(config, config.seed)
    model = model_factory(config, envs)
    periodic = evaluation_of(config, out, envs, None if data is None else data["updates"])
    if config.progress_bar:
        print(describe_parameters(model))
    params = [p for p in model.parameters() if p.requires_grad]
    optimizer = make_optimizer(params, config.ppo)
    frames = updates = 0
    if data is None:
        live = fresh_live(envs, model, config.num_envs, config.seed)
        write_config(config, out)
        remove_stale(out)
    else:
        live, frames, updates = restore(data, model, optimizer, rng, envs, config, out)
    logger = TrainLogger(out, config.frames, frames, updates, config.tensorboard,
                         config.progress_bar, getattr(live.envs, "log_columns", ()))
    evaluate = evaluate_fn(model)
    done_here = 0
    try:
        while frames < config.frames and (max_updates is None or done_here < max_updates):
            start = time.perf_counter()
            stats = new_stats()
            model.eval()
            rollout = collect_rollout(model, live, config.steps_per_env, config.ppo, stats)
            model.train()
            model.start_update(rollout.obs)
            losses = ppo_update(evaluate, params, optimizer, rollout, config.ppo, rng)
            model.clear_cache()  # the weights changed: drop cached formula embeddings
            frames += config.ppo.steps_per_update
            updates += 1
            done_here += 1
            elapsed = time.perf_counter() - start
            row = {"update": updates, "frames": frames, "time": elapsed,
                   "fps": config.ppo.steps_per_update / elapsed, **summarize_episodes(stats),
                   **losses, **env_log_fields(live.envs)}
            if updates % config.log_every == 0:
                logger.log(row)
            logger.progress(frames, row["fps"], row["return_mean"], row["discounted_return_mean"])
            if periodic is not None and periodic.due(updates):
                periodic(model, updates, frames)
            if updates % config.checkpoint_every == 0 or frames >= config.frames:
                write_checkpoint(out, config, model, optimizer, rng, live, frames, updates,
                                 module_sha)
            if on_update is not None:
                on_update(row)
        if frames >= config.frames:
            save_model(model, config, out / "model.pt", frames, updates)
    finally:
        if periodic is not None:
            periodic.close()
        logger.close()
        live.envs.close()
    return Run(config, model, out, frames, updates, read_log(out))


def env_log_fields(envs: Any) -> dict[str, Any]:
    """What the envs add to each log row (the sequence curriculum's stage), if anything."""
    fields = getattr(envs, "log_fields", None)
    return fields() if callable(fields) else {}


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
