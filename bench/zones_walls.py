"""How much a ZoneEnv robot meets the walls: with and without wall friction under the random
actions of issue 25 (N(0, 0.69), clipped), and for trained runs given as arguments.

Per episode the displacement from the start (m); over all steps the share with the robot's
centre within 0.05 m of where a wall stops it (|x| or |y| > 2.25), and the episodes in which
it reached a goal or an avoided zone (the reward). Reproduces the
`gnn-frictionless-walls` row of docs/results.md (the agent samples its actions):
`.venv/bin/python bench/zones_walls.py runs/zones-ablations-local/zones-avoidance-gnn-frictionless-walls-s1`.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ltlrl.envs.zones import ZoneEnv

NEAR_WALL = 2.25


def random_actions(wall_friction: float | None, episodes: int) -> tuple[list[float], float]:
    """Displacements and the near-wall share under random actions, seeded per episode."""
    options: dict[str, Any] = {} if wall_friction is None else {"wall_friction": wall_friction}
    env = ZoneEnv(**options)
    rng = np.random.default_rng(0)
    moved, near = [], []
    for ep in range(episodes):
        env.reset(seed=ep)
        x0, y0, _ = env.robot_pose
        for _ in range(1000):
            action = np.clip(rng.normal(0, 0.69, 2), -1, 1).astype(np.float32)
            *_, term, trunc, _ = env.step(action)
            x, y, _ = env.robot_pose
            near.append(max(abs(x), abs(y)) > NEAR_WALL)
            if term or trunc:
                break
        moved.append(float(np.hypot(x - x0, y - y0)))
    return moved, float(np.mean(near))


def trained(run: str, episodes: int) -> tuple[list[int], int, float]:
    """Episode lengths, episodes with a reward, and the near-wall share of a trained run."""
    from ltlrl.commands.play import agent_actor, agent_env
    from ltlrl.training.checkpoint import load_run

    loaded = load_run(run)
    env, act = agent_env(loaded, None), agent_actor(loaded)
    lengths, rewarded, near = [], 0, []
    for ep in range(episodes):
        obs, _ = env.reset(seed=100 + ep)
        act.new_episode()  # type: ignore[attr-defined]
        steps, reward, done = 0, 0.0, False
        while not done and steps < 1000:
            obs, reward, term, trunc, _ = env.step(act(obs))
            steps += 1
            x, y, _ = env.unwrapped.robot_pose
            near.append(max(abs(x), abs(y)) > NEAR_WALL)
            done = bool(term or trunc or reward)
        lengths.append(steps)
        rewarded += bool(reward)
    return lengths, rewarded, float(np.mean(near))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="*", help="trained ZoneEnv run directories")
    parser.add_argument("--episodes", type=int, default=6, help="random-action episodes")
    parser.add_argument("--run-episodes", type=int, default=4, help="episodes per run")
    args = parser.parse_args()
    for friction in (None, 0.0):
        moved, near = random_actions(friction, args.episodes)
        label = "preset walls" if friction is None else "frictionless"
        print(f"random actions, {label}: displacement {np.round(moved, 2).tolist()} m, "
              f"near a wall {near:.0%} of steps")
    for run in args.runs:
        lengths, rewarded, near = trained(run, args.run_episodes)
        print(f"{run}: lengths {lengths}, {rewarded} of {len(lengths)} episodes rewarded, "
              f"near a wall {near:.0%} of steps")


if __name__ == "__main__":
    main()
