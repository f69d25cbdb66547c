"""How a local sweep scales with its cores: aggregate training frames/s of N trials at once,
as a ratio to one trial alone (issue 8 §2 asks for >= 1.7 with 2 trials on 2 cores).

    .venv/bin/python bench/sweep_scaling.py [--method gnn] [--frames 61440] [--trials 2]
                                            [--write]

Runs ``ltlrl sweep`` (local Ray) twice in fresh folders: one trial with ``--cpus 1``, then
``--trials`` trials (seeds 1..N of the same method) with ``--cpus N``. Each trial's frames/s is
read from its ``log.csv`` (the per-update ``time`` column, the first ``--warmup`` updates
dropped), so Ray's start-up and the trials' imports do not count; the N trials run side by
side from start to end, so their frames/s add up to the sweep's. ``--write`` puts the table in
docs/performance.md (section ``sweep-scaling``). Only meaningful on an otherwise idle machine:
the load average before the runs is printed beside the numbers.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from report import publish  # noqa: E402

from ltlrl.experiments.files import load_experiment  # noqa: E402
from ltlrl.experiments.sweep import RayExecutor, run_sweep  # noqa: E402

EXPERIMENT = """
description = "bench/sweep_scaling.py"
env = "letterworld"
tasks = ["avoidance"]
methods = ["{method}"]
seeds = {seeds}
frames = {frames}
"""


def trial_fps(log: Path, warmup: int) -> float:
    """Frames per wall-clock second of a trial's updates after the first ``warmup``."""
    with open(log, newline="") as handle:
        rows = list(csv.DictReader(handle))[warmup:]
    if len(rows) < 2:
        raise SystemExit(f"{log}: fewer than 2 updates after the {warmup} warm-up ones; "
                         "raise --frames")
    per_update = int(rows[1]["frames"]) - int(rows[0]["frames"])
    return per_update * len(rows) / sum(float(r["time"]) for r in rows)


def sweep_fps(method: str, frames: int, trials: int, warmup: int) -> list[float]:
    """Run ``trials`` seeds of ``method`` at once in a fresh folder; each one's frames/s."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scaling.toml"
        path.write_text(EXPERIMENT.format(method=method, seeds=trials, frames=frames))
        experiment = load_experiment(path)
        summary = run_sweep(experiment, RayExecutor(num_cpus=trials), root=tmp, progress=False,
                            write=lambda line: None)
        if summary.failed:
            raise SystemExit(f"a trial failed: {summary.failed}")
        return [trial_fps(Path(tmp) / "results" / experiment.name / name / "log.csv", warmup)
                for name in summary.finished]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="gnn")
    parser.add_argument("--frames", type=int, default=61_440, help="frames per trial")
    parser.add_argument("--trials", type=int, default=2, help="trials at once (= cores used)")
    parser.add_argument("--warmup", type=int, default=3, help="first updates not counted")
    parser.add_argument("--write", action="store_true", help="update docs/performance.md")
    args = parser.parse_args(argv)
    load = os.getloadavg()[0]
    alone = sweep_fps(args.method, args.frames, 1, args.warmup)[0]
    side = sweep_fps(args.method, args.frames, args.trials, args.warmup)
    ratio = sum(side) / alone
    text = "\n".join([
        f"LetterWorld Avoidance, `{args.method}` (paper preset), {args.frames:,} frames per "
        f"trial, the first {args.warmup} updates not counted; load average {load:.1f} before "
        f"the runs, {os.cpu_count()} cores. Command: `.venv/bin/python bench/sweep_scaling.py "
        f"--method {args.method} --frames {args.frames} --trials {args.trials} "
        f"--warmup {args.warmup}`.", "",
        "| sweep | trials at once | frames/s per trial | frames/s in all | ratio to one alone |",
        "|---|---:|---|---:|---:|",
        f"| one trial, `--cpus 1` | 1 | {alone:,.0f} | {alone:,.0f} | 1.00 |",
        f"| {args.trials} trials, `--cpus {args.trials}` | {args.trials} | "
        f"{', '.join(f'{f:,.0f}' for f in side)} | {sum(side):,.0f} | {ratio:.2f} |"])
    publish("sweep-scaling", "Sweep scaling", text, args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
