"""The padded-last GRU/LSTM preset with this project's layer kernels against ``torch.nn``'s, in
PPO training on LetterWorld (rollout + update), timed alternately in one process.

    .venv/bin/python bench/rnn_kernels.py [--method gru|lstm] [--updates 3]

Prints the frames/s of each and their ratio (the machine is shared: compare ratios).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import ltlrl.agents.encoders as encoders  # noqa: E402
from ltlrl.agents.ppo import ppo_update  # noqa: E402
from ltlrl.training import make_config  # noqa: E402

try:  # the trainer's pieces since issue 9; older checkouts (--json baselines) had them in trainer
    from ltlrl.training import factories as F
    from ltlrl.training import rollout as R
except ImportError:
    from ltlrl.training import trainer as F
    R = F

KERNELS = {"ltlrl": encoders.bidirectional_outputs, "torch.nn": lambda rnn, x: rnn(x)[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="gru", choices=("gru", "lstm"))
    parser.add_argument("--updates", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg = make_config("letterworld", "avoidance", args.method, frames=10**9, out="/tmp/rnn-kernels",
                      progress_bar=False, tensorboard=False)
    rng = F.seed_everything(cfg.seed)
    envs = F.make_envs(cfg, cfg.seed)
    model = F.make_model(cfg, envs)
    live = R.fresh_live(envs, model, cfg.num_envs, cfg.seed)
    params = [p for p in model.parameters() if p.requires_grad]
    optimizer = F.make_optimizer(params, cfg.ppo)
    evaluate, settings = R.evaluate_fn(model), cfg.ppo
    fps: dict[str, list[float]] = {name: [] for name in KERNELS}
    for _ in range(args.updates):
        for name, kernel in KERNELS.items():
            encoders.bidirectional_outputs = kernel
            stats: dict[str, list] = {"return": [], "disc": [], "len": [], "sat": []}
            start = time.perf_counter()
            model.eval()
            rollout = R.collect_rollout(model, live, cfg.steps_per_env, cfg.ppo, stats)
            model.train()
            model.start_update(rollout.obs)
            ppo_update(evaluate, params, optimizer, rollout, settings, rng)
            model.clear_cache()
            fps[name].append(cfg.ppo.steps_per_update / (time.perf_counter() - start))
    for name, values in fps.items():
        print(
            f"{name:9s} {statistics.median(values):7.0f} frames/s  ({', '.join(f'{v:.0f}' for v in values)})"
        )
    print(
        f"ratio ltlrl / torch.nn: {statistics.median(fps['ltlrl']) / statistics.median(fps['torch.nn']):.2f}"
    )


if __name__ == "__main__":
    main()
