"""Reports built from committed results: learning curves beside the paper's, Table 1, suites.

``build_report("results/fig3")`` reads every trial folder (``config.json``, ``log.csv``,
``eval-*.json``, ``suite-*.json``) and the sweep's ``experiment.json``, draws one figure per
(env, task family) with each method's mean and 90% CI over seeds beside the authors' reference
points, and returns the markdown: a curve table at chosen frame counts, where evaluations exist
Table 1 in the paper's format, and where formula suites were evaluated a table per suite.
``write_report`` puts it in ``report.md`` and, optionally, in a marked section of another
document (``docs/results.md``). Reference data: ``results/reference/``.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..atomic_write import atomic_output
from ..errors import UserError
from ..evaluation import mean_ci, t_quantile_90
from ..training.config import METHOD_SPECS
from ..training.logging import read_log
from .files import suite_file

CURVES_FILE = "ltl2action-learning-curves.csv"
TABLE1_FILE = "ltl2action-table1.csv"
PUBLISHED_FILE = "deepltl-benchmark.csv"   # DeepLTL's published per-formula results
# the figures whose curves a panel is compared with, first match per method
DEFAULT_FIGURES = {"letterworld": ("fig3", "fig4"), "bootcamp": ("fig7",), "zones": ("fig5",)}
# the reference CSV's name for a family where the env uses a reduced version of it
REFERENCE_TASKS = {("zones", "avoidance"): "avoidance-reduced"}
RANDOM_DIR = "random"   # <results>/random/suite-<name>-<maps>.json: ltlrl evaluate --random
TABLE1_SPLITS = (("iid", "I.I.D."), ("depth", "↑Depth"), ("conjuncts", "↑Conjuncts"))
FAMILIES = {"avoidance": "(a) Avoidance Tasks", "partially-ordered": "(b) Partially-Ordered Tasks"}


@dataclass
class TrialResults:
    """One trial folder: its config, training log and evaluation summaries by file stem."""

    path: Path
    config: dict[str, Any]
    log: list[dict[str, float]]
    evaluations: dict[str, dict[str, Any]] = field(default_factory=dict)
    training: bool = False   # a trial still training: its log under runs/, not yet recorded
    suites: dict[str, dict[str, Any]] = field(default_factory=dict)
    """Formula-suite evaluations (``suite-<name>-<maps>.json``) by ``<name>-<maps>``."""

    @property
    def panel(self) -> tuple[str, str]:
        return self.config["env"], self.config["tasks"]

    @property
    def label(self) -> str:
        """The folder name without ``<env>-<tasks>-`` and ``-s<seed>``: the method (and variant)."""
        env, tasks = self.panel
        name = re.sub(r"-s\d+$", "", self.path.name)
        prefix = f"{env}-{tasks}-"
        return name[len(prefix):] if name.startswith(prefix) else name


def load_results(folder: str | Path, training: str | Path | None = None) -> list[TrialResults]:
    """Every trial folder under ``folder`` that holds a config.json and a log.csv; with
    ``training`` (a sweep's ``runs/<experiment>``), also its trials not recorded in ``folder``
    yet, marked as still training."""
    folder = Path(folder)
    if not folder.is_dir():
        raise UserError(f"no results folder {folder}")
    trials = _trial_folders(folder, training=False)
    if training is not None:
        if not Path(training).is_dir():
            raise UserError(f"no runs folder {training} (the trials still training live there)")
        recorded = {t.path.name for t in trials}
        trials += [t for t in _trial_folders(Path(training), training=True)
                   if t.path.name not in recorded]
    if not trials:
        raise UserError(f"{folder} holds no trial results (folders with config.json and log.csv)")
    return sorted(trials, key=lambda t: t.path.name)


def _trial_folders(folder: Path, training: bool) -> list[TrialResults]:
    trials = []
    for path in sorted(p for p in folder.iterdir() if p.is_dir()):
        if not ((path / "config.json").is_file() and (path / "log.csv").is_file()):
            continue
        evaluations = {p.stem[len("eval-"):]: json.loads(p.read_text())
                       for p in sorted(path.glob("eval-*.json"))}
        suites = {p.stem[len("suite-"):]: json.loads(p.read_text())
                  for p in sorted(path.glob("suite-*.json"))}
        trials.append(TrialResults(path, json.loads((path / "config.json").read_text()),
                                   read_log(path), evaluations, training, suites))
    return trials


# --------------------------------------------------------------------------- reference data


def reference_points(csv_path: Path, figure: str, env: str, tasks: str,
                     method: str) -> list[tuple[float, float]]:
    """The authors' (millions of frames, discounted return) points of one curve of ``figure``."""
    if not csv_path.is_file():
        return []
    tasks = REFERENCE_TASKS.get((env, tasks), tasks)
    with csv_path.open(newline="") as handle:
        return [(float(r["frames_millions"]), float(r["discounted_return"]))
                for r in csv.DictReader(handle) if r["figure"] == figure and r["env"] == env
                and r["tasks"] == tasks and r["method"] == method]


def table1_reference(csv_path: Path) -> dict[tuple[str, str, str], tuple[str, str]]:
    """The paper's Table 1: (family, method, split) -> (total reward, discounted return), as
    printed there."""
    if not csv_path.is_file():
        return {}
    with csv_path.open(newline="") as handle:
        return {(r["tasks"], r["method"], r["split"]): (r["total_reward"], r["discounted_return"])
                for r in csv.DictReader(handle)}


@dataclass(frozen=True)
class Published:
    """One method's published result on one formula: mean and standard deviation over seeds."""

    mean: float
    sd: float
    seeds: int
    steps: float | None   # mean steps of the successful episodes (finite tasks)

    @property
    def half(self) -> float:
        """Half-width of the 90% confidence interval of the mean, as for our seeds."""
        return t_quantile_90(self.seeds - 1) * self.sd / math.sqrt(self.seeds)


def published_results(csv_path: Path) -> dict[tuple[str, str], dict[str, Published]]:
    """(env, formula as written) -> method -> its published result (``deepltl-benchmark.csv``;
    empty when the file is absent)."""
    if not csv_path.is_file():
        return {}
    out: dict[tuple[str, str], dict[str, Published]] = {}
    with csv_path.open(newline="") as handle:
        for r in csv.DictReader(handle):
            steps = float(r["mean_steps"]) if r["mean_steps"] else None
            out.setdefault((r["env"], r["formula"]), {})[r["method"]] = Published(
                float(r["mean"]), float(r["sd"]), int(r["seeds"]), steps)
    return out


def interpolate(points: Sequence[tuple[float, float]], x: float) -> float:
    """The piecewise-linear value of ``points`` at ``x`` (NaN outside their range)."""
    pts = sorted(points)
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= x <= x1:
            return y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return pts[0][1] if len(pts) == 1 and pts[0][0] == x else math.nan


def window_mean(rows: list[dict[str, float]], at: float, metric: str) -> float:
    """Mean of ``metric`` over the rows logged between 0.9 and 1.1 times ``at`` million frames
    (NaN when the run has not reached 0.9 times ``at``, or logged nothing there)."""
    lo, hi = 0.9e6 * at, 1.1e6 * at
    if not rows or rows[-1]["frames"] < lo:
        return math.nan
    vals = [r[metric] for r in rows if lo <= r["frames"] <= hi and not math.isnan(r[metric])]
    return sum(vals) / len(vals) if vals else math.nan


# --------------------------------------------------------------------------- the report


@dataclass
class Report:
    """The markdown of a report and the images it links to."""

    name: str
    markdown: str
    images: list[Path]


def _cell(mean: float, half: float, digits: int = 2) -> str:
    if math.isnan(mean):
        return "–"
    return f"{mean:.{digits}f}" + ("" if math.isnan(half) else f" ± {half:.{digits}f}")


def _group_ends(groups: dict[str, list[TrialResults]]) -> set[float]:
    """Millions of frames at which each group's shortest trial stopped."""
    return {min(t.log[-1]["frames"] for t in ts if t.log) / 1e6
            for ts in groups.values() if any(t.log for t in ts)}


def _measure(formula: dict[str, Any]) -> str:
    """What a suite formula is scored by: accepting visits (infinite tasks) or success."""
    return "accepting_visits" if "accepting_visits" in formula else "success_rate"


def _published_cell(result: Published | None) -> str:
    return _cell(result.mean, result.half) if result else "–"


def _suite_means(groups: dict[str, list[dict[str, Any]]],
                 random: dict[str, Any] | None = None,
                 published: Sequence[Sequence[Published | None]] = ()) -> list[str]:
    """Rows of each seed's mean over a suite's finite (success, and steps to success over the
    formulas it succeeded on) and infinite (visits) formulas, then mean ± 90% CI over seeds
    (and the random policy's mean over the same formulas, and each published method's mean
    where it has every formula of the kind)."""
    rows = []
    kinds = [_measure(f) for f in next(iter(groups.values()))[0]["formulas"]]
    for measure, word, kind in (("success_rate", "success", "finite"),
                                ("mean_steps_to_success", "steps to success", "finite"),
                                ("accepting_visits", "visits", "infinite")):
        scored = "accepting_visits" if kind == "infinite" else "success_rate"
        cells = []
        for found in groups.values():
            per_seed = [[float(f[measure]) for f in suite["formulas"]
                         if _measure(f) == scored and f.get(measure) is not None]
                        for suite in found]
            cells.append(_cell(*mean_ci(sum(v) / len(v) for v in per_seed if v)))
        if random:   # the mean over its formulas, as for a seed
            values = [float(row[measure]) for row in random["per_formula"]
                      if row.get("kind") == kind and row.get(measure) is not None]
            cells.append(_cell(sum(values) / len(values), math.nan) if values else "–")
        for method in published:
            mine = [p for p, m in zip(method, kinds) if m == scored]
            known = [v for v in (p.steps if measure == "mean_steps_to_success" else p.mean
                                 for p in mine if p is not None) if v is not None]
            whole = bool(mine) and len(known) == len(mine)
            cells.append(_cell(sum(known) / len(known), math.nan) if whole else "–")
        if any(cell != "–" for cell in cells):
            rows.append(f"| | mean over the {kind} formulas | {word} | "
                        + " | ".join(cells) + " |")
    return rows


def display_name(label: str) -> str:
    """The paper's column name of a method label (``gnn-pre`` -> ``GNN_prog^pre``)."""
    spec = METHOD_SPECS.get(label)
    # a column's note in parentheses (seq's "DeepLTL's LetterWorld settings") stays out
    return f"{spec.preset_column.split(' (')[0]} (`{label}`)" if spec else f"`{label}`"


class ReportBuilder:
    """Builds the report of one results folder (see the module docstring)."""

    def __init__(self, folder: str | Path, reference_dir: str | Path | None = None,
                 training: str | Path | None = None) -> None:
        self.folder = Path(folder)
        self.trials = load_results(self.folder, training)
        meta = self.folder / "experiment.json"
        self.experiment = json.loads(meta.read_text()) if meta.is_file() else {}
        self.spec = self.experiment.get("report", {})
        self.name = self.experiment.get("name", self.folder.name)
        ref = Path(reference_dir) if reference_dir else self.folder.parent / "reference"
        self.curves_csv, self.table1_csv = ref / CURVES_FILE, ref / TABLE1_FILE
        self.published = published_results(ref / PUBLISHED_FILE)
        self.metric = self.spec.get("metric", "discounted_return_mean")
        self.smoothing = int(self.spec.get("smoothing", 10))

    def panels(self) -> dict[tuple[str, str], dict[str, list[TrialResults]]]:
        """(env, tasks) -> method label -> trials, in the experiment's method order."""
        order = {m: i for i, m in enumerate(self.experiment.get("methods", []))}
        out: dict[tuple[str, str], dict[str, list[TrialResults]]] = {}
        for trial in self.trials:
            out.setdefault(trial.panel, {}).setdefault(trial.label, []).append(trial)
        return {panel: dict(sorted(groups.items(), key=lambda kv: (order.get(kv[0], 99), kv[0])))
                for panel, groups in sorted(out.items(), key=lambda kv: kv[0][0] == "bootcamp")}

    def reference(self, env: str, tasks: str, label: str) -> list[tuple[float, float]]:
        """The points our curve is compared with: the file's own, else the reference CSV's."""
        points = self.spec.get("points", {})
        if env == self.experiment.get("env") and label in points:
            return [(float(x), float(y)) for x, y in points[label]]
        if self.metric != "discounted_return_mean":   # the CSV's curves are discounted returns
            return []
        for figure in self.figures(env):
            points = reference_points(self.curves_csv, figure, env, tasks, label)
            if points:
                return points
        return []

    def figures(self, env: str) -> tuple[str, ...]:
        """The experiment's reference figure for ``env`` first, then the defaults."""
        chosen = self.spec.get("reference", {}).get(env)
        return tuple(dict.fromkeys(((chosen,) if chosen else ()) + DEFAULT_FIGURES.get(env, ())))

    def reference_source(self, env: str, tasks: str, labels: Iterable[str]) -> str:
        """Where a panel's reference points come from, or "none" when no curve matches."""
        if not any(self.reference(env, tasks, label) for label in labels):
            return "none (no curve of the authors' matches these trials)"
        if env == self.experiment.get("env") and self.spec.get("points"):
            return self.spec.get("points_source", "the experiment file's points")
        figures = " (else ".join(self.figures(env)) + ")" * (len(self.figures(env)) - 1)
        return (f"{CURVES_FILE}, {figures or 'none'}: the authors' 30-seed mean read off "
                "their figure")

    def curve_table(self, env: str, tasks: str, groups: dict[str, list[TrialResults]]) -> str:
        """Ours (mean ± 90% CI over seeds of the window means) beside the reference, per point."""
        ends = [t.log[-1]["frames"] / 1e6 for ts in groups.values() for t in ts if t.log]
        chosen = self.spec.get("at", []) if env == self.experiment.get("env") else []
        # a panel without points of its own (a pretraining's): the reference's points, and
        # where each method's training ended, so a short pretraining is read at its end too
        at = [float(x) for x in chosen] or \
            sorted({x for label in groups for x, _ in self.reference(env, tasks, label)}
                   | {float(f"{end:.2g}") for end in _group_ends(groups)})
        at = [x for x in at if x <= 1.1 * max(ends, default=0)] or \
            [float(f"{min(ends, default=0):.3g}")]
        own = env == self.experiment.get("env") and bool(self.spec.get("points"))
        head = "| method | seeds | " + " | ".join(f"@{x:g}M" for x in at) + " |"
        lines = [head, "|---|---:|" + "---:|" * len(at)]
        for label, trials in groups.items():
            cells = []
            for x in at:
                values = [v for v in (window_mean(t.log, x, self.metric) for t in trials)
                          if not math.isnan(v)]
                cell = _cell(*mean_ci(values))
                short = 0 < len(values) < len(trials)   # some seeds stopped short of x
                cells.append(cell + (f" (n={len(values)})" if short else ""))
            running = sum(t.training for t in trials)
            seeds = f"{len(trials)} ({running} training)" if running else f"{len(trials)}"
            lines.append(f"| {display_name(label)}, ours | {seeds} | " + " | ".join(cells) + " |")
            ref = self.reference(env, tasks, label)
            cells = [_cell(interpolate(ref, x), math.nan) for x in at] if ref else []
            if any(cell != "–" for cell in cells):
                seeds = "–" if own else "30"
                lines.append(f"| {display_name(label)}, paper | {seeds} | "
                             + " | ".join(cells) + " |")
        return "\n".join(lines)

    def figure(self, env: str, tasks: str, groups: dict[str, list[TrialResults]],
               out: Path) -> Path:
        from .plotting import plot_runs
        paths = [t.path for ts in groups.values() for t in ts]
        labels = [label for label, ts in groups.items() for _ in ts]
        reference = {label: self.reference(env, tasks, label) for label in groups}
        return plot_runs(paths, out, metric=self.metric, smoothing=self.smoothing, labels=labels,
                         title=f"{env}, {tasks} (mean and 90% CI over seeds)",
                         reference=reference, reference_label="paper")

    def table1(self) -> str:
        """Table 1's format: per family and map split, total reward ± CI (discounted ± CI)."""
        paper = table1_reference(self.table1_csv)
        maps = sorted({key.rsplit("-", 1)[1] for t in self.trials for key in t.evaluations},
                      key=lambda m: (m != "train", m))
        blocks = []
        for m in maps:
            lines = ["| method | seeds | " + " | ".join(name for _, name in TABLE1_SPLITS) + " |",
                     "|---|---:|" + "---:|" * len(TABLE1_SPLITS)]
            for (_env, tasks), groups in self.panels().items():
                rows = []
                for label, trials in groups.items():
                    rows += self._table1_rows(tasks, label, trials, m, paper)
                if rows:
                    lines.append(f"| **{FAMILIES.get(tasks, tasks)}** | | | | |")
                    lines += rows
            if len(lines) > 2:
                blocks.append(f"Evaluated on the {'training map' if m == 'train' else f'{m} maps'}"
                              f":\n\n" + "\n".join(lines))
        return "\n\n".join(blocks)

    def _table1_rows(self, tasks: str, label: str, trials: list[TrialResults], maps: str,
                     paper: dict) -> list[str]:
        cells, seeds = [], 0
        for split, _ in TABLE1_SPLITS:
            found = [t.evaluations[f"{split}-{maps}"] for t in trials
                     if f"{split}-{maps}" in t.evaluations]
            seeds = max(seeds, len(found))
            reward = mean_ci(float(e["total_reward"]) for e in found)
            disc = mean_ci(float(e["discounted_return"]) for e in found)
            cells.append(f"{_cell(*reward)} ({_cell(*disc)})" if found else "–")
        if not seeds:
            return []
        rows = [f"| {display_name(label)}, ours | {seeds} | " + " | ".join(cells) + " |"]
        ref = [paper.get((tasks, label, split)) for split, _ in TABLE1_SPLITS]
        if maps == "train" and any(ref):
            cells = [f"{r[0]} ({r[1]})" if r else "–" for r in ref]
            rows.append(f"| {display_name(label)}, paper | 30 | " + " | ".join(cells) + " |")
        return rows

    def suite_tables(self) -> str:
        """Per formula suite and map split: each formula's success rate (finite tasks) or
        accepting visits per episode (infinite ones), mean ± 90% CI over seeds, per method."""
        keys = sorted({key for t in self.trials for key in t.suites})
        blocks = []
        for key in keys:
            groups = {label: [t.suites[key] for t in trials if key in t.suites]
                      for groups in self.panels().values() for label, trials in groups.items()}
            groups = {label: found for label, found in groups.items() if found}
            first = next(iter(groups.values()))[0]
            random = self._random_suite(first)
            env = next(t.config["env"] for t in self.trials if key in t.suites)
            found_published = [self.published.get((env, f["formula"]), {})
                               for f in first["formulas"]]
            methods = list(dict.fromkeys(m for row in found_published for m in row))
            published = [[row.get(m) for row in found_published] for m in methods]
            seeds = {p.seeds for column in published for p in column if p}
            head = ("| line | formula | measure | " + " | ".join(
                f"{display_name(label)} ({len(found)})" for label, found in groups.items())
                + (f" | random ({random['runs']})" if random else "")
                + "".join(f" | {m}, published ({'/'.join(map(str, sorted(seeds)))})"
                          for m in methods) + " |")
            width = len(groups) + bool(random) + len(methods)
            lines = [head, "|---:|---|---|" + "---:|" * width]
            for i, formula in enumerate(first["formulas"]):
                measure = _measure(formula)
                cells = [_cell(*mean_ci(float(f["formulas"][i][measure]) for f in found
                                        if f["formulas"][i][measure] is not None))
                         for found in groups.values()]
                if random:
                    row = random["per_formula"][i]
                    cells.append(_cell(float(row[measure]), float(row[f"{measure}_ci90"])))
                cells += [_published_cell(column[i]) for column in published]
                text = formula["formula"].replace("|", "\\|")   # not a column break
                lines.append(f"| {formula['line']} | `{text}` | "
                             f"{'visits' if measure == 'accepting_visits' else 'success'} | "
                             + " | ".join(cells) + " |")
            lines += _suite_means(groups, random, published)
            note = (f"; random: a uniform policy over the world's actions in the same runs' "
                    f"envs, `{RANDOM_DIR}/{suite_file(first['suite'], first['maps'])}`"
                    if random else "")
            if methods:
                note += (f"; published: the figures that come with DeepLTL's code "
                         f"(`{PUBLISHED_FILE}` in the reference folder: their own protocol and "
                         f"worlds, mean ± 90% CI over their seeds)")
            actions = "greedy" if first.get("deterministic") else "sampled"
            blocks.append(f"Suite `{first['suite']}`, maps `{first['maps']}`, {actions} "
                          f"actions, {first['episodes']} episodes per formula per seed (seeds "
                          f"in parentheses){note}:\n\n"
                          + "\n".join(lines))
        return "\n\n".join(blocks)

    def _random_suite(self, first: dict[str, Any]) -> dict[str, Any] | None:
        """The random policy's ``ltlrl evaluate --random --json`` output on the same suite and
        maps as the trial record ``first``, from ``<results>/random/suite-<name>-<maps>.json``,
        if it is there and played the same formulas."""
        path = self.folder / RANDOM_DIR / suite_file(first["suite"], first["maps"])
        if not path.is_file():
            return None
        random = json.loads(path.read_text())
        played = [(f["line"], f["formula"]) for f in random.get("per_formula", [])]
        if played != [(f["line"], f["formula"]) for f in first["formulas"]]:
            raise UserError(f"{path} played other formulas than the trials' suite "
                            f"{first['suite']!r}; "
                            "evaluate it again with ltlrl evaluate --random --json")
        return random

    def build(self, image_dir: Path, link_from: Path, draw: bool = True) -> Report:
        """The markdown (image links relative to ``link_from``) and, with ``draw``, its images
        in ``image_dir``."""
        what = "discounted return" if self.metric == "discounted_return_mean" else "total reward"
        scale = self.experiment.get("scale")
        source = self.experiment.get("source", "")
        command = (f"`ltlrl sweep {source}" + (f" --scale {scale}" if scale else "") +
                   f"`, then `ltlrl report {self.folder}`") if source else \
            f"`ltlrl report {self.folder}`"
        parts = [f"### {self.name}" + (f": {self.experiment['description']}"
                                       if self.experiment.get("description") else ""), "",
                 f"Reproduce with {command}. Each curve: training {what} per update, "
                 f"smoothed over {self.smoothing} updates, mean and 90% CI over seeds. A table "
                 "cell at x M frames is each seed's mean over the updates logged between 0.9x "
                 "and 1.1x M frames, then the mean ± 90% Student-t CI over seeds (n=k: only k "
                 "of the row's seeds reach x); the paper's rows are its points interpolated "
                 "at x.", ""]
        images = []
        for (env, tasks), groups in self.panels().items():
            frames = sorted({int(t.log[-1]["frames"]) for ts in groups.values() for t in ts
                             if t.log})
            image = image_dir / f"{self.name}-{env}-{tasks}.png"
            if draw:
                self.figure(env, tasks, groups, image)
            images.append(image)
            link = os.path.relpath(image, link_from)
            parts += [f"#### {env}, {tasks}", "",
                      f"Trained to {'/'.join(f'{f / 1e6:.3g}M' for f in frames)} frames; "
                      f"reference: {self.reference_source(env, tasks, groups)}.", "",
                      self.curve_table(env, tasks, groups), "", f"![{env} {tasks}]({link})", ""]
        table = self.table1() if self.spec.get("table", True) else ""
        if table:
            ev = self.experiment.get("evaluation") or {}
            episodes = ev.get("episodes", "?")
            actions = "greedy" if ev.get("deterministic") else "sampled"
            parts += ["#### Table 1 format", "",
                      f"Total reward ± 90% CI over seeds, then the discounted return ± CI in "
                      f"parentheses; {episodes} episodes per split per seed ({actions} actions). "
                      "The paper's rows: 30 seeds, 100 episodes, 20M frames.", "", table, ""]
        suites = self.suite_tables()
        if suites:
            parts += ["#### Formula suites", "",
                      "Success rate for finite-horizon (co-safe) formulas, accepting visits per "
                      "episode for infinite-horizon ones (`ltlrl evaluate --formulas`), mean ± "
                      "90% CI over seeds.", "", suites, ""]
        return Report(self.name, "\n".join(parts).rstrip() + "\n", images)


def replace_section(doc: Path, marker: str, body: str) -> None:
    """Put ``body`` between ``<!-- MARKER -->`` and ``<!-- /MARKER -->`` in ``doc`` (appending
    the markers if absent), atomically."""
    begin, end = f"<!-- {marker} -->", f"<!-- /{marker} -->"
    block = f"{begin}\n{body.strip()}\n{end}"
    old = doc.read_text() if doc.exists() else ""
    if begin in old and end in old:
        new = old[:old.index(begin)] + block + old[old.index(end) + len(end):]
    else:
        new = (old.rstrip("\n") + "\n\n" if old.strip() else "") + block + "\n"
    with atomic_output(doc) as tmp:
        tmp.write_text(new)


def write_report(folder: str | Path, doc: str | Path | None = None,
                 reference_dir: str | Path | None = None, training: bool = False) -> Report:
    """Write ``<folder>/report.md`` and its figures; with ``doc``, also the section
    ``<!-- report:NAME -->`` of that document (links relative to it). With ``training``, the
    report also draws the trials still training (``runs/<experiment>/`` beside the results
    folder's ``results/``) and goes to that runs folder instead: never to the committed
    results, nor to ``doc``."""
    folder = Path(folder)
    if training and doc is not None:
        raise UserError("a report with the trials still training is not for a document: "
                        "leave out --doc (or --training)")
    runs = folder.resolve().parent.parent / "runs" / folder.name if training else None
    builder = ReportBuilder(folder, reference_dir, runs)
    out = runs or folder
    report = builder.build(out, out)
    with atomic_output(out / "report.md") as tmp:
        tmp.write_text(report.markdown)
    if doc is not None:
        doc = Path(doc)
        linked = builder.build(folder, doc.parent, draw=False)
        replace_section(doc, f"report:{report.name}", linked.markdown)
    return report
