"""Training benchmark: end-to-end PPO frames/s per method on LetterWorld (paper presets),
with the share of time in env stepping, progression, formula encoding and the PPO update.

    .venv/bin/python bench/training.py [--methods gnn gru ...] [--updates 4] [--threads 1]
                                       [--env letterworld] [--write-docs]

``--env zones`` times ZoneEnv's Avoidance tasks at Table 4's presets instead (section
``training-zones``); there progression happens inside each env's step and counts as env step.

The GNN is also timed with the tree-by-tree reference encoder (the baseline). ``--write-docs``
replaces the ``bench:training`` section of docs/performance.md (atomically). For a "before"
column, copy ``bench/{training,harness,report}.py`` into an older checkout, run it there with
``--json rows.json``, then run this one with ``--before rows.json``.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import Bench  # noqa: E402
from report import publish  # noqa: E402


class Timers:
    """Accumulated seconds per phase (nested phases are subtracted by the caller)."""

    def __init__(self):
        self.total: dict[str, float] = {}

    def wrap(self, obj, name: str, phase: str):
        """Replace ``obj.name`` by a timed version."""
        fn = getattr(obj, name)

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.total[phase] = self.total.get(phase, 0.0) + time.perf_counter() - t0
        setattr(obj, name, timed)


def bench_method(method: str, updates: int, threads: int, tree_by_tree: bool = False,
                 maps: str | None = None, env: str = "letterworld") -> dict:
    """Frames/s and phase shares of ``updates`` PPO updates (after one warm-up update)."""
    bench = Bench.build(method, threads, maps=maps, env=env)
    net = getattr(bench.model, "net", bench.model)   # seq: the planner's actor-critic
    enc = net.ltl_module
    if tree_by_tree:
        enc.encode_distinct = enc.encode_tree_by_tree
    timers = Timers()
    timers.wrap(bench.envs, "step", "env")
    import ltlrl.envs.vector as vec
    timers.wrap(vec, "progress", "progression")
    if enc is not None:
        for name in ("forward", "embed_formulas"):
            if hasattr(enc, name):
                timers.wrap(enc, name, "encoding")
    bench.cycle()  # warm-up
    timers.total.clear()
    rollout = update = 0.0
    cpu_start = time.process_time()  # this process's CPU seconds: robust to other load
    for _ in range(updates):
        r, u = bench.cycle()
        rollout += r; update += u
    cpu = time.process_time() - cpu_start
    bench.close()
    total = rollout + update
    t = timers.total
    env_only = t.get("env", 0.0) - t.get("progression", 0.0)
    frames = updates * bench.frames_per_update
    return {"method": method + (" (tree-by-tree)" if tree_by_tree else "")
            + (f" ({maps} maps)" if maps else ""),
            "fps": frames / total, "cpu_fps": frames / cpu,
            "env": env_only / total, "progression": t.get("progression", 0.0) / total,
            "encoding": t.get("encoding", 0.0) / total, "update": update / total,
            "rollout_other": (rollout - t.get("env", 0.0)) / total,
            "frames_per_update": bench.frames_per_update}


def table(rows: list[dict], before: dict[str, dict] | None = None) -> str:
    """A Markdown table of the results (with "before" frames/s columns when given)."""
    extra = " frames/s before | frames/CPU-s before |" if before else ""
    head = (f"| method | frames/s | frames/CPU-s |{extra} env step | progression | encoding (rollout+update) | "
            f"PPO update (all) | rollout rest |\n|---|---:|---:|{'---:|---:|' if before else ''}"
            "---:|---:|---:|---:|---:|\n")
    def old(r: dict) -> str:
        if not before:
            return ""
        if r["method"] not in before:
            return " – | – |"
        b = before[r["method"]]
        return f" {b['fps']:,.0f} | {b.get('cpu_fps', float('nan')):,.0f} |"
    body = "".join(
        f"| {r['method']} | {r['fps']:,.0f} | {r.get('cpu_fps', float('nan')):,.0f} |{old(r)} "
        f"{r['env']:.0%} | {r['progression']:.0%} | "
        f"{r['encoding']:.0%} | {r['update']:.0%} | {max(r['rollout_other'], 0):.0%} |\n" for r in rows)
    return head + body


WORLD_NAMES = {"letterworld": "LetterWorld", "zones": "ZoneEnv"}
DEFAULT_METHODS = ["gnn", "gru", "lstm", "myopic", "gru-noprog", "no-ltl"]


def section(rows: list[dict], updates: int, threads: int, load: float,
            before: dict[str, dict] | None = None, before_file: str | None = None,
            env: str = "letterworld", flags: str = "") -> str:
    """The docs section for measured ``rows`` (``load``: the load average when they were;
    ``flags``: the command's other options, e.g. ``--methods gnn seq --no-baseline``)."""
    frames = sorted({r["frames_per_update"] for r in rows if "frames_per_update" in r})
    flag = ("" if env == "letterworld" else f" --env {env}") + (f" {flags}" if flags else "")
    return (f"{WORLD_NAMES[env]}, Avoidance tasks, the paper's presets "
            f"({' or '.join(f'{f:,}' for f in frames)} frames/update, 16 envs), {updates} updates "
            f"after one warm-up, torch threads={threads}, {os.cpu_count()} CPU cores, "
            f"{platform.processor() or platform.machine()}, load average at the end {load:.1f}.\n"
            f"Command: `.venv/bin/python bench/training.py --updates {updates} --threads "
            f"{threads}{flag}`\n\n"
            + table(rows, before) +
            "\nShares are of the end-to-end time; encoding is counted inside rollout and update "
            "(its rollout part uses the per-formula embedding cache), env step excludes progression. "
            "frames/CPU-s counts this process's CPU time only, so it varies less with other load "
            "on the machine than frames/s (wall clock).\n"
            + (f"\n\"frames/s before\": rows of `--before {before_file}`, i.e. the same benchmark run "
               "on an earlier checkout just before this one, in the same session (the machine is "
               "shared: repeated runs vary by about ±15%).\n" if before else ""))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", default=DEFAULT_METHODS)
    parser.add_argument("--updates", type=int, default=4)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--no-baseline", action="store_true", help="skip the tree-by-tree GNN")
    parser.add_argument("--maps", choices=["fixed", "fresh"],
                        help="LetterWorld's map_mode for every method (default: each method's "
                        "own; seq trains on fresh maps, the paper's methods on one fixed map)")
    parser.add_argument("--env", choices=sorted(WORLD_NAMES), default="letterworld")
    parser.add_argument("--write-docs", action="store_true")
    parser.add_argument("--json", help="also save the rows as JSON here")
    parser.add_argument("--before", help="rows (--json output) of an earlier run/checkout, "
                        "shown as a 'frames/s before' column")
    args = parser.parse_args()
    before = None
    if args.before:
        import json
        before = {r["method"]: r for r in json.loads(Path(args.before).read_text())}
    rows = []
    for method in args.methods:
        rows.append(bench_method(method, args.updates, args.threads, maps=args.maps,
                                 env=args.env))
        print(rows[-1], flush=True)
    if "gnn" in args.methods and not args.no_baseline:
        rows.append(bench_method("gnn", args.updates, args.threads, tree_by_tree=True,
                                 env=args.env))
        print(rows[-1], flush=True)
    if args.json:
        import json
        tmp = Path(args.json + ".tmp")
        tmp.write_text(json.dumps(rows, indent=1))
        os.replace(tmp, args.json)
    flags = ([f"--methods {' '.join(args.methods)}"] if args.methods != DEFAULT_METHODS else [])
    flags += (["--no-baseline"] if args.no_baseline else []) + (
        [f"--maps {args.maps}"] if args.maps else [])
    text = section(rows, args.updates, args.threads, os.getloadavg()[0], before, args.before,
                   args.env, " ".join(flags))
    name, title = (("training", "Training") if args.env == "letterworld" else
                   (f"training-{args.env}", f"Training on {WORLD_NAMES[args.env]}"))
    publish(name, title, text, args.write_docs)


if __name__ == "__main__":
    main()
