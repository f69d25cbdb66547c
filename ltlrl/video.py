"""Recording a run's policy as an animated GIF (frames from the env's ``rgb_array`` render)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from .atomic_write import atomic_output


def _batched(obs: Any) -> Any:
    """A single env observation as a batch of one, in the vector env's layout."""
    if isinstance(obs, dict):
        return {k: (v,) if k == "task" and not isinstance(v, np.ndarray) else np.asarray(v)[None]
                for k, v in obs.items()}
    return np.asarray(obs)[None]


def record_episodes(run: Any, out: str | Path, episodes: int = 3, split: str = "iid",
                    formula: str | None = None, seed: int | None = None, fps: int = 8,
                    deterministic: bool = False) -> Path:
    """Play ``episodes`` episodes of a task split (or one formula) with ``run``'s model, on its
    training map (LetterWorld), and write them as one GIF, atomically."""
    import random

    import gymnasium as gym
    from PIL import Image

    from ltlcore import parse
    from ltlcore.tasks import FixedTasks

    from .envs import WORLDS
    from .evaluation import map_options, task_sampler
    from .training.factories import acting_env_options

    config = run.config
    kwargs = acting_env_options(config, {
        **config.env_kwargs, **map_options(run, "train"),
        "task_observation": config.spec.task_observation, "tasks": config.env_tasks})
    env = gym.make(WORLDS[config.env].env_id, render_mode="rgb_array", **kwargs)
    props = env.get_wrapper_attr("propositions")
    sampler = FixedTasks((parse(formula),)) if formula else task_sampler(config, split, props)
    model = run.model
    frames: list[np.ndarray] = []
    seed = config.seed if seed is None else seed
    rng = random.Random(seed)
    try:
        for episode in range(episodes):
            options = {"task": sampler.sample(rng)} if sampler is not None else None
            obs, _ = env.reset(seed=seed if episode == 0 else None, options=options)
            state, start, done = model.initial_state(1), np.ones(1, dtype=bool), False
            frames.append(np.asarray(env.render()))
            while not done:
                with torch.no_grad():
                    res = model.act(_batched(obs), state, start, deterministic=deterministic)
                action = model.clip_actions(res.actions)[0]
                obs, _, term, trunc, _ = env.step(action)
                frames.append(np.asarray(env.render()))
                state, start, done = res.state, np.zeros(1, dtype=bool), term or trunc
    finally:
        env.close()
    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    with atomic_output(out, ".gif") as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=1000 // fps, loop=0)
    return Path(out)
