"""``ltlrl pretrain``: train on LTLBootcamp (Table 5 presets) and save the LTL module alone."""

from __future__ import annotations

import argparse

from ..errors import UserError
from .train import add_common_arguments, budget_line, config_from_args


def register(subparsers) -> None:
    """Add ``ltlrl pretrain``."""
    parser = subparsers.add_parser("pretrain", help="pretrain an LTL module on LTLBootcamp",
                                   description="Pretrain an LTL module on LTLBootcamp (the "
                                               "paper's Table 5 presets) and save it alone as "
                                               "OUT/ltl_module.pt.")
    add_common_arguments(parser, default_frames=10_000_000)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Pretrain, then write ``ltl_module.pt`` into the run directory."""
    from ..training import pretrain
    if args.method not in ("gnn", "gru", "lstm"):
        raise UserError(
            f"pretraining needs an LTL encoder method (gnn, gru, lstm), got {args.method!r}"
        )
    if args.out is None:
        args.out = f"runs/pretrain-{args.tasks}-{args.method}-s{args.seed}"
    config = config_from_args(args, "bootcamp")
    print(budget_line(config))
    result, path = pretrain(config, resume=args.resume)
    print(f"pretrained {result.frames:,} frames -> LTL module {path}")
    return 0
