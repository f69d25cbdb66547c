"""Where one PPO update's time goes, per method, on LetterWorld (torch.profiler).

    .venv/bin/python bench/update_profile.py [--methods gnn seq] [--maps fresh] [--rows 12]

Builds each method's paper-preset trainer (``harness.Bench``), runs one warm-up cycle, collects
one rollout and profiles one PPO update over it. Prints the update's time per minibatch, the
share of the convolutions (forward and backward) and of the matrix products, and the top ops by
self CPU time. Used for docs/performance.md's "the sequence agent against GNN_prog".
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import Bench, R, ppo_update  # noqa: E402
from torch.profiler import ProfilerActivity, profile  # noqa: E402

CONV = ("aten::convolution_backward", "aten::mkldnn_convolution")
MATMUL = ("aten::mm", "aten::addmm")


def profile_update(method: str, maps: str | None) -> tuple[float, int, object]:
    """(seconds of one profiled update, its minibatches, the profiler's key averages)."""
    bench = Bench.build(method, 1, maps=maps)
    bench.cycle()
    bench.model.eval()
    batch = R.collect_rollout(bench.model, bench.live, bench.cfg.steps_per_env, bench.cfg.ppo,
                              R.new_stats())
    bench.model.train()
    ppo = bench.cfg.ppo
    minibatches = ppo.epochs * -(-ppo.steps_per_update // ppo.minibatch_size)
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        start = time.perf_counter()
        ppo_update(bench.evaluate, bench.params, bench.optimizer, batch, ppo, bench.rng)
        seconds = time.perf_counter() - start
    bench.close()
    return seconds, minibatches, prof.key_averages()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", default=["gnn", "seq"])
    parser.add_argument("--maps", choices=["fixed", "fresh"], default="fresh")
    parser.add_argument("--rows", type=int, default=12)
    args = parser.parse_args()
    for method in args.methods:
        seconds, minibatches, events = profile_update(method, args.maps)
        total = sum(e.self_cpu_time_total for e in events)
        share = {name: sum(e.self_cpu_time_total for e in events if e.key in keys) / total
                 for name, keys in (("convolutions", CONV), ("matrix products", MATMUL))}
        print(f"{method} ({args.maps} maps): one update {seconds:.2f} s, {minibatches} "
              f"minibatches, {1000 * seconds / minibatches:.1f} ms each (profiler on); "
              + ", ".join(f"{k} {v:.0%}" for k, v in share.items())
              + f" (together {sum(share.values()):.0%}) of self CPU time")
        print(events.table(sort_by="self_cpu_time_total", row_limit=args.rows))


if __name__ == "__main__":
    main()
