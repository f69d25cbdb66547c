"""``ltlrl evaluate RUN...``: total reward, discounted return and success rates (paper Table 1)."""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..evaluation import (
    MAP_SPLITS,
    SPLITS,
    aggregate,
    evaluate,
    evaluate_formulas,
    format_table,
    mean_ci,
    random_run,
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate trained runs on a task split",
                       description="Evaluate trained runs: total reward, discounted return and "
                                   "success rates on a task split (the paper's Table 1).")
    p.add_argument("runs", nargs="+", metavar="RUN", help="run directories (one per seed)")
    p.add_argument("--tasks", default="iid",
                   help=f"task split: {', '.join(SPLITS)} or any task preset (default iid)")
    p.add_argument("--formula", help="evaluate on this one task instead of a split "
                                      "(default: none, the --tasks split)")
    p.add_argument("--formulas", metavar="FILE",
                   help="evaluate on each formula of this file (one per line, '#' comments), "
                        "per formula and pooled; tasks that are not co-safe are scored by "
                        "accepting visits, and a run without ε-actions has the env take the "
                        "LDBA's jumps at once (default: none; e.g. "
                        "experiments/suites/infinite.ltl)")
    p.add_argument("--episodes", type=int, default=100, help="episodes per run (default 100)")
    p.add_argument("--seed", type=int, help="env seed (default: each run's training seed)")
    p.add_argument("--maps", choices=MAP_SPLITS, default="train",
                   help="LetterWorld: the run's training map (default) or fresh, unseen maps")
    p.add_argument("--deterministic", action="store_true", help="greedy actions, not sampled")
    p.add_argument("--random", action="store_true",
                   help="play a uniformly random policy in each run's env (its world, map, "
                        "tasks and action space) instead of its agent: the reference row; "
                        "it needs only the run's config.json, e.g. a committed result "
                        "(default: the agent)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead")
    p.add_argument("--record", metavar="RESULTS",
                   help="with --formulas and --seed: also write each run's results, as a sweep "
                        "records a suite (suite-<file name>-<maps>[-greedy].json), into "
                        "RESULTS/<run folder name>/, that trial's committed results, so that "
                        "`ltlrl report RESULTS` tables them (default: none)")
    p.add_argument("--video", metavar="OUT.gif",
                   help="also record a few episodes of the first run (default: no video)")
    p.set_defaults(func=run)


def _group_label(run) -> str:
    cfg = run.config
    return f"{cfg.method} ({cfg.env}, {cfg.env_tasks or 'its own tasks'})"


def _config_only(path: Path):
    """A run with its config and no policy (``--random`` replaces it)."""
    from .. import artefacts
    from ..training.checkpoint import Run
    from ..training.runfiles import read_config

    path = artefacts.resolve(path)
    return Run(read_config(path)[0], None, path)   # type: ignore[arg-type]


def run(args: argparse.Namespace) -> int:
    from ..training.checkpoint import load_run

    if args.random:   # only the run's config counts: a committed result (no weights) will do
        runs = [random_run(_config_only(Path(p))) for p in args.runs]
    else:
        runs = [load_run(Path(p)) for p in args.runs]
    if args.record:
        _check_record(args, runs)
    if args.formulas:
        return run_suite(runs, args)
    per_run, groups = {}, defaultdict(list)
    for r in runs:
        stats = evaluate(r, tasks=args.tasks, episodes=args.episodes, seed=args.seed,
                         deterministic=args.deterministic, formula=args.formula, maps=args.maps)
        per_run[str(r.path)] = stats
        groups[_group_label(r)].append(stats)
    split = args.formula or args.tasks
    if args.json:
        print(json.dumps(_finite(_as_json(split, args.maps, per_run, groups)), indent=2,
                         allow_nan=False))
    else:
        rows = {path: aggregate([s]) for path, s in per_run.items()}
        if len(runs) > 1:
            rows.update({f"{label}: {len(v)} runs": aggregate(v) for label, v in groups.items()})
        print(f"tasks: {split}, maps: {args.maps}, {args.episodes} episodes per run "
              "(± = 90% CI over runs)")
        print(format_table(rows))
    if args.video:
        from ..video import record_episodes

        out = record_episodes(runs[0], args.video, split=args.tasks, formula=args.formula)
        print(f"video: {out}")
    return 0


def _flat(table: dict) -> dict:
    """``{metric: mean, metric_ci90: half-width}`` from an ``aggregate`` table."""
    out = {k: v["mean"] for k, v in table.items()}
    out.update({f"{k}_ci90": v["ci90"] for k, v in table.items() if k not in ("runs", "episodes")})
    return out


def _as_json(split: str, maps: str, per_run: dict, groups: dict) -> dict:
    """Pooled metrics at the top level, then per group of seeds and per run."""
    return {
        "tasks": split,
        "maps": maps,
        **_flat(aggregate(list(per_run.values()))),
        "groups": {label: _flat(aggregate(v)) for label, v in groups.items()},
        "per_run": {path: s.summary() for path, s in per_run.items()},
    }


def _finite(value):
    """NaN (no data, or a CI from one run) becomes JSON null."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


FINITE_METRICS = ("success_rate", "violation_rate", "mean_steps_to_success")
INFINITE_METRICS = ("accepting_visits", "never_violated")


def _record_dir(args: argparse.Namespace, run: Any) -> Path:
    return Path(args.record) / Path(run.path).name


def _check_record(args: argparse.Namespace, runs: list) -> None:
    """``--record``: a suite of the agents' own, with a stated seed, into trial folders that
    exist, before anything is played."""
    if not args.formulas or args.random or args.seed is None:
        raise UserError("--record writes suite results: it needs --formulas FILE and --seed N "
                        "(the record states its seed), and not --random")
    for r in runs:
        folder = _record_dir(args, r)
        if not (folder / "config.json").is_file():
            raise UserError(f"--record: {folder} is not a trial's results folder (no "
                            f"config.json); RESULTS must hold a folder named as the run "
                            f"{Path(r.path).name!r}")


def run_suite(runs: list, args: argparse.Namespace) -> int:
    """``--formulas FILE``: every formula for every run, then pooled over runs and formulas."""
    results = [evaluate_formulas(r, args.formulas, episodes=args.episodes, seed=args.seed,
                                 deterministic=args.deterministic, maps=args.maps) for r in runs]
    if args.record:
        from ..atomic_write import atomic_output
        from ..experiments.files import suite_file
        from ..experiments.sweep import suite_record

        suite = Path(args.formulas).stem
        for r, per_run in zip(runs, results):
            path = _record_dir(args, r) / suite_file(suite, args.maps, args.deterministic)
            with atomic_output(path) as tmp:
                tmp.write_text(suite_record(suite, per_run, args.maps, args.episodes,
                                            args.seed, args.deterministic))
    rows: list[dict[str, Any]] = []
    for i, (line, _) in enumerate(results[0]):
        stats = [per_run[i][1] for per_run in results]
        infinite = bool(stats[0].visits)
        table = aggregate(stats)
        metrics = INFINITE_METRICS if infinite else FINITE_METRICS
        rows.append({"line": line.line, "formula": line.text,
                     "kind": "infinite" if infinite else "finite",
                     **{m: table[m]["mean"] for m in metrics},
                     **{f"{m}_ci90": table[m]["ci90"] for m in metrics},
                     "per_run": {str(r.path): s.summary() for r, s in zip(runs, stats)}})
    pooled = {kind: {m: mean_ci(row[m] for row in rows if row["kind"] == kind)[0]
                     for m in metrics}
              for kind, metrics in (("finite", FINITE_METRICS), ("infinite", INFINITE_METRICS))
              if any(row["kind"] == kind for row in rows)}
    if args.json:
        print(json.dumps(_finite({"formulas": str(args.formulas), "maps": args.maps,
                                  "episodes": args.episodes, "runs": len(runs),
                                  "pooled": pooled, "per_formula": rows}),
                         indent=2, allow_nan=False))
    else:
        print(f"formulas: {args.formulas}, maps: {args.maps}, {args.episodes} episodes per run "
              f"and formula, {len(runs)} run(s) (± = 90% CI over runs)")
        print(format_suite(rows, pooled))
    return 0


def _num(value: float, ci: float = math.nan, digits: int = 2) -> str:
    """A mean with its CI half-width, or '-' for no data."""
    if math.isnan(value):
        return "-"
    return f"{value:.{digits}f}" + ("" if math.isnan(ci) else f" ± {ci:.{digits}f}")


def format_suite(rows: list[dict], pooled: dict) -> str:
    """One line per formula (finite: success, violation, steps; infinite: visits, never
    violated), then the pooled means per kind."""
    head = ("line", "formula", "success", "violation", "steps", "visits", "never violated")
    body = [head]
    for row in rows:
        cells = [str(row["line"]), row["formula"]]
        for metric, digits in (("success_rate", 2), ("violation_rate", 2),
                               ("mean_steps_to_success", 1), ("accepting_visits", 2),
                               ("never_violated", 2)):
            cells.append(_num(row[metric], row[f"{metric}_ci90"], digits)
                         if metric in row else "")
        body.append(tuple(cells))
    for kind, means in pooled.items():
        cells = ["", f"mean over {kind} formulas"]
        for metric, digits in (("success_rate", 2), ("violation_rate", 2),
                               ("mean_steps_to_success", 1), ("accepting_visits", 2),
                               ("never_violated", 2)):
            cells.append(_num(means[metric], digits=digits) if metric in means else "")
        body.append(tuple(cells))
    widths = [max(len(r[i]) for r in body) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in body]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
