"""How direct are a LetterWorld `seq` run's paths? One- and two-step sequences played in the
training env (``SequenceEnv``, a fresh map each episode), with sampled and with greedy actions:
per task the success rate, the mean moves of the successful episodes, and the fewest moves a
breadth-first search over the same map needs (``curriculum_ceiling.shortest``). At the first
step it also gives one probability: how much of the policy goes to moves that start a shortest
path to the goal; and where greedy actions fail, by the goal's distance, and whether they end
swinging between two squares.

DeepLTL's published LetterWorld agents take 10.2 moves on average where this project's 15M
`seq-adaptive` seed 1 takes 16.0 (docs/results.md); this tells an aimless policy from a bad plan.

    .venv/bin/python bench/path_probe.py RUN [--episodes 200] [--maps 300]
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np
import torch
from avoid_probe import actor_critic, letters, training_env
from curriculum_ceiling import shortest

from ltlcore.automata.reach_avoid import ReachAvoid, Step
from ltlrl.envs.letterworld import MOVES

LIMIT = 75
TASKS = {
    "reach a": ReachAvoid((Step(0, 1, letters("a"), letters()),), ()),
    "reach a, then b": ReachAvoid((Step(0, 1, letters("a"), letters()),
                                   Step(1, 2, letters("b"), letters())), ()),
    "reach a, avoid c and d": ReachAvoid((Step(0, 1, letters("a"), letters("c", "d")),), ()),
}


def _action(net: Any, obs: dict, state: Any, greedy: bool) -> tuple[int, Any]:
    res = net.act({k: np.asarray(v)[None] for k, v in obs.items()}, state,
                  np.array([state is None]), deterministic=greedy)
    return int(res.actions[0]), res.state


def paths(run_path: str, episodes: int, greedy: bool) -> list[tuple[str, float, float, float]]:
    """(task, success rate, mean moves of the successes, mean fewest moves on those maps)."""
    net = actor_critic(run_path)
    torch.manual_seed(0)   # the sampled actions
    env, rows = training_env(), []
    for name, seq in TASKS.items():
        wins, moves, fewest = 0, [], []
        for ep in range(episodes):
            obs, _ = env.reset(seed=7000 + ep, options={"sequence": seq})
            best = shortest(env.unwrapped.grid, seq.prefix, LIMIT)
            state, done, steps = None, False, 0
            info: dict[str, Any] = {}
            while not done:
                action, state = _action(net, obs, state, greedy)
                obs, _, term, trunc, info = env.step(action)
                steps += 1
                done = term or trunc
            if info.get("satisfied") and best is not None:
                wins += 1
                moves.append(steps)
                fewest.append(best)
        rows.append((name, wins / episodes, float(np.mean(moves)), float(np.mean(fewest))))
    return rows


def first_step(run_path: str, maps: int) -> tuple[int, float, float]:
    """(maps used, mean probability of a first move that starts a shortest path to ``a``,
    mean entropy of the first move) for "reach a" on maps where ``a`` is 2 or more moves away."""
    net = actor_critic(run_path)
    env, seq = training_env(), TASKS["reach a"]
    good, entropy = [], []
    for m in range(maps):
        obs, _ = env.reset(seed=8000 + m, options={"sequence": seq})
        grid = env.unwrapped.grid
        far = shortest(grid, seq.prefix, LIMIT)
        if far is None or far < 2:
            continue
        # from the square one move away, the map seen as if it were the start: the same search
        on_path = [shortest(np.roll(grid, (-dr, -dc), axis=(0, 1)), seq.prefix, LIMIT) == far - 1
                   for dr, dc in MOVES]
        batch = {k: torch.as_tensor(np.asarray(v)[None]) for k, v in obs.items()}
        with torch.no_grad():
            dist, _, _ = net(batch, None, None)
        good.append(float(dist.probs[0, :len(MOVES)][torch.tensor(on_path)].sum()))
        entropy.append(float(dist.entropy()[0]))
    return len(good), float(np.mean(good)), float(np.mean(entropy))


def greedy_loops(run_path: str, maps: int) -> tuple[list[tuple[int, int, float]], int, int,
                                                     float]:
    """Greedy "reach a" per distance of the nearest ``a`` from the start: (distance, maps,
    success) rows; then the failures, how many end swinging between two squares, and those
    squares' mean distance to the nearest ``a``."""
    net = actor_critic(run_path)
    env, seq = training_env(), TASKS["reach a"]
    by_distance: dict[int, list[bool]] = {}
    failures, swings, swing_distance = 0, 0, []
    for m in range(maps):
        obs, _ = env.reset(seed=9000 + m, options={"sequence": seq})
        grid = env.unwrapped.grid
        far = shortest(grid, seq.prefix, LIMIT)
        state, done, visited = None, False, []
        info: dict[str, Any] = {}
        while not done:
            action, state = _action(net, obs, state, True)
            obs, _, term, trunc, info = env.step(action)
            visited.append(int(env.unwrapped.pos))
            done = term or trunc
        won = bool(info.get("satisfied"))
        if far is not None:
            by_distance.setdefault(far, []).append(won)
        if won:
            continue
        failures += 1
        last = set(visited[-20:])
        if len(last) == 2:
            swings += 1
            size = grid.shape[0]
            swing_distance.append(min(
                shortest(np.roll(grid, (-(p // size), -(p % size)), axis=(0, 1)), seq.prefix,
                         LIMIT) or LIMIT for p in last))
    rows = [(d, len(w), float(np.mean(w))) for d, w in sorted(by_distance.items())]
    return rows, failures, swings, float(np.mean(swing_distance)) if swings else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="a seq run directory (or shipped:<name>)")
    ap.add_argument("--episodes", type=int, default=200, help="episodes per task and mode")
    ap.add_argument("--maps", type=int, default=300,
                    help="maps drawn for the first-step and the greedy-loop figures")
    args = ap.parse_args()
    print(f"run: {args.run}; {args.episodes} episodes per task, fresh maps, time limit {LIMIT}")
    print()
    print("| task | actions | success | moves (successes) | fewest moves | ratio |")
    print("|---|---|---:|---:|---:|---:|")
    for greedy in (False, True):
        for name, win, moves, fewest in paths(args.run, args.episodes, greedy):
            print(f"| {name} | {'greedy' if greedy else 'sampled'} | {win:.2f} | {moves:.2f} | "
                  f"{fewest:.2f} | {moves / fewest:.2f} |")
    used, good, entropy = first_step(args.run, args.maps)
    print()
    print(f"First move of \"reach a\" where a is 2+ moves away ({used} maps): probability of a "
          f"move that starts a shortest path {good:.3f}, entropy {entropy:.3f} nats.")
    rows, failures, swings, swing_distance = greedy_loops(args.run, args.maps)
    print()
    print(f"Greedy \"reach a\" on {args.maps} maps, by the nearest a's distance from the start:")
    print()
    print("| distance | maps | success |")
    print("|---:|---:|---:|")
    for distance, count, win in rows:
        print(f"| {distance} | {count} | {win:.2f} |")
    print()
    print(f"Of {failures} failures, {swings} end swinging between two squares (the last 20 "
          f"moves), whose nearer square is on average {swing_distance:.2f} moves from an a.")


if __name__ == "__main__":
    main()
