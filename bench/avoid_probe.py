"""Does a LetterWorld `seq` run heed its avoid sets? One-step sequences "reach a, avoid S" for
S = {}, {c}, {c, d}, {c, d, e}, played in the training env (``SequenceEnv``, sampled actions,
a fresh map each episode): per S, the share of episodes that stepped on c or d before they
ended, the success rate and the mean length. An agent that heeds S steps on c and d less as
they join S; one that ignores it steps on them as often as with S = {}.

``--first-move`` asks the same at the first step, where the answer is one probability: on fresh
maps with a letter X next to the start, the policy's probability of stepping onto X when the
task is "reach a, avoid X", "reach a" (X not mentioned) and "reach X".

    .venv/bin/python bench/avoid_probe.py RUN [--episodes 300] [--first-move]

Used in docs/results.md (the LetterWorld 15M runs) on a copy of a running trial's checkpoint.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np
import torch

from ltlcore.automata.reach_avoid import ReachAvoid, Step
from ltlrl.envs.letterworld import MOVES
from ltlrl.envs.sequence import SequenceEnv, make_sequence_vec
from ltlrl.training.checkpoint import load_run

AVOID_SETS = ((), ("c",), ("c", "d"), ("c", "d", "e"))
WATCHED = frozenset({"c", "d"})


def letters(*props: str) -> frozenset[frozenset[str]]:
    """One-letter letters."""
    return frozenset(frozenset((p,)) for p in props)


def training_env() -> Any:
    """One LetterWorld training env (a ``SequenceEnv``, a fresh map each episode)."""
    return make_sequence_vec("letterworld", 1, seed=7, curriculum="adaptive").envs[0]


def actor_critic(run_path: str) -> Any:
    """The run's actor-critic network (its Actor's ``net``)."""
    model: Any = load_run(run_path).model
    return model.net


def probe(run_path: str, episodes: int) -> list[tuple[tuple[str, ...], float, float, float]]:
    """(avoid set, share stepping on c or d, success rate, mean length) per avoid set."""
    net = actor_critic(run_path)
    torch.manual_seed(0)   # the sampled actions
    rows: list[tuple[tuple[str, ...], float, float, float]] = []
    for avoid in AVOID_SETS:
        seq = ReachAvoid((Step(0, 1, letters("a"), letters(*avoid)),), ())
        env = training_env()
        touched, wins, lengths = 0, 0, []
        for ep in range(episodes):
            obs, _ = env.reset(seed=5000 + ep, options={"sequence": seq})
            state, done, hit, steps, info = None, False, False, 0, {}
            while not done:
                batch = {k: np.asarray(v)[None] for k, v in obs.items()}
                res = net.act(batch, state, np.array([state is None]))
                state = res.state
                obs, _, term, trunc, info = env.step(int(res.actions[0]))
                steps += 1
                hit = hit or bool(env.unwrapped.events() & WATCHED)
                done = term or trunc
            touched += hit
            wins += bool(info.get("satisfied"))
            lengths.append(steps)
        rows.append((avoid, touched / episodes, wins / episodes, float(np.mean(lengths))))
    return rows


def _neighbour_letter(env: SequenceEnv, goal: str) -> tuple[int, str] | None:
    """The first move from the start onto a letter other than ``goal``, and that letter."""
    world: Any = env.unwrapped   # the LetterWorld
    r, c = world.agent
    for action, (dr, dc) in enumerate(MOVES):
        k = world.grid[(r + dr) % world.size, (c + dc) % world.size]
        if k >= 0 and env.propositions[k] != goal:
            return action, env.propositions[k]
    return None


def first_move(run_path: str, maps: int) -> list[tuple[str, int, float, float]]:
    """(task, maps used, mean probability of stepping onto the neighbour X, mean value) for
    "reach a, avoid X", "reach a" and "reach X", on the same maps."""
    net = actor_critic(run_path)
    env = training_env()
    plain = ReachAvoid((Step(0, 1, letters("a"), letters()),), ())
    tasks = {"reach a, avoid X": lambda x: ReachAvoid((Step(0, 1, letters("a"), letters(x)),), ()),
             "reach a": lambda x: plain,
             "reach X": lambda x: ReachAvoid((Step(0, 1, letters(x), letters()),), ())}
    seen: dict[str, list[tuple[float, float]]] = {name: [] for name in tasks}
    for m in range(maps):
        env.reset(seed=9000 + m, options={"sequence": plain})
        found = _neighbour_letter(env, "a")
        if found is None:
            continue
        action, x = found
        for name, task in tasks.items():
            obs, _ = env.reset(seed=9000 + m, options={"sequence": task(x)})
            batch = {k: torch.as_tensor(np.asarray(v)[None]) for k, v in obs.items()}
            with torch.no_grad():
                dist, value, _ = net(batch, None, None)
            seen[name].append((float(dist.probs[0, action]), float(value)))
    return [(name, len(v), float(np.mean([p for p, _ in v])), float(np.mean([q for _, q in v])))
            for name, v in seen.items()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run", help="a seq run directory on LetterWorld")
    parser.add_argument("--episodes", type=int, default=300,
                        help="episodes per avoid set (with --first-move: maps tried)")
    parser.add_argument("--first-move", action="store_true",
                        help="the first-step probability of stepping onto a neighbouring X")
    args = parser.parse_args()
    if args.first_move:
        print("| task | maps | P(first move onto X) | value |")
        print("|---|---:|---:|---:|")
        for name, n, prob, value in first_move(args.run, args.episodes):
            print(f"| {name} | {n} | {prob:.3f} | {value:.2f} |")
        return
    print("| reach a, avoid | stepped on c or d | success | mean length |")
    print("|---|---:|---:|---:|")
    for avoid, touched, won, length in probe(args.run, args.episodes):
        shown = "{" + ", ".join(avoid) + "}"
        print(f"| {shown} | {touched:.2f} | {won:.2f} | {length:.1f} |")


if __name__ == "__main__":
    main()
