"""Where one training cycle's time goes: a torch profile of a rollout and a PPO update.

    .venv/bin/python bench/op_profile.py [--method gnn] [--rows 25] [--warmup 2]
                                      [--sort self_cpu_time_total]

Builds the paper-preset LetterWorld Avoidance trainer of ``--method`` the way ``ltlrl train``
does (``harness.Bench``), runs ``--warmup`` cycles, times three more by this process's CPU
time, then profiles one: the split between rollout and update, and the ``--rows`` costliest
torch operators. The per-operator figures quoted in docs/performance.md come from this script.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import Bench  # noqa: E402

TIMED_CYCLES = 3


def profile_cycle(method: str, warmup: int, rows: int, sort: str) -> str:
    """The CPU-time split of a cycle and the operator table of one profiled cycle."""
    from torch.profiler import ProfilerActivity, profile

    bench = Bench.build(method)
    try:
        for _ in range(warmup):
            bench.cycle()
        times = [bench.cycle(time.process_time) for _ in range(TIMED_CYCLES)]
        rollout = sum(t[0] for t in times) / TIMED_CYCLES
        update = sum(t[1] for t in times) / TIMED_CYCLES
        with profile(activities=[ProfilerActivity.CPU]) as prof:
            bench.cycle()
        frames = bench.frames_per_update
    finally:
        bench.close()
    head = (f"{method}: rollout {rollout * 1e3:.0f} ms, update {update * 1e3:.0f} ms of CPU time "
            f"per {frames:,} frames ({frames / (rollout + update):,.0f} frames per CPU second, "
            f"mean of {TIMED_CYCLES} cycles after {warmup} warm-up ones)")
    averages = prof.key_averages()
    aten = sum(e.count for e in averages if e.key.startswith("aten::"))
    minibatches = bench.cfg.ppo.epochs * -(-frames // bench.cfg.ppo.minibatch_size)
    head += (f"\n{aten:,} ATen operator calls in the profiled cycle, {aten / minibatches:,.0f} "
             f"per PPO minibatch ({minibatches} minibatches, rollout included)")
    return head + "\n" + averages.table(sort_by=sort, row_limit=rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="gnn")
    parser.add_argument("--rows", type=int, default=25, help="operators listed")
    parser.add_argument("--warmup", type=int, default=2, help="cycles before timing")
    parser.add_argument("--sort", default="self_cpu_time_total",
                        help="a torch.profiler key_averages column")
    args = parser.parse_args(argv)
    print(profile_cycle(args.method, args.warmup, args.rows, args.sort))
    return 0


if __name__ == "__main__":
    sys.exit(main())
