"""``ltlrl demo``: the short end-to-end demonstration (pretrain, train, evaluate, plot)."""

from __future__ import annotations

import argparse
from typing import Any

from ..demo import DemoConfig, run_demo
from ..fielddocs import field_docs

DESCRIPTION = ("The short end-to-end demonstration: pretrain a GNN on LTLBootcamp, train "
               "GNN_prog^pre on LetterWorld, evaluate it beside a random policy on i.i.d., deeper "
               "and wider tasks, write the tables to OUT/results.md and the curve to "
               "OUT/curves.png.")


def register(sub: argparse._SubParsersAction) -> None:
    defaults, docs = DemoConfig(), field_docs(DemoConfig)
    p = sub.add_parser("demo", help="short end-to-end demonstration", description=DESCRIPTION)

    def option(name: str, **kwargs: Any) -> None:
        default = getattr(defaults, name)
        shown = f"{default:,}" if isinstance(default, int) else default
        p.add_argument("--" + name.replace("_", "-"), default=default,
                       help=f"{docs[name]} (default: {shown})", **kwargs)
    option("out")
    option("tasks", choices=("avoidance", "partially-ordered"))
    for name in ("pretrain_frames", "train_frames", "episodes", "seed"):
        option(name, type=int)
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    run_demo(DemoConfig(out=args.out, tasks=args.tasks, pretrain_frames=args.pretrain_frames,
                        train_frames=args.train_frames, episodes=args.episodes, seed=args.seed,
                        progress_bar=not args.no_progress))
    return 0
