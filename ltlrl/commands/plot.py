"""``ltlrl plot RUN... --out curves.png``: learning curves, mean and 90% CI over seeds."""

from __future__ import annotations

import argparse

from ..experiments.plotting import METRICS, plot_runs


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plot", help="plot learning curves of runs",
                       description="Plot learning curves of runs: the mean and 90% confidence "
                                   "interval over seeds.")
    p.add_argument("runs", nargs="+", metavar="RUN", help="run directories")
    p.add_argument("--out", required=True, help="image file to write (.png, .pdf, .svg)")
    p.add_argument("--metric", default=METRICS[0], choices=METRICS,
                   help=f"the log column to plot (default: {METRICS[0]})")
    p.add_argument("--smoothing", type=int, default=5,
                   help="moving-average window in log rows (default: 5)")
    p.add_argument("--title", help="the figure's title (default: none)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = plot_runs(args.runs, args.out, metric=args.metric, smoothing=args.smoothing,
                    title=args.title)
    print(f"wrote {out}")
    return 0
