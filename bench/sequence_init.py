"""How far apart a fresh `seq` agent's sequence encoder puts tasks at the start: the mean,
over embedding dimensions, of the standard deviation across the 132 LetterWorld "reach p,
avoid q" sequences of the encoder's output, per seed, for each ``ModelConfig.set_init``.

docs/models.md quotes it (unit rows 0.008-0.011, embedding 0.033-0.034, seeds 1-3).

    .venv/bin/python bench/sequence_init.py [--seeds 1 2 3]
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np
import torch
from avoid_probe import letters

from ltlcore.automata.reach_avoid import ReachAvoid, Step
from ltlrl.training import make_config
from ltlrl.training.factories import make_envs, make_model

INITS = ("unit-rows", "embedding")


def stage_one_spread(model_options: dict[str, Any], seed: int) -> tuple[float, torch.Tensor]:
    """The spread for a seq agent built with ``model_options`` under ``seed``, and its set
    encoder's first weight."""
    torch.manual_seed(seed)
    cfg = make_config("letterworld", "avoidance", "seq", seed=seed, model=model_options,
                      env_kwargs={"map_mode": "fresh"})
    envs = make_envs(cfg, seed)
    net: Any = make_model(cfg, envs).net
    env = envs.envs[0]
    abc = env.propositions
    seqs = [ReachAvoid((Step(0, 1, letters(p), letters(q)),), ()) for p in abc for q in abc
            if p != q]
    x = torch.as_tensor(np.stack([env.layout.encode(s.prefix, None, env.propositions)
                                  for s in seqs]))
    with torch.no_grad():
        spread = float(net.ltl_module(x).std(0).mean())
    envs.close()
    return spread, net.ltl_module.sets.phi[0].weight.detach().clone()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    args = ap.parse_args()
    print("| set_init | " + " | ".join(f"seed {s}" for s in args.seeds) + " |")
    print("|---|" + "---:|" * len(args.seeds))
    for init in INITS:
        cells = [f"{stage_one_spread({'set_init': init}, s)[0]:.4f}" for s in args.seeds]
        print(f"| {init} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
