"""The padded-last GRU/LSTM preset with this project's layer kernels against ``torch.nn``'s, in
PPO training on LetterWorld (rollout + update), timed alternately in one process.

    .venv/bin/python bench/rnn_kernels.py [--method gru|lstm] [--updates 3]

Prints the frames/s of each and their ratio (the machine is shared: compare ratios).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import Bench  # noqa: E402

import ltlrl.agents.encoders as encoders  # noqa: E402

KERNELS = {"ltlrl": encoders.bidirectional_outputs, "torch.nn": lambda rnn, x: rnn(x)[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="gru", choices=("gru", "lstm"))
    parser.add_argument("--updates", type=int, default=3)
    args = parser.parse_args()
    bench = Bench.build(args.method, out="/tmp/rnn-kernels")
    fps: dict[str, list[float]] = {name: [] for name in KERNELS}
    try:
        for _ in range(args.updates):
            for name, kernel in KERNELS.items():
                encoders.bidirectional_outputs = kernel
                rollout, update = bench.cycle()
                fps[name].append(bench.frames_per_update / (rollout + update))
    finally:
        bench.close()
    for name, values in fps.items():
        print(
            f"{name:9s} {statistics.median(values):7.0f} frames/s  ({', '.join(f'{v:.0f}' for v in values)})"
        )
    print(
        f"ratio ltlrl / torch.nn: {statistics.median(fps['ltlrl']) / statistics.median(fps['torch.nn']):.2f}"
    )


if __name__ == "__main__":
    main()
