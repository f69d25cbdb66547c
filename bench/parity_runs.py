"""The parity runs of issue 7: a job queue of ``ltlrl train``/``pretrain`` processes that made
``results/parity/`` before the experiment files held those runs as trials, kept for the ones
no experiment file holds (the independent-stream protocol, the 2M-frame pretraining, seeds
4-6). New runs belong in experiment files (``ltlrl sweep``, docs/sweeps.md); the comparison
with the authors' curves is bench/parity.py.

    .venv/bin/python bench/parity_runs.py run [--workers 2] [--only SUBSTRING ...]
    .venv/bin/python bench/parity_runs.py status
    .venv/bin/python bench/parity_runs.py maps      # how far apart each run's map's letters are

``run`` works through ``JOBS`` in order, ``--workers`` trainings at a time (one torch thread
each), and is idempotent: a finished job is skipped, an interrupted one resumes from its
checkpoint under ``runs/parity/``, and a job whose pretrained LTL module is not there yet waits
for it. It copies each job's small results (``log.csv``, ``config.json``, evaluation JSON) to
``results/parity/<job>/``, which is committed, so ``bench/parity.py report`` can rebuild the
comparison anywhere.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from parity import EVAL_EPISODES, EVAL_SPLITS, RESULTS, ROOT, read_log  # noqa: E402

from ltlrl.experiments.portable import committed_text  # noqa: E402

RUNS = ROOT / "runs" / "parity"
LTLRL = str(Path(sys.executable).with_name("ltlrl"))
SEEDS = (1, 2, 3)



@dataclass(frozen=True)
class Job:
    """One training run of a paper preset."""

    env: str
    tasks: str
    method: str
    seed: int
    frames: int
    pretrained_from: str | None = None   # the job whose ltl_module.pt this one starts from
    variant: str = ""                    # an ablation's name (part of the job's name)
    extra: tuple[str, ...] = ()          # the ablation's extra ``ltlrl`` arguments

    @property
    def name(self) -> str:
        variant = f"-{self.variant}" if self.variant else ""
        return f"{self.env}-{self.tasks}-{self.method}{variant}-s{self.seed}"

    @property
    def out(self) -> Path:
        return RUNS / self.name

    def command(self) -> list[str]:
        """The ``ltlrl`` command line that trains (or resumes) this job."""
        verb = "pretrain" if self.env == "bootcamp" else "train"
        cmd = [LTLRL, verb, "--tasks", self.tasks, "--method", self.method,
               "--frames", str(self.frames), "--seed", str(self.seed), "--out", str(self.out),
               "--no-progress", "--no-tensorboard"]
        if verb == "train":
            cmd[2:2] = ["--env", self.env]
        if self.pretrained_from:
            cmd += ["--pretrained", str(RUNS / self.pretrained_from / "ltl_module.pt")]
        cmd += list(self.extra)
        if (self.out / "checkpoint.pt").exists():
            cmd.append("--resume")
        return cmd

    def finished(self) -> bool:
        """Whether this machine holds the trained model (under ``runs/``)."""
        return (self.out / "model.pt").exists()

    def recorded(self) -> bool:
        """Whether the committed results hold the job's whole training log."""
        rows = read_log(RESULTS / self.name / "log.csv")
        return bool(rows) and rows[-1]["frames"] >= self.frames

    def ready(self) -> bool:
        return (
            self.pretrained_from is None or (RUNS / self.pretrained_from / "ltl_module.pt").exists()
        )


# Section 2 of issue 7, by ablation. "indep-seqmaps": the preset before the last two fixes,
# independent task streams per env and maps from the sequential-placement generator (these two
# runs were started with the code of that time and resumed as it; they stop at 1.1M frames).
INDEPENDENT = ("--task-streams", "independent")
# Until 2026-12-15 the encoders nested n-ary &/| to the right; the authors' code nests them to
# the left (docs/fidelity.md). The runs of that time are kept as the "right-nesting" ablation;
# every ablation before it (indep-seqmaps, 2m-pretraining) is right-nested too.
RIGHT = ("--model", "nesting=right")


def _right_nested() -> list[Job]:
    """The runs of the presets as they were before n-ary operators nested to the left."""
    v = "right-nesting"
    jobs = [Job("letterworld", "avoidance", "gnn", s, 1_100_000, variant="indep-seqmaps",
                extra=INDEPENDENT + RIGHT) for s in (1, 2)]
    jobs += [Job("letterworld", "avoidance", "gnn", s, 2_000_000, variant=v, extra=RIGHT)
             for s in SEEDS]
    jobs += [Job("bootcamp", "avoidance", "gnn", s, 300_000, variant=v, extra=RIGHT) for s in SEEDS]
    jobs += [Job("letterworld", "avoidance", "gnn-pre", s, 600_000,
                 f"bootcamp-avoidance-gnn-{v}-s{s}", variant=v, extra=RIGHT) for s in SEEDS]
    # does a longer pretraining (the authors ran 10M frames) give a better LTL module?
    jobs += [Job("bootcamp", "avoidance", "gnn", 1, 2_000_000, variant="2m", extra=RIGHT),
             Job("letterworld", "avoidance", "gnn-pre", 1, 600_000, "bootcamp-avoidance-gnn-2m-s1",
                 variant="2m-pretraining", extra=RIGHT)]
    jobs += [Job("letterworld", "partially-ordered", "gnn", s, 1_100_000, variant=v, extra=RIGHT)
             for s in SEEDS]
    return jobs


def _jobs() -> list[Job]:
    """Every parity run, in the order they are worth running."""
    jobs = _right_nested()
    gnn = [Job("letterworld", "avoidance", "gnn", s, 2_000_000) for s in (*SEEDS, 4, 5, 6)]
    jobs.append(gnn[0])
    for s in SEEDS:
        jobs += [Job("bootcamp", "avoidance", "gnn", s, 300_000),
                 Job("letterworld", "avoidance", "gnn-pre", s, 600_000,
                     f"bootcamp-avoidance-gnn-s{s}")]
    jobs += gnn[1:3]
    jobs += [Job("letterworld", "avoidance", "myopic", s, 1_100_000) for s in SEEDS]
    jobs += [Job("letterworld", "partially-ordered", "gnn", s, 1_100_000) for s in SEEDS]
    # the LTL module that ships for Partially-Ordered tasks (Figure 7's 0.5M point on the way)
    jobs.append(Job("bootcamp", "partially-ordered", "gnn", 1, 1_000_000))
    # GNN_prog^pre's 0.5M point spreads wide over seeds (0.32-0.48 on seeds 1-3): three more
    for s in (4, 5, 6):
        jobs += [Job("bootcamp", "avoidance", "gnn", s, 300_000),
                 Job("letterworld", "avoidance", "gnn-pre", s, 600_000,
                     f"bootcamp-avoidance-gnn-s{s}")]
    jobs += gnn[3:]  # more seeds for the GNN_prog curve, whose spread over maps is wide
    return jobs  # the door world and GRU_prog come from the sweeps (SWEEP_RESULTS)


JOBS = _jobs()
# --------------------------------------------------------------------------- running


def sync(job: Job) -> None:
    """Copy the job's small results to ``results/parity/<job>/`` (atomically per file), the
    config without machine paths."""
    for name in ("log.csv", "config.json"):
        src = job.out / name
        if src.exists():
            (RESULTS / job.name).mkdir(parents=True, exist_ok=True)
            _write(RESULTS / job.name / name, committed_text(name, src.read_text()))


def evaluate(job: Job) -> None:
    """Table-1 evaluations of a finished LetterWorld job: each split, on the training map and
    on fresh maps; one JSON file each in ``results/parity/<job>/``."""
    if job.env != "letterworld":
        return
    for split in EVAL_SPLITS:
        for maps in ("train", "fresh"):
            target = RESULTS / job.name / f"eval-{split}-{maps}.json"
            if target.exists():
                continue
            # the run named from the root, so the committed JSON holds no machine path
            out = subprocess.run([LTLRL, "evaluate", str(job.out.relative_to(ROOT)), "--tasks",
                                  split, "--maps", maps, "--episodes", str(EVAL_EPISODES),
                                  "--seed", "2024", "--json"],
                                 capture_output=True, text=True, check=True, cwd=ROOT).stdout
            _write(target, out)
    evaluate_random(job)


def evaluate_random(job: Job) -> None:
    """The random policy on the job's maps and splits (``eval-random-*.json``), for reference."""
    from ltlrl.evaluation import evaluate as play
    from ltlrl.evaluation import random_run
    from ltlrl.training import load_run
    run = None
    for split in EVAL_SPLITS:
        for maps in ("train", "fresh"):
            target = RESULTS / job.name / f"eval-random-{split}-{maps}.json"
            if target.exists():
                continue
            run = run or random_run(load_run(job.out))
            stats = play(run, split, episodes=EVAL_EPISODES, seed=2024, maps=maps)
            _write(target, json.dumps({"tasks": split, "maps": maps,
                                       "per_run": {"random policy": stats.summary()}}, indent=2))


def _write(target: Path, text: str) -> None:
    """Write ``text`` to ``target`` atomically."""
    tmp = target.with_name(f".{target.name}.tmp")
    tmp.write_text(text)
    tmp.replace(target)


def run(workers: int, only: list[str]) -> None:
    """Train (then evaluate) every selected job, ``workers`` processes at a time; resumable and
    idempotent, and safe to restart while trainings it started are still running."""
    todo = [j for j in JOBS if not only or any(o in j.name for o in only)]
    RUNS.mkdir(parents=True, exist_ok=True)
    active: dict[str, tuple[Job, subprocess.Popen]] = {}
    failed: set[str] = set()
    while True:
        for name, (job, proc) in list(active.items()):
            if proc.poll() is not None:
                del active[name]
                sync(job)
                if proc.returncode:
                    failed.add(name)
                    print(f"FAILED {name} (exit {proc.returncode}); see {job.out}.out", flush=True)
                else:
                    print(f"finished a step of {name}", flush=True)
        elsewhere = [j for j in todo if j.name not in active and _running_elsewhere(j)]
        pending = [j for j in todo if j.name not in active and j not in elsewhere
                   and j.name not in failed and not _done(j, todo)]
        ready = [j for j in pending if j.finished() or j.ready()]
        for job in ready[:max(0, workers - len(active) - len(elsewhere))]:
            cmd = job.command() if not job.finished() else \
                [sys.executable, __file__, "evaluate", job.name]
            log = open(f"{job.out}.out", "a")
            active[job.name] = (job, subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT))
            print(f"started {job.name}: {' '.join(cmd[1:])}", flush=True)
        if not active and not elsewhere and not ready:
            break
        time.sleep(20)
        for job in [*(j for j, _ in active.values()), *elsewhere]:
            sync(job)
    print(f"done; failed: {sorted(failed) or 'none'}")


def _running_elsewhere(job: Job) -> bool:
    """Whether another process is training or evaluating this job (its ``--out``, or this
    script's ``evaluate`` of it, on a command line)."""
    needles = (f"--out\0{job.out}\0".encode(), f"parity.py\0evaluate\0{job.name}\0".encode())
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            text = cmdline.read_bytes()
            if any(needle in text for needle in needles):
                return True
        except OSError:
            continue
    return False


def _done(job: Job, todo: list[Job]) -> bool:
    """Nothing left to do for ``job``: its results are committed (log and evaluations) and, if
    an unfinished job starts from its LTL module, that module is on this machine (a fresh
    checkout has results but no ``runs/``: such a pretraining is run again, same seed)."""
    if not (job.recorded() and _evaluated(job)):
        return False
    needed = any(
        j.pretrained_from == job.name and not (j.recorded() and _evaluated(j)) for j in todo
    )
    return not needed or (job.out / "ltl_module.pt").exists()


def _evaluated(job: Job) -> bool:
    return job.env != "letterworld" or all(
        (RESULTS / job.name / f"eval-{s}-{m}.json").exists()
        for s in EVAL_SPLITS
        for m in ("train", "fresh")
    )


def status() -> None:
    """One line per job: finished, frames so far, or not started."""
    for job in JOBS:
        rows = read_log(RESULTS / job.name / "log.csv")
        frames = int(rows[-1]["frames"]) if rows else 0
        state = "finished" if job.recorded() else (f"{frames:,} frames" if rows else "not started")
        print(f"{job.name:45s} {state}")


def letter_paths(grid) -> float:
    """Mean shortest path (moves through empty squares, ending on the letter) from each letter
    square to every other letter square of a LetterWorld map: how far apart the goals are."""
    from collections import deque
    n = grid.shape[0]
    letters = [(r, c) for r in range(n) for c in range(n) if grid[r, c] >= 0]
    lengths = []
    for src in letters:
        dist, queue = {src: 0}, deque([src])
        while queue:
            r, c = queue.popleft()
            if grid[r, c] >= 0 and (r, c) != src:
                lengths.append(dist[(r, c)])
                continue
            for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                nxt = ((r + dr) % n, (c + dc) % n)
                if nxt not in dist:
                    dist[nxt] = dist[(r, c)] + 1
                    queue.append(nxt)
    return sum(lengths) / len(lengths)


def map_report() -> None:
    """Each LetterWorld job's training map (from its checkpoint): mean letter-to-letter path,
    beside the mean and spread over 300 uniform maps."""
    import pickle
    import statistics

    import numpy as np

    from ltlrl.envs.letterworld import uniform_map
    from ltlrl.training import checkpoint as ckpt
    rng = np.random.default_rng(0)
    ref = [letter_paths(uniform_map(rng, 7, 12, 2)) for _ in range(300)]
    print(f"uniform maps: {statistics.mean(ref):.2f} ± {statistics.stdev(ref):.2f}")
    for job in JOBS:
        saved = job.out / "checkpoint.pt"
        if job.env == "letterworld" and saved.exists():
            grid = pickle.loads(ckpt.load_checkpoint(saved)["envs"]).maps()[0]
            print(f"{job.name:48s} {letter_paths(grid):.2f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="train the parity runs (resumable)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument(
        "--only", nargs="*", default=[], help="run only jobs whose name contains one of these"
    )
    sub.add_parser("status", help="where each job stands")
    sub.add_parser("maps", help="how far apart the letters of each run's map are")
    e = sub.add_parser("evaluate", help="evaluate one finished job (the run command does this)")
    e.add_argument("job")
    args = parser.parse_args(argv)
    if args.command == "run":
        run(args.workers, args.only)
    elif args.command == "status":
        status()
    elif args.command == "maps":
        map_report()
    else:
        job = next(j for j in JOBS if j.name == args.job)
        evaluate(job)
        sync(job)
    return 0


if __name__ == "__main__":
    sys.exit(main())
