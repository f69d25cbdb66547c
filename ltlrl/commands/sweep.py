"""``ltlrl sweep EXPERIMENT.toml``: run an experiment's trials on Ray (or ``--status``)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import UserError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run every trial of an experiment file (resumable, on Ray)",
                       description="Run every trial of an experiment file, in parallel on Ray "
                                   "or one after another; run it again to resume (--status "
                                   "lists the trials' states).")
    p.add_argument("experiment", help="experiment file, e.g. experiments/fig3.toml")
    p.add_argument("--scale", help="apply the file's [scales.NAME] table (e.g. local, smoke; "
                                   "default: none, the file as written)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key of the file, dotted for tables, value as JSON "
                        "(e.g. --set frames=20000 --set evaluation.episodes=10); repeatable "
                        "(default: none)")
    p.add_argument("--status", action="store_true", help="list every trial's state and exit")
    p.add_argument("--executor", choices=("ray", "local"), default="ray",
                   help="ray (default): trials in parallel on Ray; local: one after another "
                        "in this process, without Ray")
    p.add_argument("--address", help="join this Ray cluster (e.g. auto or HOST:6379) instead of "
                                     "starting a local Ray (default: a local Ray)")
    p.add_argument("--cpus", type=int, help="local Ray: trials at a time (default: every core)")
    p.add_argument("--root", default=".", help="folder holding runs/ and results/ (default: .)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar, only lines")
    p.add_argument("--adopt", action="append", default=[], metavar="DIR",
                   help="before training, adopt finished runs in DIR/<trial name>/ whose "
                        "settings equal a pending trial's, or another sweep's recorded results "
                        "of the same trial (copied; docs/sweeps.md); repeatable (default: "
                        "none)")
    p.add_argument("--only", action="append", default=[], metavar="PATTERN",
                   help="run (or list) only the trials whose names match this shell pattern, "
                        "e.g. '*-gru-s[12]', with the pretrainings they need; the experiment "
                        "itself is unchanged; repeatable (default: every trial)")
    p.set_defaults(func=run)


def parse_sets(items: list[str]) -> dict:
    """``a.b=VALUE`` strings → nested dict (values parsed as JSON, else kept as strings)."""
    out: dict = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UserError(f"--set expects KEY=VALUE, got {item!r}")
        try:
            parsed = json.loads(value)
        except json.JSONDecodeError:
            parsed = value
        *tables, last = key.split(".")
        node = out
        for table in tables:
            node = node.setdefault(table, {})
        node[last] = parsed
    return out


def run(args: argparse.Namespace) -> int:
    from ..experiments.files import load_experiment
    from ..experiments.sweep import (
        Executor,
        LocalExecutor,
        RayExecutor,
        format_status,
        run_sweep,
        sweep_status,
    )

    experiment = load_experiment(args.experiment, args.scale, parse_sets(args.set))
    if args.status:
        print(format_status(experiment, sweep_status(experiment, args.root, args.only),
                            args.root))
        return 0
    if args.cpus is not None and args.cpus <= 0:
        raise UserError(f"--cpus must be positive, got {args.cpus}")
    executor: Executor
    if args.executor == "local":
        executor = LocalExecutor()
    else:
        executor = RayExecutor(address=args.address, num_cpus=args.cpus)
    for folder in args.adopt:
        if not Path(folder).is_dir():
            raise UserError(f"--adopt {folder}: no such folder")
    summary = run_sweep(experiment, executor, root=args.root, progress=not args.no_progress,
                        adopt=args.adopt, only=args.only)
    print(f"{experiment.name}: {len(summary.finished)} finished, {len(summary.skipped)} "
          f"already done, {len(summary.failed)} failed"
          + (f" ({', '.join(summary.failed)})" if summary.failed else ""))
    return 1 if summary.failed else 0
