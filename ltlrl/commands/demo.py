"""``ltlrl demo``: the short end-to-end demonstration (pretrain, train, evaluate, plot)."""

from __future__ import annotations

import argparse

from ..demo import DemoConfig, run_demo


def register(sub: argparse._SubParsersAction) -> None:
    defaults = DemoConfig()
    p = sub.add_parser("demo", help="short end-to-end demonstration", description=__doc__)
    p.add_argument("--out", default=defaults.out, help=f"output folder (default {defaults.out})")
    p.add_argument("--tasks", default=defaults.tasks, choices=("avoidance", "partially-ordered"))
    p.add_argument("--pretrain-frames", type=int, default=defaults.pretrain_frames)
    p.add_argument("--train-frames", type=int, default=defaults.train_frames)
    p.add_argument("--episodes", type=int, default=defaults.episodes)
    p.add_argument("--seed", type=int, default=defaults.seed)
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    run_demo(DemoConfig(out=args.out, tasks=args.tasks, pretrain_frames=args.pretrain_frames,
                        train_frames=args.train_frames, episodes=args.episodes, seed=args.seed,
                        progress_bar=not args.no_progress))
    return 0
