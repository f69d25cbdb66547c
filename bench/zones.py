"""ZoneEnv step throughput, bare and wrapped with LTL progression (single process).

Run: ``.venv/bin/python bench/zones.py [--steps N] [--profile]``. Reports steps/s for the bare
world and for TaskableEnv(ZoneEnv) with the ``zones-avoidance`` tasks, under random actions and
under the scripted policy (which actually enters zones, so progression does real work).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import numpy as np


def bare_rate(steps: int, seed: int = 0) -> float:
    """Steps/s of the bare ZoneEnv under pre-drawn random actions (resets included)."""
    from ltlrl.envs.zones import ZoneEnv
    env = ZoneEnv()
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps, 2)).astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def wrapped_env():
    """TaskableEnv(ZoneEnv) with the ZoneEnv avoidance preset and the 1000-step timeout."""
    from ltlcore.tasks import preset
    from ltlrl.envs.taskable import TaskableEnv
    from ltlrl.envs.zones import ZoneEnv, labeller
    bare = ZoneEnv()
    return TaskableEnv(bare, labeller, preset("zones-avoidance", bare.propositions),
                       task_observation="full", max_steps=1000)


def wrapped_rate(steps: int, scripted: bool, seed: int = 0) -> tuple[float, int]:
    """Steps/s of the wrapped env (random or scripted actions); also the number of episodes."""
    env = wrapped_env()
    _, info = env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps, 2)).astype(np.float32)
    policy = None
    if scripted:
        from ltlrl.agents.scripted import scripted_policy
        policy = scripted_policy(env, env.unwrapped.propositions, seed)
    episodes = 0
    start = time.perf_counter()
    for i in range(steps):
        action = policy(info["progressed"]) if policy else actions[i]
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            episodes += 1
            _, info = env.reset()
    return steps / (time.perf_counter() - start), episodes


def main() -> None:
    """Print the three figures (best of 3 repeats) and optionally a profile of the wrapped step."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    print(
        f"bare ZoneEnv, random actions:        {max(bare_rate(args.steps) for _ in range(3)):8.0f} steps/s"
    )
    rates = [wrapped_rate(args.steps, False) for _ in range(3)]
    print(
        f"TaskableEnv(ZoneEnv), random actions: {max(r for r, _ in rates):8.0f} steps/s ({rates[0][1]} episodes)"
    )
    rates = [wrapped_rate(args.steps, True) for _ in range(3)]
    print(
        f"TaskableEnv(ZoneEnv), scripted policy: {max(r for r, _ in rates):8.0f} steps/s incl. policy "
        f"({rates[0][1]} episodes)"
    )
    if args.profile:
        cProfile.runctx(
            "wrapped_rate(args.steps, False)", globals(), {"args": args}, "/tmp/zones.prof"
        )
        pstats.Stats("/tmp/zones.prof").sort_stats("tottime").print_stats(12)


if __name__ == "__main__":
    main()
