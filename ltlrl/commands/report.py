"""``ltlrl report results/EXPERIMENT``: curves beside the paper's, Table 1 and the formula
suites' tables, from results."""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="figures and tables of a sweep's committed results",
                       description="Report a sweep's committed results: learning curves "
                                   "beside the paper's, Table 1, and the formula suites' "
                                   "success and accepting visits per formula.")
    p.add_argument("results", help="a sweep's results folder, e.g. results/fig3")
    p.add_argument("--doc", help="also write the section <!-- report:NAME --> of this markdown "
                                 "file (e.g. docs/results.md; default: none)")
    p.add_argument("--reference", metavar="DIR",
                   help="folder of the reference CSVs (default: results/reference beside RESULTS)")
    p.add_argument("--training", action="store_true",
                   help="also the trials still training (their logs under runs/EXPERIMENT/); "
                        "the report then goes to runs/EXPERIMENT/report.md, not to RESULTS")
    p.add_argument("--quiet", action="store_true", help="do not print the markdown")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..experiments.report import write_report

    report = write_report(args.results, doc=args.doc, reference_dir=args.reference,
                          training=args.training)
    if not args.quiet:
        print(report.markdown)
    where = report.images[0].parent if report.images else args.results
    print(f"wrote {where}/report.md and {len(report.images)} figure(s)"
          + (f"; section report:{report.name} of {args.doc}" if args.doc else ""))
    return 0
