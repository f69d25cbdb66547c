"""The paper's four findings, checked against the committed results (issue 8 §3).

    .venv/bin/python bench/findings.py [--write]

Each finding is tested by one or more comparisons: a curve that should lie above another at a
frame count, on the training return that the runs log (``log.csv``; the door world's total
reward). A seed's value is its mean over the updates logged between 0.9x and 1.1x M frames
(``ltlrl.report.window_mean``); the comparison reports both means over seeds and the 90%
Welch CI of their difference. Verdicts: *holds* when that CI lies above 0, *reversed* when it
lies below, *not resolved* when it straddles 0, and *needs seeds* when a side has fewer than 3.
The seeds are every trial folder of the parity runs and the local-scale sweeps
(``parity.runs_of``), Table 1a's 10M-frame trials included. ``--write`` puts the table in
docs/results.md (section ``findings``).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from parity import MIN_SEEDS, read_log, reference_points, runs_of  # noqa: E402
from report import RESULTS, publish  # noqa: E402

from ltlrl.evaluation import t_quantile_90  # noqa: E402
from ltlrl.experiments.report import interpolate, window_mean  # noqa: E402

# Table 1a's trials continue those of Figures 3 and 4 to 10M frames
LONG_RESULTS = (Path(__file__).resolve().parents[1] / "results" / "table1-local",)


@dataclass(frozen=True)
class Comparison:
    """``better`` should lie above ``worse`` at ``at`` million frames."""

    finding: str
    env: str
    tasks: str
    better: str
    worse: str
    at: float
    metric: str = "discounted_return_mean"
    paper: str = ""      # the authors' values where results/reference has no curve for them
    results: str = ""    # only the trials of this results/ folder (default: every source)


COMPARISONS = (
    Comparison("(a) Myopic falls behind", "letterworld", "avoidance", "gnn", "myopic", 1.0),
    Comparison("(a) Myopic falls behind", "letterworld", "avoidance", "gnn", "myopic", 2.0),
    Comparison("(a) Myopic falls behind", "doors", "avoidance", "gnn", "myopic", 2.0,
               metric="return_mean", paper="1.0 against 0.5 total reward (Figure 1b, "
                                            "results/reference/README.md)"),
    Comparison("(b) progression helps", "letterworld", "avoidance", "gru", "gru-noprog", 1.0),
    Comparison("(b) progression helps", "letterworld", "avoidance", "gru", "gru-noprog", 2.0),
    Comparison("(c) pretraining speeds learning", "letterworld", "avoidance", "gnn-pre", "gnn",
               0.5),
    Comparison("(c) pretraining speeds learning", "letterworld", "avoidance", "gnn-pre", "gnn",
               1.0),
    Comparison("(c) pretraining speeds learning", "letterworld", "avoidance", "gru-pre", "gru",
               0.5),
    Comparison("(c) pretraining speeds learning", "letterworld", "avoidance", "gru-pre", "gru",
               1.0),
    # Table 1a's pair, on its 10M-frame training curves
    Comparison("(a) Myopic falls behind", "letterworld", "avoidance", "gnn-pre", "myopic", 5.0),
    Comparison("(d) GNN beats the sequence models", "letterworld", "avoidance", "gnn", "gru",
               2.0),
    Comparison("(d) GNN beats the sequence models", "letterworld", "avoidance", "gnn", "lstm",
               2.0),
    # Partially-Ordered tasks: Myopic leads early there (Figure 3: 0.28 against 0.16 at 0.25M)
    Comparison("(a) Myopic falls behind", "letterworld", "partially-ordered", "gnn", "myopic",
               2.0),
    Comparison("(c) pretraining speeds learning", "letterworld", "partially-ordered", "gnn-pre",
               "gnn", 0.5),
    Comparison("(d) GNN beats the sequence models", "letterworld", "partially-ordered", "gnn",
               "gru", 2.0),
    # ZoneEnv (Figure 5) with the simple robot (fig5-local) at its 5M frames
    Comparison("(c) pretraining speeds learning", "zones", "avoidance", "gnn-pre", "gnn", 5.0,
               results="fig5-local"),
    # ZoneEnv with the calibrated Point robot (fig5-calibrated, issue 25); the paper's Figure 5
    # says both GNNs beat Myopic (at 20M: the authors' GNN_prog is below Myopic at 5M and 10M)
    *(Comparison(finding, "zones", "avoidance", better, worse, at, results="fig5-calibrated")
      for at in (5.0, 10.0)
      for finding, better, worse in (("(c) pretraining speeds learning", "gnn-pre", "gnn"),
                                     ("(a) Myopic falls behind", "gnn-pre", "myopic"),
                                     ("(a) Myopic falls behind", "gnn", "myopic"))),
)
RESULT_ROOT = Path(__file__).resolve().parents[1] / "results"


def seed_values(env: str, tasks: str, method: str, at: float, metric: str,
                results: str = "") -> list[float]:
    """Each seed's window mean at ``at`` (seeds that did not reach it are left out), from
    every source or only the ``results/<results>`` folder."""
    runs = (sorted((RESULT_ROOT / results).glob(f"{env}-{tasks}-{method}-s*")) if results
            else runs_of(env, tasks, method, more=LONG_RESULTS))
    values = [window_mean(read_log(p / "log.csv"), at, metric) for p in runs]
    return [v for v in values if not math.isnan(v)]


def welch_ci(a: list[float], b: list[float]) -> tuple[float, float]:
    """The mean of ``a`` minus the mean of ``b``, and the half-width of its 90% Welch CI."""
    va, vb = statistics.variance(a) / len(a), statistics.variance(b) / len(b)
    se = math.sqrt(va + vb)
    if se == 0:
        return statistics.mean(a) - statistics.mean(b), 0.0
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return statistics.mean(a) - statistics.mean(b), t_quantile_90(max(1, math.floor(df))) * se


def verdict(a: list[float], b: list[float]) -> tuple[str, str]:
    """(the difference with its CI, the verdict) of ``a`` above ``b``."""
    if min(len(a), len(b)) < MIN_SEEDS:
        return "–", f"needs seeds ({len(a)} and {len(b)}; {MIN_SEEDS} each)"
    diff, half = welch_ci(a, b)
    text = f"{diff:+.2f} ± {half:.2f}"
    if diff - half > 0:
        return text, "holds"
    if diff + half < 0:
        return text, "reversed"
    return text, "not resolved"


def _side(values: list[float], at: float) -> str:
    return f"{statistics.mean(values):.2f} ({len(values)})" if values else f"no seed at {at:g}M"


def paper(c: Comparison) -> str:
    """The authors' curves at ``c.at`` (results/reference), else the comparison's own text."""
    sides = [reference_points(c.env, c.tasks, m) for m in (c.better, c.worse)]
    values = [f"{interpolate(points, c.at):.2f}" if points else "not tabulated"
              for points in sides]
    return c.paper or f"{values[0]} against {values[1]}"


def table() -> str:
    lines = ["| finding | world, tasks | at | better: ours (seeds) | worse: ours (seeds) | "
             "difference, 90% CI | verdict | the paper |",
             "|---|---|---:|---|---|---:|---|---|"]
    for c in COMPARISONS:
        a = seed_values(c.env, c.tasks, c.better, c.at, c.metric, c.results)
        b = seed_values(c.env, c.tasks, c.worse, c.at, c.metric, c.results)
        diff, word = verdict(a, b)
        where = f"{c.env} (`{c.results}`)" if c.results else c.env
        lines.append(f"| {c.finding} | {where}, {c.tasks} | {c.at:g}M | `{c.better}` "
                     f"{_side(a, c.at)} | `{c.worse}` {_side(b, c.at)} | {diff} | {word} | {paper(c)} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="update docs/results.md")
    args = parser.parse_args(argv)
    intro = ("Training discounted return (the door world: total reward) at the frames named, "
             "per seed the mean over the updates logged within ±10% of them; each side's mean "
             "over seeds, and the 90% Welch CI of the difference. *holds*: the CI lies above 0; "
             f"*needs seeds*: a side has fewer than {MIN_SEEDS}. Local scale, so a finding the "
             "authors saw only after 2M frames cannot show here. Rebuild with "
             "`.venv/bin/python bench/findings.py --write`.")
    publish("findings", "Against these runs", f"{intro}\n\n{table()}", args.write, RESULTS)
    return 0


if __name__ == "__main__":
    sys.exit(main())
