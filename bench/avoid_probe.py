"""Does a LetterWorld `seq` run heed its avoid sets? One-step sequences "reach a, avoid S" for
S = {}, {c}, {c, d}, {c, d, e}, played in the training env (``SequenceEnv``, sampled actions,
a fresh map each episode): per S, the share of episodes that stepped on c or d before they
ended, the success rate and the mean length. An agent that heeds S steps on c and d less as
they join S; one that ignores it steps on them as often as with S = {}.

    .venv/bin/python bench/avoid_probe.py RUN [--episodes 300]

Used in docs/results.md (the LetterWorld 15M runs) on a copy of a running trial's checkpoint.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from ltlcore.automata.reach_avoid import ReachAvoid, Step
from ltlrl.envs.sequence import make_sequence_vec
from ltlrl.training.checkpoint import load_run

AVOID_SETS = ((), ("c",), ("c", "d"), ("c", "d", "e"))
WATCHED = frozenset({"c", "d"})


def letters(*props: str) -> frozenset[frozenset[str]]:
    """One-letter letters."""
    return frozenset(frozenset((p,)) for p in props)


def probe(run_path: str, episodes: int) -> list[tuple[tuple[str, ...], float, float, float]]:
    """(avoid set, share stepping on c or d, success rate, mean length) per avoid set."""
    net = load_run(run_path).model.net
    torch.manual_seed(0)   # the sampled actions
    rows = []
    for avoid in AVOID_SETS:
        seq = ReachAvoid((Step(0, 1, letters("a"), letters(*avoid)),), ())
        env = make_sequence_vec("letterworld", 1, seed=7, curriculum="adaptive").envs[0]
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run", help="a seq run directory on LetterWorld")
    parser.add_argument("--episodes", type=int, default=300)
    args = parser.parse_args()
    print("| reach a, avoid | stepped on c or d | success | mean length |")
    print("|---|---:|---:|---:|")
    for avoid, touched, won, length in probe(args.run, args.episodes):
        shown = "{" + ", ".join(avoid) + "}"
        print(f"| {shown} | {touched:.2f} | {won:.2f} | {length:.1f} |")


if __name__ == "__main__":
    main()
