"""Environment throughput: steps per second for each world bare, wrapped (with progression),
single and vectorized, random actions. Writes the ``bench:envs`` section of docs/performance.md.

Usage: ``.venv/bin/python bench/envs.py [--seconds 1.5] [--no-write]``
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path
from typing import Callable

import gymnasium as gym
import numpy as np

import ltlrl.envs as envs

DOC = Path(__file__).resolve().parent.parent / "docs" / "performance.md"
BEGIN, END = "<!-- bench:envs -->", "<!-- /bench:envs -->"


def rate_single(env: gym.Env, seconds: float, seed: int = 0) -> float:
    """Steps/s of one env with uniformly random actions, resetting at episode ends."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    for _ in range(2000):  # warm-up (caches, first-call checks)
        if any(env.step(env.action_space.sample())[2:4]):
            env.reset()
    sample, step, reset = env.action_space.sample, env.step, env.reset
    actions = [sample() for _ in range(4096)]
    n, start = 0, time.perf_counter()
    while True:
        for a in actions:
            _, _, term, trunc, _ = step(a)
            if term or trunc:
                reset()
        n += len(actions)
        if time.perf_counter() - start > seconds:
            return n / (time.perf_counter() - start)


def rate_bare(env: gym.Env, seconds: float, seed: int = 0, episode: int = 75) -> float:
    """Steps/s of a bare world (no task), reset every ``episode`` steps."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(episode * 40)]
    n, start = 0, time.perf_counter()
    while True:
        for i, a in enumerate(actions):
            env.step(a)
            if i % episode == episode - 1:
                env.reset()
        n += len(actions)
        if time.perf_counter() - start > seconds:
            return n / (time.perf_counter() - start)


def rate_vector(venv, seconds: float, seed: int = 0) -> float:
    """Env-steps/s of a vector env (num_envs sub-steps per call) with random actions."""
    venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    space = venv.single_action_space
    if isinstance(space, gym.spaces.Discrete):
        batches = [rng.integers(0, space.n, venv.num_envs) for _ in range(256)]
    else:
        batches = [rng.uniform(space.low, space.high, (venv.num_envs, *space.shape)).astype(space.dtype)
                   for _ in range(256)]
    for a in batches[:32]:  # warm-up
        venv.step(a)
    n, start = 0, time.perf_counter()
    while True:
        for a in batches:
            venv.step(a)
        n += len(batches) * venv.num_envs
        if time.perf_counter() - start > seconds:
            venv.close()
            return n / (time.perf_counter() - start)


def _fixed_tasks(preset: str, n: int) -> envs.ChoiceSampler:
    """``n`` tasks drawn once from a preset: after warm-up every progression is a cache hit,
    which isolates the env + wrapper cost from ``ltlcore.progress``."""
    import random

    from ltlcore.tasks import preset as make_preset

    sampler = make_preset(preset, propositions=tuple("abcdefghijkl"))
    rng = random.Random(0)
    return envs.ChoiceSampler([sampler.sample(rng) for _ in range(n)], sampler.propositions)


def measure(seconds: float) -> list[tuple[str, str, float]]:
    """All measurements as (env, configuration, steps/s) rows."""
    rows: list[tuple[str, str, float]] = []
    names = ["letterworld", "bootcamp", "doors"] + (["zones"] if envs.ENV_IDS["zones"] in gym.registry else [])
    for name in names:
        env_id, bare_id = envs.ENV_IDS[name], envs.BARE_IDS[name]
        zones = name == "zones"
        cases: list[tuple[str, Callable[[], float]]] = [
            ("bare world", lambda: rate_bare(gym.make(bare_id).unwrapped, seconds)),
            ("wrapped, single env", lambda: rate_single(gym.make(env_id), seconds)),
        ]
        for n in ((8,) if zones else (16, 64)):
            cases.append((f"wrapped, make_vec x{n}", lambda n=n: rate_vector(envs.make_vec(env_id, n), seconds)))
        if name in ("letterworld", "bootcamp"):
            cases.append(("wrapped, SyncVectorEnv x16", lambda: rate_vector(
                envs.make_vec(env_id, 16, native=False), seconds)))
        if name == "letterworld":
            cases.append(("wrapped, single env, partially-ordered", lambda: rate_single(
                gym.make(env_id, tasks="partially-ordered"), seconds)))
            cases.append(("wrapped, make_vec x64, partially-ordered", lambda: rate_vector(
                envs.make_vec(env_id, 64, tasks="partially-ordered"), seconds)))
            cases.append(("wrapped, make_vec x64, fresh map per episode", lambda: rate_vector(
                envs.make_vec(env_id, 64, map_mode="random"), seconds)))
            warm = _fixed_tasks("avoidance", 200)
            cases.append(("wrapped, single env, 200 fixed tasks (warm progression)", lambda: rate_single(
                gym.make(env_id, tasks=warm), seconds)))
            cases.append(("wrapped, make_vec x64, 200 fixed tasks (warm progression)", lambda: rate_vector(
                envs.make_vec(env_id, 64, tasks=warm), seconds)))
        for label, fn in cases:
            value = fn()
            rows.append((name, label, value))
            print(f"{name:12s} {label:45s} {value:12,.0f} steps/s", flush=True)
    return rows


def section(rows: list[tuple[str, str, float]], seconds: float) -> str:
    """The markdown section for docs/performance.md."""
    lines = [
        BEGIN,
        "## Environments (bench/envs.py)",
        "",
        f"Random actions, default task distribution (avoidance unless stated), each figure measured "
        f"over ~{seconds:g} s on {platform.processor() or platform.machine()} "
        f"({os.cpu_count()} cores, shared), Python {platform.python_version()}, one process. "
        "\"wrapped\" = Taskable env (progression, rewards, infos); make_vec = native numpy batched env "
        "for LetterWorld/Bootcamp, SyncVectorEnv otherwise. Every new task costs uncached "
        "`ltlcore.progress` calls, so tasks with many distinct progressions (partially-ordered) are slower.",
        "",
        "Reproduce: `.venv/bin/python bench/envs.py`",
        "",
        "| env | configuration | steps/s |",
        "|---|---|---:|",
    ]
    lines += [f"| {env} | {label} | {value:,.0f} |" for env, label, value in rows]
    lines += ["", END]
    return "\n".join(lines)


def write_section(text: str, path: Path = DOC) -> None:
    """Replace (or append) our section of the shared performance page, atomically."""
    old = path.read_text() if path.exists() else "# Performance\n"
    if BEGIN in old and END in old:
        head, rest = old.split(BEGIN, 1)
        new = head + text + rest.split(END, 1)[1]
    else:
        new = old.rstrip("\n") + "\n\n" + text + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".performance.", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(new)
    os.replace(tmp, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.5, help="time per measurement")
    parser.add_argument("--no-write", action="store_true", help="print only; leave docs/performance.md")
    args = parser.parse_args()
    rows = measure(args.seconds)
    if not args.no_write:
        write_section(section(rows, args.seconds), DOC)
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
