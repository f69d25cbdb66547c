"""Learning parity with the original LTL2Action runs (issue 7): our training curves over seeds
against the authors' published ones, as checks that must hold, ablation tables, Table 1's
format and figures, from the committed results (``results/parity/`` and the sweeps'
``results/*-local/``). ``ltlrl report`` draws one experiment; this compares across them.

    .venv/bin/python bench/parity.py report          # docs/results.md section + docs/img/parity-*.png

The parity runs themselves: bench/parity_runs.py (and the experiment files, docs/sweeps.md).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ltlrl.evaluation import mean_ci  # noqa: E402
from ltlrl.experiments.report import reference_points as figure_points  # noqa: E402
from ltlrl.experiments.report import window_mean  # noqa: E402

RESULTS = ROOT / "results" / "parity"
REFERENCE = ROOT / "results" / "reference" / "ltl2action-learning-curves.csv"
# Preset curves that the paper's experiment files run (issue 8): the parity table reads their
# trials too, so no run is trained twice. `ltlrl sweep experiments/doors.toml --scale local`
# gives the door world, `experiments/fig3.toml --scale local` GRU_prog and the other baselines.
SWEEP_RESULTS = tuple(ROOT / "results" / f"{name}-local"
                      for name in ("fig3", "fig4", "fig5", "doors", "ablations"))
MIN_SEEDS = 3  # issue 7: a check holds or fails only over at least this many seeds
EVAL_SPLITS = ("iid", "depth", "conjuncts")
EVAL_EPISODES = 200


@dataclass(frozen=True)
class Check:
    """One row of the parity table: a curve's value at some frames and what must hold there."""

    env: str
    tasks: str
    method: str
    at: float            # millions of frames
    reference: float
    bound: float
    higher: bool = True  # the value must be >= bound (else <= bound)
    metric: str = "discounted_return_mean"


CHECKS = (
    Check("letterworld", "avoidance", "gnn", 1.0, 0.373, 0.30),
    Check("letterworld", "avoidance", "gnn", 2.0, 0.55, 0.48),
    Check("letterworld", "avoidance", "gnn-pre", 0.5, 0.52, 0.45),
    # the same with 2M frames of pretraining (the authors pretrained 10M; ablations.toml)
    Check("letterworld", "avoidance", "gnn-pre-long-pretraining", 0.5, 0.52, 0.45),
    Check("letterworld", "avoidance", "myopic", 1.0, 0.22, 0.18),
    Check("letterworld", "partially-ordered", "gnn", 1.0, 0.32, 0.27),
    Check("letterworld", "avoidance", "gru", 2.0, 0.37, 0.30),
    Check("bootcamp", "avoidance", "gnn", 0.2, 0.78, 0.70),
    Check("bootcamp", "partially-ordered", "gnn", 0.5, 0.58, 0.50),
    Check("doors", "avoidance", "gnn", 2.0, 1.0, 0.9, metric="return_mean"),
    Check("doors", "avoidance", "myopic", 2.0, 0.5, 0.6, higher=False, metric="return_mean"),
)

# --------------------------------------------------------------------------- report


def read_log(path: Path) -> list[dict[str, float]]:
    """The rows of a ``log.csv`` as floats (empty when absent)."""
    if not path.exists():
        return []
    with path.open() as handle:
        return [{k: float(v) if v not in ("", "nan") else math.nan for k, v in row.items()}
                for row in csv.DictReader(handle)]



def runs_of(env: str, tasks: str, method: str, more: tuple[Path, ...] = ()) -> list[Path]:
    """Result folders of every seed of (env, tasks, method), from the parity runs, the
    sweeps (``SWEEP_RESULTS``) and ``more``; a seed found in several counts once, with its
    longest log."""
    found: dict[str, tuple[float, Path]] = {}
    for folder in (RESULTS, *SWEEP_RESULTS, *more):
        for p in sorted(folder.glob(f"{env}-{tasks}-{method}-s*")):
            rows = read_log(p / "log.csv")
            if rows and (p.name not in found or rows[-1]["frames"] > found[p.name][0]):
                found[p.name] = (rows[-1]["frames"], p)
    return [found[name][1] for name in sorted(found)]


def parity_table() -> str:
    """The markdown parity table: ours (mean ± 90% CI over seeds), reference, difference."""
    lines = [
        "| curve | at | ours (mean ± 90% CI) | seeds | reference | difference | must hold | holds |",
        "|---|---:|---:|---:|---:|---:|---|---|",
    ]
    for c in CHECKS:
        values = [
            window_mean(read_log(p / "log.csv"), c.at, c.metric)
            for p in runs_of(c.env, c.tasks, c.method)
        ]
        values = [v for v in values if not math.isnan(v)]
        label = f"{c.env} {c.tasks}, `{c.method}`" + (
            " (total reward)" if c.metric == "return_mean" else ""
        )
        need = f"{'≥' if c.higher else '≤'} {c.bound:.2f}"
        if not values:
            lines.append(
                f"| {label} | {c.at:g}M | not run yet | 0 | {c.reference:.2f} | – | {need} | – |"
            )
            continue
        mean, ci = mean_ci(values)
        ok = mean >= c.bound if c.higher else mean <= c.bound
        verdict = ("yes" if ok else "no") if len(values) >= MIN_SEEDS else \
            f"– (needs {MIN_SEEDS} seeds)"
        ci_text = f" ± {ci:.2f}" if not math.isnan(ci) else ""
        lines.append(
            f"| {label} | {c.at:g}M | {mean:.2f}{ci_text} | {len(values)} | {c.reference:.2f} | "
            f"{mean - c.reference:+.2f} | {need} | {verdict} |"
        )
    return "\n".join(lines)


ABLATIONS = {
    # (task family, reference method): [(label, method folder part)], the preset first
    ("avoidance", "gnn"): [
        ("preset (left-nested n-ary operators, shared task streams, one uniform map per run)",
         "gnn"),
        ("right-nested n-ary operators (the preset until 2026-12-15)", "gnn-right-nesting"),
        ("right-nested, independent task streams, sequential-placement map (before section 2)",
         "gnn-indep-seqmaps"),
        ("the authors' 22-entry token one-hot instead of ltlcore's 28 (`token_set=\"authors\"`)",
         "gnn-authors-tokens")],
    ("avoidance", "gnn-pre"): [
        ("preset (left-nested; LTL module pretrained 0.3M frames)", "gnn-pre"),
        ("right-nested, pretrained 0.3M frames", "gnn-pre-right-nesting"),
        ("left-nested, pretrained 2M frames", "gnn-pre-long-pretraining"),
        ("right-nested, pretrained 2M frames", "gnn-pre-2m-pretraining")],
    ("partially-ordered", "gnn"): [
        ("preset (left-nested)", "gnn"),
        ("right-nested n-ary operators (the preset until 2026-12-15)", "gnn-right-nesting")],
    ("avoidance", "gru"): [
        ("preset (PPO minibatches padded to the rollout's longest formula, as torch-ac did)",
         "gru"),
        ("minibatches padded to their own longest formula (the preset until 2026-12-15)",
         "gru-minibatch-padding")],
}
ABLATION_POINTS = {"gnn": (0.25, 0.5, 0.75, 1.0, 1.5, 2.0), "gnn-pre": (0.25, 0.5),
                   "gru": (0.25, 0.5, 1.0, 1.5, 2.0)}


def ablation_table(tasks: str, reference: str) -> str:
    """LetterWorld curves at several frame counts, per protocol variant (issue 7 section 2),
    beside the authors' curve of ``reference``."""
    points = ABLATION_POINTS[reference]
    cols = " | ".join(f"@{x:g}M" for x in points)
    lines = [f"| variant | seeds | {cols} |", "|---|---:|" + "---:|" * len(points)]
    ref = dict(reference_points("letterworld", tasks, reference))
    lines.append("| the authors (30 seeds) | 30 | " +
                 " | ".join(f"{ref[x]:.2f}" if x in ref else "–" for x in points) + " |")
    for label, method in ABLATIONS[(tasks, reference)]:
        folders = runs_of("letterworld", tasks, method)
        cells = []
        for x in points:
            vals = [
                window_mean(read_log(p / "log.csv"), x, "discounted_return_mean") for p in folders
            ]
            vals = [v for v in vals if not math.isnan(v)]
            cells.append(f"{mean_ci(vals)[0]:.2f} ({len(vals)})" if vals else "–")
        lines.append(f"| {label} | {len(folders)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


TABLE_METHODS = ("gnn", "gnn-pre", "myopic", "gru", "gnn-right-nesting", "gnn-pre-right-nesting",
                 "gnn-indep-seqmaps", "gnn-pre-long-pretraining", "gnn-pre-2m-pretraining")


def evaluation_table() -> str:
    """Table 1's format from the committed evaluation JSON: total reward (discounted return),
    mean over seeds ± 90% CI, per split, on the training map and on fresh maps."""
    header = (
        ["method", "frames", "seeds", "maps"]
        + [f"{s} reward (disc.)" for s in EVAL_SPLITS]
        + ["success (iid)"]
    )
    lines = [
        "| " + " | ".join(header) + " |",
        "|" + "---|" * 3 + "---|" + "---:|" * (len(EVAL_SPLITS) + 1),
    ]
    for tasks in ("avoidance", "partially-ordered"):
        rows = [(f"{m} ({tasks})", m, "eval") for m in TABLE_METHODS]
        # the same seeds play the same maps, so one set of random-policy rows covers both
        mapped = next((m for m in ("gnn", "gnn-right-nesting")
                       if any((p / "eval-random-iid-train.json").exists()
                              for p in runs_of("letterworld", tasks, m))), "gnn")
        rows.append((f"random policy ({tasks}, on the `{mapped}` runs' maps)", mapped,
                     "eval-random"))
        for label, method, prefix in rows:
            folders = runs_of("letterworld", tasks, method)
            for maps in ("train", "fresh"):
                line = _evaluation_row(label, folders, prefix, maps)
                if line:
                    lines.append(line)
    return "\n".join(lines)


def _evaluation_row(label: str, folders: list[Path], prefix: str, maps: str) -> str | None:
    """One row of the Table-1 format table (None when no seed has these evaluations)."""
    cells, seeds, frames, success = [], 0, set(), math.nan
    for split in EVAL_SPLITS:
        per_seed = [_summary(p / f"{prefix}-{split}-{maps}.json") for p in folders]
        per_seed = [x for x in per_seed if x is not None]
        seeds = max(seeds, len(per_seed))
        if not per_seed:
            cells.append("–")
            continue
        reward, r_ci = mean_ci([x["total_reward"] for x in per_seed])
        disc, _ = mean_ci([x["discounted_return"] for x in per_seed])
        cells.append(f"{reward:.2f}{_pm(r_ci)} ({disc:.2f})")
        if split == "iid":
            success = mean_ci([x["success_rate"] for x in per_seed])[0]
    for p in folders:
        log = read_log(p / "log.csv")
        if log and (p / f"{prefix}-iid-{maps}.json").exists():
            frames.add(int(log[-1]["frames"]))
    if not seeds:
        return None
    trained = (
        "–" if prefix == "eval-random" else "/".join(f"{f / 1e6:.2g}M" for f in sorted(frames))
    )
    return (f"| {label} | {trained} | {seeds} | {maps} | " + " | ".join(cells) +
            f" | {success:.2f} |")


def _summary(path: Path) -> dict | None:
    """The one run's summary in an ``ltlrl evaluate --json`` file (None when absent)."""
    if not path.exists():
        return None
    return next(iter(json.loads(path.read_text())["per_run"].values()))


def _pm(ci: float) -> str:
    return "" if math.isnan(ci) else f" ± {ci:.2f}"


def pretraining_table(threshold: float = 0.70) -> str:
    """Per LTLBootcamp seed: the frames and training seconds (the logged update times) until the
    discounted return first reaches ``threshold``, and its value at the end of the run."""
    lines = [f"| run | frames to ≥ {threshold:.2f} | seconds to ≥ {threshold:.2f} | frames run | "
             "final (last 0.05M frames) |", "|---|---:|---:|---:|---:|"]
    for p in sorted(RESULTS.glob("bootcamp-avoidance-gnn*-s*")):
        rows = read_log(p / "log.csv")
        if not rows:
            continue
        seconds, reached = 0.0, None
        for r in rows:
            seconds += r["time"]
            if reached is None and r["discounted_return_mean"] >= threshold:
                reached = (r["frames"], seconds)
        end = rows[-1]["frames"]
        final = [r["discounted_return_mean"] for r in rows if r["frames"] > end - 50_000]
        cells = (f"{reached[0] / 1e3:.0f}k | {reached[1]:.0f}" if reached else "– | –")
        lines.append(f"| {p.name} | {cells} | {end / 1e6:.2g}M | {sum(final) / len(final):.2f} |")
    return "\n".join(lines)


def reference_points(env: str, tasks: str, method: str) -> list[tuple[float, float]]:
    """The authors' (frames in millions, discounted return) points of one curve: Figure 3
    (LetterWorld) or 7 (LTLBootcamp) first; the pretrained curves are only in Figure 4, and
    ZoneEnv's only in Figure 5."""
    for figure in ("fig3", "fig7", "fig4", "fig5"):
        points = figure_points(REFERENCE, figure, env, tasks, method)
        if points:
            return points
    return []


def plot(env: str, tasks: str, methods: tuple[str, ...], target: Path) -> None:
    """Our curves (mean and 90% CI over seeds) beside the reference points."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ltlrl.atomic_write import atomic_output
    from ltlrl.experiments.plotting import smooth
    fig, ax = plt.subplots(figsize=(6, 4))
    logs = [read_log(p / "log.csv") for m in methods for p in runs_of(env, tasks, m)]
    ends = [log[-1]["frames"] / 1e6 for log in logs if log]
    right = 1.05 * max(ends, default=1.0)
    for k, method in enumerate(methods):
        color = f"C{k}"
        curves = []
        for p in runs_of(env, tasks, method):
            rows = [
                r for r in read_log(p / "log.csv") if not math.isnan(r["discounted_return_mean"])
            ]
            if rows:
                frames = np.array([r["frames"] for r in rows]) / 1e6
                curves.append(
                    (frames, smooth(np.array([r["discounted_return_mean"] for r in rows]), 10))
                )
        if curves:
            end = min(c[0][-1] for c in curves)
            grid = np.linspace(0, end, 200)
            ys = np.stack([np.interp(grid, f, v) for f, v in curves])
            mean = ys.mean(0)
            if len(ys) > 1:
                from ltlrl.evaluation import t_quantile_90
                half = t_quantile_90(len(ys) - 1) * ys.std(0, ddof=1) / np.sqrt(len(ys))
                ax.fill_between(grid, mean - half, mean + half, color=color, alpha=0.2)
            ax.plot(grid, mean, color=color, label=f"{method} (ours, {len(ys)} seeds)")
        ref = [(x, y) for x, y in reference_points(env, tasks, method) if x <= right]
        if ref:
            ax.plot(
                *zip(*ref), "o--", color=color, alpha=0.7, label=f"{method} (authors, 30 seeds)"
            )
    ax.set_xlim(0, right)
    ax.set_xlabel("frames (millions)")
    ax.set_ylabel("training discounted return")
    ax.set_title(f"{env}, {tasks}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    with atomic_output(target) as tmp:
        fig.savefig(tmp, dpi=100, bbox_inches="tight", format="png")
    plt.close(fig)


def report() -> None:
    """Write the parity section of docs/results.md and its plots."""
    sys.path.insert(0, str(ROOT / "bench"))
    from report import replace_section
    sys.path.insert(0, str(ROOT))
    figures = [("letterworld", "avoidance", ("gnn", "gnn-pre", "myopic", "gru",
                                              "gnn-right-nesting", "gnn-pre-right-nesting")),
               ("letterworld", "partially-ordered", ("gnn", "gnn-right-nesting")),
               ("bootcamp", "avoidance", ("gnn", "gnn-right-nesting"))]
    images = []
    for env, tasks, methods in figures:
        if any(runs_of(env, tasks, m) for m in methods):
            target = ROOT / "docs" / "img" / f"parity-{env}-{tasks}.png"
            plot(env, tasks, methods, target)
            images.append(f"![{env} {tasks}](img/{target.name})")
    body = "\n".join([
        "### Training curves against the authors' (bench/parity.py)", "",
        "Training discounted return, `mean over finished episodes of R·γ^(T−1)`, as logged per "
        "update. \"ours\" at x M frames is each seed's mean over the rows logged between 0.9x and "
        "1.1x M frames (up to the end of a run that stops at x), then the mean over seeds with a "
        "90% Student-t CI. The reference is the authors' 30-seed mean read off their figures "
        "(±0.02 for LetterWorld, ±0.05 for LTLBootcamp and the door world).", "",
        parity_table(), "",
        "### LTLBootcamp pretraining: how long until the return stops rising", "",
        pretraining_table(), "",
        "### What moved the curve (section 2 of issue 7)", "",
        "LetterWorld: the training discounted return (window means as above; in parentheses "
        "the number of seeds that reached that point) for each protocol variant: GNN_prog and "
        "GNN_prog^pre on Avoidance tasks, GNN_prog on Partially-Ordered tasks, then GRU_prog "
        "on Avoidance tasks (`experiments/ablations.toml` holds these variants as a sweep).", "",
        *(x for key in ABLATIONS for x in (ablation_table(*key), "")),
        "### Table 1 under the corrected protocol", "",
        f"Each finished LetterWorld run, evaluated with `ltlrl evaluate --episodes {EVAL_EPISODES} "
        "--seed 2024` (sampled actions) on i.i.d. tasks and the larger ↑depth / ↑conjuncts "
        "tasks, on its training map (`--maps train`, the authors' protocol) and on fresh maps "
        "never seen in training (`--maps fresh`). Each cell: total reward ± 90% CI over seeds, "
        "then the discounted return. The paper's Table 1a reports GNN_prog^pre at 20M frames: "
        "0.97 (0.65) i.i.d., 0.99 (0.35) ↑depth, 0.64 (0.18) ↑conjuncts.", "",
        evaluation_table(), "",
        "Rebuild with `.venv/bin/python bench/parity.py report` from the committed "
        "`results/parity/`; rerun with `.venv/bin/python bench/parity_runs.py run`.", "",
        *images])
    replace_section("parity", body, ROOT / "docs" / "results.md")
    print(parity_table())
    for key in ABLATIONS:
        print(ablation_table(*key))
    print(evaluation_table())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("report", help="write the parity table and plots")
    parser.parse_args(argv)
    report()
    return 0


if __name__ == "__main__":
    sys.exit(main())
