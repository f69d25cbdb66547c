"""What running trials through ``ltlrl sweep`` on Ray costs beyond the training itself.

    .venv/bin/python bench/sweep_overhead.py [--frames 8192] [--write]

Measures, in one process: ``ray.init`` (local, 1 CPU), the first task's latency (a worker
process starts), a warm task's latency, the cost of one progress post (a trial makes one per
update), and the same small LetterWorld trial run by ``execute_trial`` in this process and as a
Ray task, twice (fresh folders each): the differences are the per-trial overheads. ``--write``
puts the numbers in docs/performance.md (section ``sweep-overhead``), with the load average:
the numbers mean little on a machine busy with other work.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from report import publish  # noqa: E402

from ltlrl.experiments.events import Board, Event  # noqa: E402
from ltlrl.experiments.files import Trial  # noqa: E402
from ltlrl.experiments.sweep import _ActorBoard, execute_trial  # noqa: E402


def trial(frames: int) -> Trial:
    return Trial(name="letterworld-avoidance-myopic-s1", env="letterworld", tasks="avoidance",
                 method="myopic", seed=1, frames=frames)


def timed(fn, *args) -> float:
    start = time.perf_counter()
    fn(*args)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=8192, help="frames of the compared trial")
    parser.add_argument("--posts", type=int, default=2000)
    parser.add_argument("--write", action="store_true", help="update docs/performance.md")
    args = parser.parse_args(argv)
    import ray

    load = os.getloadavg()[0]
    start = time.perf_counter()
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    init = time.perf_counter() - start
    noop = ray.remote(num_cpus=1)(lambda: None)
    first = timed(lambda: ray.get(noop.remote()))
    warm = timed(lambda: ray.get(noop.remote()))
    board = ray.remote(num_cpus=0)(Board).remote()

    @ray.remote(num_cpus=1)
    def post_cost(target, n):
        begin = time.perf_counter()
        for i in range(n):
            target.post(Event.now("frames", "x", i))
        return (time.perf_counter() - begin) / n

    post = ray.get(post_cost.remote(_ActorBoard(board), args.posts))
    task = ray.remote(num_cpus=1)(execute_trial)
    with tempfile.TemporaryDirectory() as tmp:
        local = timed(execute_trial, trial(args.frames), f"{tmp}/local", None,
                      Board(lambda event: None))
        remote = [timed(lambda: ray.get(task.remote(trial(args.frames), f"{tmp}/ray{i}", None,
                                                    _ActorBoard(board)))) for i in range(2)]
    ray.shutdown()
    rows = [("`ray.init` (local, 1 CPU)", f"{init:.1f} s"),
            ("first task (a worker starts)", f"{first:.1f} s"),
            ("warm task round trip", f"{warm * 1e3:.1f} ms"),
            ("one progress post (one per update)", f"{post * 1e6:.0f} µs"),
            (f"myopic trial, {args.frames:,} frames, in process", f"{local:.1f} s"),
            ("the same trial as a Ray task, the worker's first (imports torch, ltlrl)",
             f"{remote[0]:.1f} s"),
            ("the same trial as a Ray task, the worker's second", f"{remote[1]:.1f} s")]
    text = "\n".join([f"Load average when measured: {load:.1f} (on {os.cpu_count()} cores).", "",
                      "| what | time |", "|---|---:|"] + [f"| {a} | {b} |" for a, b in rows])
    publish("sweep-overhead", "Sweep overhead", text, args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
