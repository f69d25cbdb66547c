"""Environment throughput: steps per second for each world bare, wrapped (with progression),
single and vectorized, random actions; and LetterWorld map generation (time per map, and how
the fast sequential generator's maps compare with uniformly drawn valid maps). Writes the
``bench:envs`` section of docs/performance.md.

Usage: ``.venv/bin/python bench/envs.py [--seconds 1.5] [--envs letterworld,bootcamp] [--no-write]``
"""

from __future__ import annotations

import argparse
import os
import platform
import random
import time
from collections import deque
from collections.abc import Callable

import gymnasium as gym
import numpy as np
from report import PERFORMANCE, replace_section

import ltlrl.envs as envs
from ltlcore.progression import progress
from ltlcore.tasks import FixedTasks, preset
from ltlrl.envs.letterworld import generate_map, uniform_map

MAP_COUNT = 1000


def _rate(chunk: Callable[[], int], seconds: float) -> float:
    """Steps per CPU second of ``chunk`` (which runs some steps and returns how many), measured
    for ``seconds`` of wall time after a warm-up of half that (caches fill as in a long run).

    CPU time of this process, not wall time: the machine is shared, and other jobs' load
    would otherwise show up as env slowness."""
    for phase in ("warm-up", "measure"):
        n, start, cpu = 0, time.perf_counter(), time.process_time()
        while time.perf_counter() - start < (seconds / 2 if phase == "warm-up" else seconds):
            n += chunk()
    return n / (time.process_time() - cpu)


def rate_single(env: gym.Env, seconds: float, seed: int = 0) -> float:
    """Steps per CPU second of one env with uniformly random actions, resetting at episode ends."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    step, reset = env.step, env.reset
    actions = [env.action_space.sample() for _ in range(1024)]

    def chunk() -> int:
        for a in actions:
            _, _, term, trunc, _ = step(a)
            if term or trunc:
                reset()
        return len(actions)

    return _rate(chunk, seconds)


def rate_bare(env: gym.Env, seconds: float, seed: int = 0, episode: int = 75) -> float:
    """Steps per CPU second of a bare world (no task), reset every ``episode`` steps."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(episode * 10)]

    def chunk() -> int:
        for i, a in enumerate(actions):
            env.step(a)
            if i % episode == episode - 1:
                env.reset()
        return len(actions)

    return _rate(chunk, seconds)


def rate_vector(venv, seconds: float, seed: int = 0) -> float:
    """Env-steps per CPU second of a vector env (num_envs sub-steps per call), random actions."""
    venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    space = venv.single_action_space
    if isinstance(space, gym.spaces.Discrete):
        batches = [rng.integers(0, space.n, venv.num_envs) for _ in range(64)]
    else:
        batches = [
            rng.uniform(space.low, space.high, (venv.num_envs, *space.shape)).astype(space.dtype)
            for _ in range(64)
        ]

    def chunk() -> int:
        for a in batches:
            venv.step(a)
        return len(batches) * venv.num_envs

    try:
        return _rate(chunk, seconds)
    finally:
        venv.close()


def _fixed_tasks(name: str, n: int) -> FixedTasks:
    """``n`` tasks drawn once from a preset: after warm-up every progression is a cache hit,
    which isolates the env + wrapper cost from ``ltlcore.progress``."""
    sampler = preset(name, propositions=tuple("abcdefghijkl"))
    rng = random.Random(0)
    return FixedTasks(tuple(sampler.sample(rng) for _ in range(n)), sampler.propositions)


def map_time(generate: Callable, seconds: float, seed: int = 0) -> float:
    """CPU microseconds per 7x7 LetterWorld map (12 letters x 2)."""
    rng = np.random.default_rng(seed)
    for _ in range(5):
        generate(rng, 7, 12, 2)
    n, start, cpu = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - start < seconds:
        generate(rng, 7, 12, 2)
        n += 1
    return (time.process_time() - cpu) / n * 1e6


def map_statistics(maps: np.ndarray) -> dict[str, float]:
    """Summary statistics of a stack of 7x7 maps (letter index or -1), start square (0, 0)."""
    letter = maps >= 0
    pairs = (letter & np.roll(letter, 1, 1)).sum((1, 2)) + (letter & np.roll(letter, 1, 2)).sum(
        (1, 2)
    )
    square_rate = letter.reshape(len(maps), -1)[:, 1:].mean(0)
    return {
        "letter-letter neighbour pairs": float(pairs.mean()),
        "steps from the start to a letter (mean)": float(
            np.mean([_mean_letter_distance(g) for g in maps])
        ),
        "letter rate of the least / most lettered square": (
            float(square_rate.min()),
            float(square_rate.max()),
        ),
        "letter rate next to the start": float(letter[:, [0, 0, 1, -1], [1, -1, 0, 0]].mean()),
    }


def _mean_letter_distance(grid: np.ndarray) -> float:
    """Mean number of moves from the start to each letter square, walking over empty squares."""
    h, w = grid.shape
    dist, todo, found = {(0, 0): 0}, deque([(0, 0)]), []
    while todo:
        r, c = todo.popleft()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            nxt = ((r + dr) % h, (c + dc) % w)
            if nxt not in dist:
                dist[nxt] = dist[(r, c)] + 1
                (found.append(dist[nxt]) if grid[nxt] >= 0 else todo.append(nxt))
    return float(np.mean(found))


def measure_maps(seconds: float, count: int = 1000) -> tuple[list[tuple[str, float]], dict]:
    """Map generation times and statistics of ``count`` maps from each generator."""
    times = [("generate_map (sequential, default)", map_time(generate_map, seconds)),
             ("uniform_map (rejection, uniform over valid maps)", map_time(uniform_map, seconds))]
    rng = np.random.default_rng(1)
    stats = {name: map_statistics(np.stack([gen(rng, 7, 12, 2) for _ in range(count)]))
             for name, gen in (("generate_map", generate_map), ("uniform_map", uniform_map))}
    for label, value in times:
        print(f"map generation  {label:50s} {value:10,.1f} us/map", flush=True)
    for name, values in stats.items():
        print(f"map statistics  {name}: {values}", flush=True)
    return times, stats


def measure(seconds: float, names: list[str]) -> list[tuple[str, str, float]]:
    """All throughput measurements as (env, configuration, steps/s) rows."""
    rows: list[tuple[str, str, float]] = []
    for name in names:
        env_id, bare_id = envs.ENV_IDS[name], envs.BARE_IDS[name]
        zones = name == "zones"
        cases: list[tuple[str, Callable[[], float]]] = [
            ("bare world", lambda: rate_bare(gym.make(bare_id).unwrapped, seconds)),
            ("wrapped, single env", lambda: rate_single(gym.make(env_id), seconds)),
        ]
        for n in ((8,) if zones else (16, 64)):
            cases.append(
                (
                    f"wrapped, make_vec x{n}",
                    lambda n=n: rate_vector(envs.make_vec(env_id, n), seconds),
                )
            )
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
            cases.append(
                (
                    "wrapped, single env, 200 fixed tasks (warm progression)",
                    lambda: rate_single(gym.make(env_id, tasks=warm), seconds),
                )
            )
            cases.append(
                (
                    "wrapped, make_vec x64, 200 fixed tasks (warm progression)",
                    lambda: rate_vector(envs.make_vec(env_id, 64, tasks=warm), seconds),
                )
            )
        for label, fn in cases:
            progress.clear_cache()  # each case starts cold, whatever ran before it
            value = fn()
            rows.append((name, label, value))
            print(f"{name:12s} {label:58s} {value:12,.0f} steps/CPU-s", flush=True)
    return rows


def section(
    rows: list[tuple[str, str, float]], maps: tuple[list[tuple[str, float]], dict], seconds: float
) -> str:
    """The markdown section for docs/performance.md."""
    times, stats = maps
    lines = [
        "## Environments (bench/envs.py)",
        "",
        f"Random actions, default task distribution (avoidance unless stated). Each figure: env steps "
        f"per CPU second of the benchmark process over ~{seconds:g} s, after a warm-up of half that, "
        f"with ltlcore's progression cache emptied before each row; {platform.processor() or platform.machine()} "
        f"({os.cpu_count()} cores, shared with other jobs), Python {platform.python_version()}, "
        f"{time.strftime('%Y-%m-%d')}. "
        '"wrapped" = Taskable env (progression, rewards, infos); make_vec = native numpy batched env '
        "for LetterWorld/Bootcamp, SyncVectorEnv otherwise. Every new task costs uncached "
        "`ltlcore.progress` calls, so tasks with many distinct progressions (partially-ordered) are slower; "
        'the "200 fixed tasks" rows keep progression warm and show the env + wrapper cost alone.',
        "",
        "Reproduce: `.venv/bin/python bench/envs.py`",
        "",
        "| env | configuration | steps/CPU-s |",
        "|---|---|---:|",
    ]
    lines += [f"| {env} | {label} | {value:,.0f} |" for env, label, value in rows]
    lines += ["", "LetterWorld map generation (7x7, 12 letters x 2; CPU time per map):", "",
              "| generator | us/map |", "|---|---:|"]
    lines += [f"| {label} | {value:,.1f} |" for label, value in times]
    names = list(stats)
    lines += [
        "",
        f"Statistics of {MAP_COUNT} maps from each generator (the sequential one is not uniform "
        "over valid maps, but close on these):",
        "",
        "| statistic | " + " | ".join(names) + " |",
        "|---|" + "---:|" * len(names),
    ]
    for key in stats[names[0]]:
        cells = [_fmt(stats[name][key]) for name in names]
        lines.append(f"| {key} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _fmt(value: float | tuple[float, ...]) -> str:
    """A statistic for the table (pairs of values as ``a / b``)."""
    if isinstance(value, tuple):
        return " / ".join(f"{v:.2f}" for v in value)
    return f"{value:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.5, help="time per measurement")
    parser.add_argument(
        "--envs",
        default=",".join(envs.ENV_IDS),
        help="comma-separated short names to measure (a subset is printed, not written)",
    )
    parser.add_argument("--no-maps", action="store_true", help="skip the map generation figures")
    parser.add_argument(
        "--no-write", action="store_true", help="print only; leave docs/performance.md"
    )
    args = parser.parse_args()
    names = [n for n in args.envs.split(",") if n]
    unknown = sorted(set(names) - set(envs.ENV_IDS))
    if unknown:
        parser.error(f"unknown env(s) {unknown}; allowed: {sorted(envs.ENV_IDS)}")
    maps = None if args.no_maps else measure_maps(args.seconds, MAP_COUNT)
    rows = measure(args.seconds, names)
    complete = maps is not None and set(names) == set(envs.ENV_IDS)
    if not args.no_write and complete:
        replace_section("envs", section(rows, maps, args.seconds))
        print(f"wrote {PERFORMANCE}")


if __name__ == "__main__":
    main()
