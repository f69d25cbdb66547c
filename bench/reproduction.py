"""Where the paper's reproduction stands (issue 8 §3): every shipped experiment at the scale this
machine runs, from its trials' states, with the frames still to train and the core-hours they
need at the speed this machine's trials have logged.

    .venv/bin/python bench/reproduction.py [--scale local] [--write]

A trial's state is ``ltlrl sweep --status``'s: done from the committed ``results/``, partial
or failed from ``runs/`` on this machine. The speed of a (env, method) pair comes from the
``fps`` column of its logs (wall clock, one core, with whatever else ran beside it): the median
over its three sweep trials recorded last of each one's median (``logged_speeds``). ``--write`` puts the table in
docs/results.md (section ``bench:reproduction``).
"""

from __future__ import annotations

import argparse
import csv
import fnmatch
import json
import statistics
import sys
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ltlrl.experiments.files import load_experiment  # noqa: E402
from ltlrl.experiments.sweep import sweep_status  # noqa: E402

sys.path.insert(0, str(ROOT / "bench"))
from report import RESULTS, publish  # noqa: E402

EXPERIMENTS = ("fig3", "fig4", "table1", "fig5", "doors", "ablations")
# A method without logged trials is taken to train as fast as one with the same networks: a
# pretrained LTL module starts elsewhere but costs the same, and No LTL's cost is the memory
# it shares with the GRU without progression (docs/performance.md).
SAME_COST = {"gnn-pre": "gnn", "gru-pre": "gru", "no-ltl": "gru-noprog"}


def logged_speeds(newest: int = 3) -> dict[tuple[str, str], float]:
    """Frames/s per (env, method): the median, over the ``newest`` sweep trials that finished
    last (their ``trial.json``), of each one's median logged frames/s; pairs with no finished
    sweep trial use every training log of this checkout (older runs ran older, slower code)."""
    logs: dict[tuple[str, str], list[tuple[str, float]]] = defaultdict(list)
    for log in [*ROOT.glob("results/*/*/log.csv"), *ROOT.glob("runs/*/*/log.csv")]:
        method = _method_of(log.parent.name)
        if method is None:
            continue
        with open(log, newline="") as handle:
            fps = [float(r["fps"]) for r in csv.DictReader(handle) if r.get("fps")]
        if fps:
            logs[(log.parent.name.split("-")[0], method)].append(
                (_finished(log.parent), statistics.median(fps)))
    speeds = {}
    for key, runs in logs.items():
        recorded = sorted(r for r in runs if r[0])
        chosen = recorded[-newest:] if recorded else runs
        speeds[key] = statistics.median(fps for _, fps in chosen)
    return speeds


def _finished(trial: Path) -> str:
    """When a sweep recorded this trial (ISO time; '' for runs that no sweep recorded)."""
    try:
        return str(json.loads((trial / "trial.json").read_text())["finished"])
    except (OSError, ValueError, KeyError):
        return ""


def _method_of(name: str) -> str | None:
    """The method of a trial or parity job named ``<env>-<tasks>-<method>[-variant]-s<seed>``;
    None for variants (ablations), whose speed says nothing of the preset's."""
    from ltlrl.training.config import METHOD_SPECS

    stem = name.rsplit("-s", 1)[0]
    for tasks in ("partially-ordered", "avoidance"):
        marker = f"-{tasks}-"
        if marker in stem:
            method = stem.split(marker, 1)[1]
            return method if method in METHOD_SPECS else None
    return None


# What issue 8 §3 asks this machine to run (3 seeds each): (the paper's item, the experiment
# that trains it, its trials' name patterns, the pretrainings of *-pre trials included).
REQUIRED = (
    ("Figure 3, Avoidance", "fig3", ["letterworld-avoidance-gnn-s[123]",
                                     "letterworld-avoidance-gru-s[123]",
                                     "letterworld-avoidance-lstm-s[123]",
                                     "letterworld-avoidance-myopic-s[123]",
                                     "letterworld-avoidance-gru-noprog-s[123]",
                                     "letterworld-avoidance-no-ltl-s[123]"]),
    ("Figure 3, Partially-Ordered", "fig3", ["letterworld-partially-ordered-gnn-s[123]",
                                             "letterworld-partially-ordered-gru-s[123]",
                                             "letterworld-partially-ordered-myopic-s[123]"]),
    ("Figure 4, Avoidance", "fig4", ["bootcamp-avoidance-*-s[123]",
                                     "letterworld-avoidance-g??-pre-s[123]"]),
    ("Figure 4, Partially-Ordered", "fig4", ["bootcamp-partially-ordered-gnn-s[123]",
                                             "letterworld-partially-ordered-gnn-pre-s[123]"]),
    ("Table 1a (10M frames)", "table1", ["*"]),
    ("Figure 1b (door world)", "doors", ["*"]),
)


@dataclass
class Tally:
    """Trials by state, frames trained of those planned, and the core-hours left."""

    counts: dict[str, int]
    trained: int
    planned: int
    hours: str


def tally(states: list, speeds: dict[tuple[str, str], float]) -> Tally:
    """The :class:`Tally` of ``states`` at the logged ``speeds``."""
    counts = {k: sum(s.state == k for s in states) for k in ("done", "partial", "failed",
                                                             "pending")}
    hours, unknown = 0.0, set()
    for s in states:
        left = s.trial.frames - min(s.frames, s.trial.frames)
        speed = speeds.get((s.trial.env, s.trial.method)) or \
            speeds.get((s.trial.env, SAME_COST.get(s.trial.method, "")))
        if left and speed is None:
            unknown.add(f"{s.trial.env} {s.trial.method}")
        elif left:
            hours += left / speed / 3600
    return Tally(counts, sum(min(s.frames, s.trial.frames) for s in states),
                 sum(s.trial.frames for s in states),
                 f"{hours:,.1f}" + (f" + {', '.join(sorted(unknown))} (no speed logged)"
                                    if unknown else ""))


def _states(name: str, scale: str, patterns: Sequence[str] = ("*",)) -> tuple[str, list]:
    """The experiment's name at ``scale`` and its trials' states, those matching ``patterns``."""
    experiment = load_experiment(ROOT / "experiments" / f"{name}.toml", scale)
    return experiment.name, [s for s in sweep_status(experiment, ROOT)
                             if any(fnmatch.fnmatchcase(s.trial.name, p) for p in patterns)]


def row(name: str, scale: str, speeds: dict[tuple[str, str], float]) -> str:
    """One table row: the experiment's trials by state, frames, and core-hours left."""
    label, states = _states(name, scale)
    t = tally(states, speeds)
    c = t.counts
    return (f"| `{label}` | {len(states)} | {c['done']} | {c['partial']} | "
            f"{c['failed']} | {c['pending']} | {t.trained / 1e6:,.1f}M / "
            f"{t.planned / 1e6:,.1f}M | {t.hours} |")


def required_row(item: str, name: str, patterns: list[str], scale: str,
                 speeds: dict[tuple[str, str], float]) -> str:
    """One row of the issue's runs: those trials of experiment ``name`` by state."""
    label, states = _states(name, scale, patterns)
    t = tally(states, speeds)
    return (f"| {item} | `{label}` | {len(states)} | {t.counts['done']} | "
            f"{t.counts['partial']} | {t.counts['pending']} | {t.hours} |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", default="local")
    parser.add_argument("--write", action="store_true", help="update docs/results.md")
    args = parser.parse_args(argv)
    speeds = logged_speeds()
    lines = [
        f"Every shipped experiment at `--scale {args.scale}`: its trials by state (done: results "
        "committed; partial, failed: a run under `runs/` on the machine that wrote this), the "
        "frames trained of those planned, and the core-hours still to train at the frames/s "
        "that this machine's trials of each method logged (the median over its three sweep "
        "trials recorded last, else over all its logs; two trials on two cores, other work "
        "beside them; `gnn-pre`, `gru-pre` and `no-ltl` without logs of their own at the "
        "speed of `gnn`, `gru` and `gru-noprog`). Rebuild with `.venv/bin/python bench/reproduction.py "
        f"--scale {args.scale} --write`. Figure 4 and Table 1 share their `gnn`, `gru` and "
        "`myopic` trials (and Figure 4 its pretrainings) with Figure 3 and the parity runs: "
        "`--adopt runs/fig3-local --adopt runs/parity` takes those over instead of training "
        "them again (docs/sweeps.md), so their rows overstate what is left.", "",
        "| experiment | trials | done | partial | failed | pending | frames | core-hours left |",
        "|---|---:|---:|---:|---:|---:|---:|---|"]
    lines += [row(name, args.scale, speeds) for name in EXPERIMENTS]
    lines += ["", "What issue 8 §3 asks for, 3 seeds each (trials shared between experiments "
              "counted once, in the experiment named):", "",
              "| paper | experiment | trials | done | partial | pending | core-hours left |",
              "|---|---|---:|---:|---:|---:|---|"]
    lines += [required_row(*req, args.scale, speeds) for req in REQUIRED]
    lines += ["", "| env | method | logged frames/s |", "|---|---|---:|"]
    lines += [f"| {env} | `{method}` | {fps:,.0f} |" for (env, method), fps in sorted(speeds.items())]
    publish("reproduction", "Reproduction status", "\n".join(lines), args.write, RESULTS)
    return 0


if __name__ == "__main__":
    sys.exit(main())
