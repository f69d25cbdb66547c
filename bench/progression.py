"""Progression throughput on the paper's task families with LetterWorld-like traces.

Run: ``.venv/bin/python bench/progression.py [--tasks N] [--profile] [--no-write]``.

Workload: ``--tasks`` tasks from each of the ``partially-ordered`` and ``avoidance`` presets
(12 letters), each with a trace of one letter or nothing per step, 75 steps or until the task
progresses to true/false. Letters are half the time one that makes progress (myopic choice),
otherwise uniform, so the tasks really get solved or failed. The same (task, trace) list is
run through:

* ``ltlcore`` cold: a fresh ``Progressor`` (empty cache, simplifier on every result);
* ``ltlcore`` warm: the same workload again with the cache filled;
* a baseline: Definition 3.1 on nested tuples (LTL2Action's representation), recursive,
  no cache, no simplification beyond folding the constants true/false.

Results (calls/s, ratios against the baseline measured in the same process) replace the
``bench:progression`` section of docs/performance.md unless ``--no-write``.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import os
import platform
import pstats
import random
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from report import PERFORMANCE, replace_section  # noqa: E402

from ltlcore import progression, simplifier, tasks  # noqa: E402
from ltlcore.formula import Formula, Op  # noqa: E402
from ltlrl.envs.myopic import myopic_vector  # noqa: E402

FAMILIES = ("partially-ordered", "avoidance")
MAX_STEPS = 75
TARGET_WARM, TARGET_RATIO, TARGET_COLD = 1_000_000, 5.0, 50_000
EMPTY: frozenset[str] = frozenset()

Workload = list[tuple[Formula, list[frozenset[str]]]]


# --------------------------------------------------------------------------- workload
def letterworld_trace(task: Formula, letters: tuple[str, ...], rng: random.Random,
                      idle: float = 0.5, greedy: float = 0.25) -> list[frozenset[str]]:
    """A trace of single letters or empty steps until the task is decided or 75 steps.

    ``idle``: chance of an empty step (about half of LetterWorld's cells hold no letter);
    ``greedy``: chance that a letter step takes a letter that makes progress (myopic choice).
    """
    steps: list[frozenset[str]] = []
    singles = {p: frozenset((p,)) for p in letters}
    f = task
    while len(steps) < MAX_STEPS and not f.is_constant:
        if rng.random() < idle:
            step = EMPTY
        else:
            helpful = [p for p, v in zip(letters, myopic_vector(f, letters)) if v > 0]
            pick = rng.choice(helpful) if helpful and rng.random() < greedy else rng.choice(letters)
            step = singles[pick]
        steps.append(step)
        f = progression.progress(f, step)
    return steps


def build_workload(family: str, n: int, seed: int, idle: float, greedy: float) -> Workload:
    """``n`` tasks of a preset with their traces (deterministic in ``seed``)."""
    sampler = tasks.preset(family)
    rng = random.Random(f"{family}:{seed}")
    return [(t, letterworld_trace(t, sampler.propositions, rng, idle, greedy))
            for t in (sampler.sample(rng) for _ in range(n))]


def clear_caches() -> None:
    """Empty the default progression cache and any simplifier cache."""
    progression.clear_cache()
    for owner in (simplifier, simplifier.simplify):
        for name in ("clear_caches", "clear_cache", "cache_clear"):
            fn = getattr(owner, name, None)
            if callable(fn):
                fn()
    gc.collect()


# --------------------------------------------------------------------------- baseline
def to_tuples(f: Formula) -> Any:
    """LTL2Action's nested tuples: atoms as str, binary ('and', x, y), ('eventually', x), ..."""
    names = {Op.NOT: "not", Op.NEXT: "next", Op.EVENTUALLY: "eventually", Op.ALWAYS: "always",
             Op.AND: "and", Op.OR: "or", Op.UNTIL: "until"}

    def step(node: Formula, kids: tuple[Any, ...]) -> Any:
        if node.op is Op.AP:
            return node.name
        if node.op is Op.TRUE or node.op is Op.FALSE:
            return "True" if node.op is Op.TRUE else "False"
        if node.op not in names:
            raise ValueError(f"baseline has no rule for {node.op.name}")
        out = kids[-1]
        for k in reversed(kids[:-1]):  # n-ary -> right-nested binary
            out = (names[node.op], k, out)
        return out if len(kids) > 1 else (names[node.op], kids[0])

    return f.fold(step)


def _and(x: Any, y: Any) -> Any:
    if x == "False" or y == "False":
        return "False"
    if x == "True":
        return y
    if y == "True":
        return x
    return ("and", x, y)


def _or(x: Any, y: Any) -> Any:
    if x == "True" or y == "True":
        return "True"
    if x == "False":
        return y
    if y == "False":
        return x
    return ("or", x, y)


def tuple_progress(f: Any, sigma: frozenset[str]) -> Any:
    """Definition 3.1 (plus F, G, |) on tuples, folding only the constants true/false."""
    if type(f) is str:
        if f == "True" or f == "False":
            return f
        return "True" if f in sigma else "False"
    op = f[0]
    if op == "not":
        r = tuple_progress(f[1], sigma)
        return "False" if r == "True" else "True" if r == "False" else ("not", r)
    if op == "and":
        return _and(tuple_progress(f[1], sigma), tuple_progress(f[2], sigma))
    if op == "or":
        return _or(tuple_progress(f[1], sigma), tuple_progress(f[2], sigma))
    if op == "next":
        return f[1]
    if op == "eventually":
        return _or(tuple_progress(f[1], sigma), f)
    if op == "always":
        return _and(tuple_progress(f[1], sigma), f)
    if op == "until":
        return _or(tuple_progress(f[2], sigma), _and(tuple_progress(f[1], sigma), f))
    raise ValueError(f"unknown operator {op!r}")


def tuple_size(f: Any) -> int:
    """Number of nodes of a tuple formula (iterative)."""
    n, stack = 0, [f]
    while stack:
        x = stack.pop()
        n += 1
        if type(x) is tuple:
            stack.extend(x[1:])
    return n


# --------------------------------------------------------------------------- timing
def run_formulas(workload: Workload, prog: Callable[[Formula, frozenset[str]], Formula]) -> float:
    """Seconds to progress every task through its trace."""
    start = time.process_time()
    for f, trace in workload:
        for step in trace:
            f = prog(f, step)
    return time.process_time() - start


def run_tuples(workload: list[tuple[Any, list[frozenset[str]]]]) -> float:
    """Seconds for the baseline on the same workload."""
    start = time.process_time()
    for f, trace in workload:
        for step in trace:
            f = tuple_progress(f, step)
    return time.process_time() - start


def measure(workload: Workload, repeats: int) -> dict[str, float]:
    """calls/s cold (fresh cache), warm (best of ``repeats``) and baseline (best of ``repeats``)."""
    calls = sum(len(t) for _, t in workload)
    colds, warms = [], []
    for _ in range(repeats):
        clear_caches()
        p = progression.Progressor()
        colds.append(run_formulas(workload, p.progress))
        warms.append(min(run_formulas(workload, p.progress) for _ in range(repeats)))
    tuple_workload = [(to_tuples(f), t) for f, t in workload]
    base = min(run_tuples(tuple_workload) for _ in range(repeats))
    return {"calls": calls, "cold": calls / statistics.median(colds),
            "warm": calls / min(warms), "baseline": calls / base}


def agreement(workload: Workload) -> tuple[int, float, float]:
    """Tasks whose final verdict (true/false/open) differs between ltlcore and the baseline,
    and the mean formula size along the traces for both."""
    mismatches, ours, theirs, n = 0, 0, 0, 0
    for f, trace in workload:
        g = to_tuples(f)
        for step in trace:
            f, g = progression.progress(f, step), tuple_progress(g, step)
            ours, theirs, n = ours + f.size, theirs + tuple_size(g), n + 1
        verdict = "True" if f.op is Op.TRUE else "False" if f.op is Op.FALSE else "open"
        mismatches += verdict != (g if isinstance(g, str) else "open")
    return mismatches, ours / max(n, 1), theirs / max(n, 1)


def profile_cold(workload: Workload, top: int = 15) -> str:
    """cProfile of one cold run, the functions with the most own time."""
    clear_caches()
    p = progression.Progressor()
    prof = cProfile.Profile()
    prof.enable()
    run_formulas(workload, p.progress)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(top)
    return buf.getvalue()


# --------------------------------------------------------------------------- report
def render(results: dict[str, dict[str, float]], checks: dict[str, tuple[int, float, float]],
           args: argparse.Namespace) -> str:
    """The markdown section: workload, table, ratios, targets."""
    cmd = (f".venv/bin/python bench/progression.py --tasks {args.tasks} --seed {args.seed} "
           f"--repeats {args.repeats} --idle {args.idle} --greedy {args.greedy}")
    lines = [
        "## LTL progression (`bench/progression.py`)",
        "",
        f"Reproduce: `{cmd}`  ",
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()} "
        f"({platform.python_implementation()}); measured {time.strftime('%Y-%m-%d')}.",
        "",
        f"Workload: {args.tasks} tasks per family (12 letters), LetterWorld-like traces (one letter or "
        f"none per step, {MAX_STEPS} steps or until true/false; a step is empty with probability "
        f"{args.idle}, else a letter that makes progress with probability {args.greedy} or a uniform "
        "letter). Cold = fresh `Progressor` (empty cache, `simplify` on each result); warm = the "
        "same workload with the cache filled; baseline = Definition 3.1 on nested tuples, no cache, "
        "only true/false folding. calls/s = progression steps per CPU second of this process "
        "(`time.process_time`, so other load on the shared machine does not count).",
        "",
        "| workload | calls | cold (calls/s) | warm (calls/s) | tuple baseline (calls/s) | warm / baseline | cold / baseline | mean size ltlcore / baseline | verdict mismatches |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in results.items():
        mism, ours, theirs = checks[name]
        lines.append(
            f"| {name} | {r['calls']:,} | {r['cold']:,.0f} | {r['warm']:,.0f} | {r['baseline']:,.0f} "
            f"| {r['warm'] / r['baseline']:.1f}x | {r['cold'] / r['baseline']:.2f}x "
            f"| {ours:.1f} / {theirs:.1f} | {mism} |"
        )
    total = results["all"]
    ok = lambda b: "met" if b else "**missed**"  # noqa: E731
    lines += [
        "",
        f"Targets (all tasks): warm >= {TARGET_WARM:,}/s: {ok(total['warm'] >= TARGET_WARM)}; "
        f"warm >= {TARGET_RATIO:.0f}x baseline: {ok(total['warm'] >= TARGET_RATIO * total['baseline'])}; "
        f"cold >= {TARGET_COLD:,}/s: {ok(total['cold'] >= TARGET_COLD)}.",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Build the workload, time it, print and (optionally) record the results."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", type=int, default=500, help="tasks per family (default 500)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3, help="timing repetitions (default 3)")
    ap.add_argument("--idle", type=float, default=0.5, help="chance of an empty step (0.5)")
    ap.add_argument("--greedy", type=float, default=0.25,
                    help="chance a letter step makes progress (0.25)")
    ap.add_argument("--profile", action="store_true", help="print a cProfile of a cold run")
    ap.add_argument("--no-write", action="store_true", help="do not update docs/performance.md")
    ap.add_argument("--doc", type=Path, default=PERFORMANCE)
    args = ap.parse_args(argv)
    if args.tasks < 1 or args.repeats < 1:
        ap.error("--tasks and --repeats must be >= 1")
    if not (0 <= args.idle <= 1 and 0 <= args.greedy <= 1):
        ap.error("--idle and --greedy are probabilities in [0, 1]")

    workloads = {fam: build_workload(fam, args.tasks, args.seed, args.idle, args.greedy)
                 for fam in FAMILIES}
    workloads["all"] = [x for fam in FAMILIES for x in workloads[fam]]
    checks = {name: agreement(w) for name, w in workloads.items()}
    results = {name: measure(w, args.repeats) for name, w in workloads.items()}
    body = render(results, checks, args)
    print(body)
    if args.profile:
        print("\nProfile of one cold run (all tasks):\n" + profile_cold(workloads["all"]))
    if not args.no_write:
        replace_section("progression", body, args.doc)
        print(f"\nwrote the bench:progression section of {args.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
