"""ZoneEnv: the robot's calibration figures beside their targets, and its speed (one process).

Run: ``.venv/bin/python bench/zones.py [--steps N] [--profile] [--calibration] [--training]``.
Reports steps/s for the bare world and for TaskableEnv(ZoneEnv) with the ``zones-avoidance``
tasks, under random actions and under the scripted policy (which actually enters zones, so
progression does real work), for the point robot (the preset) and the simple one, with their
ratio. ``--calibration`` prints each figure of ``ltlrl.envs.zone_calibration`` beside its MuJoCo
target; ``--training`` times PPO updates of GNN_prog with each robot, alternating, and prints
frames/s and their ratio.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import numpy as np


def bare_rate(steps: int, seed: int = 0, robot: str = "point") -> float:
    """Steps/s of the bare ZoneEnv under pre-drawn random actions (resets included)."""
    from ltlrl.envs.zones import ZoneEnv
    env = ZoneEnv(robot=robot)
    env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps, 2)).astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def wrapped_env(robot: str = "point"):
    """TaskableEnv(ZoneEnv) with the ZoneEnv avoidance preset and the 1000-step timeout."""
    from ltlcore.tasks import preset
    from ltlrl.envs.taskable import TaskableEnv
    from ltlrl.envs.zones import ZoneEnv, labeller
    bare = ZoneEnv(robot=robot)
    return TaskableEnv(bare, labeller, preset("zones-avoidance", bare.propositions),
                       task_observation="full", max_steps=1000)


def wrapped_rate(steps: int, scripted: bool, seed: int = 0,
                 robot: str = "point") -> tuple[float, int]:
    """Steps/s of the wrapped env (random or scripted actions); also the number of episodes."""
    env = wrapped_env(robot)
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


def calibration() -> None:
    """Each calibration figure of both robots beside its MuJoCo target and tolerance."""
    from ltlrl.envs.zone_calibration import TARGETS, measure_all
    figures = {robot: measure_all({"robot": robot}) for robot in ("point", "simple")}
    print(f"{'figure':56s} {'target':>8s} {'point':>8s} {'off':>6s} {'simple':>8s}")
    for t in TARGETS:
        point, simple = figures["point"][t.name], figures["simple"][t.name]
        off = (point - t.value) / t.value
        verdict = "ok" if abs(off) <= t.tolerance else f"OFF (>{t.tolerance:.0%})"
        print(f"{t.name:56s} {t.value:8.3f} {point:8.3f} {off:+6.1%} {simple:8.3f}  {verdict}")


def training(updates: int, repeats: int) -> None:
    """Frames/s of GNN_prog PPO updates on ZoneEnv with each robot, alternating in this process."""
    import tempfile

    from ltlrl.training.config import make_config
    from ltlrl.training.trainer import train
    rates: dict[str, list[float]] = {"point": [], "simple": []}
    for _ in range(repeats):
        for robot in rates:
            with tempfile.TemporaryDirectory() as out:
                config = make_config("zones", "avoidance", "gnn", frames=65_536 * updates,
                                     out=out, env_kwargs={"robot": robot}, progress_bar=False,
                                     tensorboard=False)
                start = time.perf_counter()
                train(config)
                rates[robot].append(65_536 * updates / (time.perf_counter() - start))
    for robot, values in rates.items():
        print(f"GNN_prog on ZoneEnv, {robot} robot: {max(values):7.0f} frames/s "
              f"(best of {repeats} x {updates} update(s))")
    print(f"point / simple: {max(rates['point']) / max(rates['simple']):.3f}")


def main() -> None:
    """Print the step rates of both robots (best of 3), and what the flags ask for."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--profile", action="store_true")
    parser.add_argument("--calibration", action="store_true",
                        help="print the robot's calibration figures beside their targets")
    parser.add_argument("--training", action="store_true",
                        help="time PPO updates with each robot (about 1 min per update)")
    parser.add_argument("--updates", type=int, default=1, help="updates per --training run")
    parser.add_argument("--repeats", type=int, default=2, help="--training runs per robot")
    args = parser.parse_args()
    if args.calibration:
        calibration()
    if args.training:
        training(args.updates, args.repeats)
    rates: dict[str, list[float]] = {}
    for robot in ("point", "simple"):
        bare = max(bare_rate(args.steps, robot=robot) for _ in range(3))
        rand = [wrapped_rate(args.steps, False, robot=robot) for _ in range(3)]
        scripted = [wrapped_rate(args.steps, True, robot=robot) for _ in range(3)]
        rates[robot] = [bare, max(r for r, _ in rand), max(r for r, _ in scripted)]
        print(f"{robot} robot:")
        print(f"  bare ZoneEnv, random actions:         {bare:8.0f} steps/s")
        print(f"  TaskableEnv(ZoneEnv), random actions: {rates[robot][1]:8.0f} steps/s "
              f"({rand[0][1]} episodes)")
        print(f"  TaskableEnv(ZoneEnv), scripted policy: {rates[robot][2]:8.0f} steps/s incl. "
              f"policy ({scripted[0][1]} episodes)")
    ratios = " / ".join(f"{p / s:.2f}" for p, s in zip(rates["point"], rates["simple"]))
    print(f"point / simple (bare / random / scripted): {ratios}")
    if args.profile:
        cProfile.runctx(
            "wrapped_rate(args.steps, False)", globals(), {"args": args}, "/tmp/zones.prof"
        )
        pstats.Stats("/tmp/zones.prof").sort_stats("tottime").print_stats(12)


if __name__ == "__main__":
    main()
