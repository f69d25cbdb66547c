"""Automata and decision procedures of ltlcore on the published corpus and the paper's tasks.

1. ``equivalent`` on all 543 pairs of ``equivalences.tsv`` (a proof or a witness each), CPU
   time per pair; baseline in the same process: the brute-force lasso search the corpus
   test uses (every small lasso up to 20,000 per pair plus 1,000 random ones), which can
   refute but never prove an equivalence.
2. ``to_buchi`` on the 335 formulas of ``formulas.tsv``: time, states, acceptance sets.
3. Progression DFAs (good prefixes) of tasks sampled from the paper's presets, before and
   after minimisation: over LetterWorld's alphabet (no letter or one of the 12) for every
   preset, and over the full alphabet ``2^atoms`` for the small presets.
4. ``to_ldba`` (``--ldba``, written to the ``bench:ldba`` section of docs/performance.md):
   DeepLTL's infinite-horizon task shapes (median of repeated builds, all letters and
   one-hot letters) and the 335 corpus formulas (one cold build each), sizes beside
   ``to_buchi``'s; the baseline in the same process is ``to_buchi`` of the same formula.

Times are ``time.process_time`` of this process (other load on the machine does not count);
run it under ``nice`` on a shared machine. Writes the ``bench:automata`` section of
docs/ltlcore.md unless ``--no-write``.

Usage: ``python bench/automata.py [--tasks 10] [--seed 0] [--no-write] [--ldba]``
"""

from __future__ import annotations

import argparse
import os
import platform
import random
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "tests"))

from report import replace_section  # noqa: E402

from ltlcore import tasks  # noqa: E402
from ltlcore.automata.buchi import to_buchi  # noqa: E402
from ltlcore.automata.decide import equivalent  # noqa: E402
from ltlcore.automata.dfa import to_dfa  # noqa: E402
from ltlcore.automata.errors import AutomatonTooLarge  # noqa: E402
from ltlcore.automata.ldba import to_ldba  # noqa: E402
from ltlcore.automata.reach_avoid import TooManySequences, reach_avoid  # noqa: E402
from ltlcore.parser import parse  # noqa: E402

DOC = ROOT / "docs" / "ltlcore.md"
PERFORMANCE = ROOT / "docs" / "performance.md"
# DeepLTL's (ICLR 2025) infinite-horizon task shapes: recurrence (patrol), persistence (stay),
# response, each with and without a safety constraint
DEEPLTL_SHAPES = ("G F a & G F b & G !c", "F G a", "F G a & G !b", "G F (a & (!b U c))",
                  "G(a -> F b)", "G F a & G F b & G F c & G F d & G !e", "F G a | F G b",
                  "G F a & F G !b", "G(a -> X(!a U b)) & G F a",
                  "F (a & F (b & F c)) & G !d")
LDBA_REPEATS = 7
PIPE = "\\|"
TARGET_LDBA_MEDIAN_MS, TARGET_LDBA_SMALL_S = 20.0, 1.0
CORPUS = Path(os.environ.get("LTL_CORPUS", ROOT.parent / "shared" / "data" / "ltl-corpus"))
TARGET_MEDIAN_MS, TARGET_TOTAL_S = 20.0, 60.0
FULL_ALPHABET_PRESETS = ("partially-ordered", "avoidance", "avoidance-depth",
                         "avoidance-conjuncts", "zones-avoidance")
FULL_ALPHABET_CAP = 1_000
LETTERWORLD_CAP = 5_000


def read_tsv(name: str) -> list[list[str]]:
    lines = (CORPUS / name).read_text(encoding="utf-8").splitlines()
    return [line.split("\t") for line in lines if line.strip()]


def percentile(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def bench_pairs() -> dict:
    """Decide every pair; time it; compare with the corpus verdict and the lasso baseline."""
    from test_corpus_equivalences import batches, canonical_atoms

    pairs = read_tsv("equivalences.tsv")
    times, base_times, wrong, refuted = [], [], 0, 0
    for left, right, verdict in pairs:
        a, b = parse(left), parse(right)
        t = time.process_time()
        answer = equivalent(a, b)
        times.append(time.process_time() - t)
        wrong += (answer is True) != (verdict == "equivalent")
        t = time.process_time()
        f, g, n = canonical_atoms(a, b)
        exhaustive, rand = batches(n)
        found = exhaustive.counterexample(f, g) or rand.counterexample(f, g)
        base_times.append(time.process_time() - t)
        refuted += found is not None
    return {"n": len(pairs), "times": times, "base": base_times, "wrong": wrong,
            "refuted": refuted, "not": sum(p[2] == "not" for p in pairs)}


def bench_buchi() -> dict:
    rows = read_tsv("formulas.tsv")
    times, states, sets, degen, capped = [], [], [], [], []
    for _, text in rows:
        f = parse(text)
        t = time.process_time()
        try:
            a = to_buchi(f)
        except AutomatonTooLarge as exc:
            capped.append(str(exc))
            continue
        times.append(time.process_time() - t)
        states.append(len(a.states))
        sets.append(len(a.acceptance))
        degen.append(len(a.degeneralize().states))
    return {"n": len(rows), "times": times, "states": states, "sets": sets,
            "degen": degen, "capped": capped}


def bench_tasks(n_tasks: int, seed: int) -> list[dict]:
    letterworld = [set()] + [{p} for p in tasks.LETTERS]
    out = []
    for name in tasks.PRESETS:
        sampler = tasks.preset(name)
        rng = random.Random(seed)
        formulas = [sampler.sample(rng) for _ in range(n_tasks)]
        for alphabet in ("LetterWorld", "full"):
            if alphabet == "full" and name not in FULL_ALPHABET_PRESETS:
                continue
            raw, small, secs, capped = [], [], [], 0
            for f in formulas:
                t = time.process_time()
                try:
                    d = (to_dfa(f, finite=False, letters=letterworld, max_states=LETTERWORLD_CAP)
                         if alphabet == "LetterWorld"
                         else to_dfa(f, finite=False, max_states=FULL_ALPHABET_CAP))
                    m = d.minimize()
                except AutomatonTooLarge:
                    capped += 1
                    continue
                secs.append(time.process_time() - t)
                raw.append(len(d))
                small.append(len(m))
            out.append({"preset": name, "alphabet": alphabet, "raw": raw, "min": small,
                        "secs": secs, "capped": capped, "n": len(formulas)})
            print(f"  {name} ({alphabet}): {len(raw)} built, {capped} over the cap",
                  file=sys.stderr)
    return out


def _stats(xs: list[float], scale: float = 1.0, fmt: str = ".1f") -> str:
    if not xs:
        return "-"
    return (f"{statistics.median(xs) * scale:{fmt}} / {percentile(xs, 0.95) * scale:{fmt}} / "
            f"{max(xs) * scale:{fmt}}")


def render(p: dict, b: dict, t: list[dict], args: argparse.Namespace) -> str:
    ms = [x * 1000 for x in p["times"]]
    total, base_total = sum(p["times"]), sum(p["base"])
    ok = lambda cond: "met" if cond else "**missed**"  # noqa: E731
    lines = [
        f"Measured with `nice -n 10 python bench/automata.py --tasks {args.tasks} --seed "
        f"{args.seed}` on a shared 2-core machine ({platform.python_implementation()} "
        f"{platform.python_version()}) while RL training runs used both cores, so times are "
        "the CPU time of the process (`time.process_time`), one pass in a fresh process "
        "(cold caches).",
        "",
        f"**Equivalence, {p['n']} corpus pairs** ({p['not']} not equivalent): wrong verdicts "
        f"{p['wrong']}. Per pair: median {statistics.median(ms):.2f} ms, 95th percentile "
        f"{percentile(ms, 0.95):.2f} ms, max {max(ms):.1f} ms; total {total:.2f} s. "
        f"Targets: median <= {TARGET_MEDIAN_MS:.0f} ms "
        f"{ok(statistics.median(ms) <= TARGET_MEDIAN_MS)}, "
        f"total <= {TARGET_TOTAL_S:.0f} s {ok(total <= TARGET_TOTAL_S)}.",
        f"Baseline (the corpus test's lasso search, same process): total {base_total:.2f} s, "
        f"so `equivalent` takes {total / base_total:.2f}x its time; the search refutes "
        f"{p['refuted']} pairs and proves none.",
        "",
        f"**Büchi automata, {b['n']} corpus formulas**: {len(b['times'])} built, "
        f"{len(b['capped'])} over the cap. Median / 95th percentile / max: time "
        f"{_stats(b['times'], 1000, '.2f')} ms; states {_stats(b['states'], 1, '.0f')}; "
        f"acceptance sets {_stats(b['sets'], 1, '.0f')}; states after degeneralisation "
        f"{_stats(b['degen'], 1, '.0f')}; total {sum(b['times']):.2f} s.",
        "",
        f"**Progression DFAs (good prefixes) of {args.tasks} sampled tasks per preset** "
        "(seed " f"{args.seed}). LetterWorld: the empty letter and the 12 single letters; "
        f"cap {LETTERWORLD_CAP} states; full: all `2^atoms` letters, cap {FULL_ALPHABET_CAP} "
        "states.",
        "",
        "| preset | alphabet | states before (median / p95 / max) | after minimisation "
        "| build + minimise s (median / p95 / max) | over cap |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for r in t:
        lines.append(
            f"| {r['preset']} | {r['alphabet']} | {_stats(r['raw'], 1, '.0f')} | "
            f"{_stats(r['min'], 1, '.0f')} | {_stats(r['secs'], 1, '.3f')} | "
            f"{r['capped']} / {r['n']} |")
    return "\n".join(lines)


def _timed(fn, *args, **kw) -> tuple[object, float]:
    t = time.process_time()
    out = fn(*args, **kw)
    return out, time.process_time() - t


def bench_ldba_shapes() -> list[dict]:
    """Each shape: LDBA and tableau sizes, the median of ``LDBA_REPEATS`` builds of each
    (warm caches, as an agent rebuilding tasks sees) and the first, cold one."""
    rows = []
    for text in DEEPLTL_SHAPES:
        f = parse(text)
        a, cold = _timed(to_ldba, f)
        one_hot = to_ldba(f, "one-hot")
        b, _ = _timed(to_buchi, f)
        times = [_timed(to_ldba, f)[1] for _ in range(LDBA_REPEATS)]
        base = [_timed(to_buchi, f)[1] for _ in range(LDBA_REPEATS)]
        try:
            seqs = len(reach_avoid(one_hot))
        except TooManySequences:
            seqs = -1
        forced = len(to_ldba(f, construction="breakpoint"))
        rows.append({"formula": text, "construction": a.construction, "states": len(a),
                     "forced": forced,
                     "one_hot": len(one_hot), "jumps": sum(map(len, a.jumps)),
                     "buchi": len(b.states), "cold": cold,
                     "median": statistics.median(times), "base": statistics.median(base),
                     "sequences": seqs})
    return rows


def bench_ldba_corpus() -> dict:
    """One cold ``to_ldba`` per corpus formula (default caps), and ``to_buchi`` beside it."""
    rows = read_tsv("formulas.tsv")
    out = {"n": len(rows), "times": [], "base": [], "states": [], "buchi": [], "capped": [],
           "slow_small": [], "constructions": {}, "times_small": [], "pairs": []}
    for _, text in rows:
        f = parse(text)
        try:
            a, secs = _timed(to_ldba, f)
        except AutomatonTooLarge as exc:
            out["capped"].append((len(f.atoms), str(exc)))
            continue
        try:
            b, base = _timed(to_buchi, f)
            out["base"].append(base)
            out["buchi"].append(len(b.states))
        except AutomatonTooLarge:
            pass
        out["times"].append(secs)
        out["states"].append(len(a))
        out["constructions"][a.construction] = out["constructions"].get(a.construction, 0) + 1
        if a.construction != "breakpoint":  # the same formula through the general construction
            try:
                out["pairs"].append((a.construction, len(a),
                                     len(to_ldba(f, construction="breakpoint")),
                                     a.is_deterministic))
            except AutomatonTooLarge:
                pass
        if len(f.atoms) <= 6:
            out["times_small"].append(secs)
            if secs > TARGET_LDBA_SMALL_S:
                out["slow_small"].append((secs, len(a), text))
    return out


def render_ldba(shapes: list[dict], corpus: dict) -> str:
    ok = lambda cond: "met" if cond else "**missed**"  # noqa: E731
    med = statistics.median(corpus["times"]) * 1000
    lines = [
        "## LDBAs (`bench/automata.py --ldba`)",
        "",
        f"Measured with `nice -n 10 .venv/bin/python bench/automata.py --ldba` on the shared "
        f"2-core machine ({platform.python_implementation()} {platform.python_version()}) "
        "while RL trainings ran; times are the process's CPU time (`time.process_time`). "
        "The baseline in the same process is `to_buchi` of the same formula (the tableau the "
        "LDBA is built from, or beside, for co-safe formulas), timed after `to_ldba`, so its "
        "simplifier caches are warm. The machine is noisy: repeated runs have differed by up "
        "to 2.5x in the totals.",
        "",
        f"**DeepLTL's infinite-horizon task shapes.** Time: the first (cold) build, and the "
        f"median of {LDBA_REPEATS} more (warm caches); ratio: that median over `to_buchi`'s "
        "median in the same process. Sequences: `reach_avoid` from the initial state of the "
        "one-hot LDBA.",
        "",
        "| formula | construction | LDBA states (all / one-hot) | forced `breakpoint` states "
        "| ε-jumps | `to_buchi` states | cold ms | median ms | ratio to `to_buchi` | sequences |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in shapes:
        cell = r["formula"].replace("|", PIPE)  # a bare | would split the table cell
        lines.append(
            f"| `{cell}` | {r['construction']} | {r['states']} / {r['one_hot']} | "
            f"{r['forced']} | {r['jumps']} | {r['buchi']} | {r['cold'] * 1000:.2f} | {r['median'] * 1000:.3f} "
            f"| {r['median'] / max(r['base'], 1e-9):.1f}x | {r['sequences']} |")
    small = corpus["times_small"]
    lines += [
        "",
        f"**The {corpus['n']} corpus formulas** (one cold build each, default caps): "
        f"{len(corpus['times'])} built, {len(corpus['capped'])} over a cap; constructions "
        + ", ".join(f"{k} {v}" for k, v in sorted(corpus["constructions"].items()))
        + f". Time median / 95th percentile / max: {_stats(corpus['times'], 1000, '.2f')} ms "
        f"(target median <= {TARGET_LDBA_MEDIAN_MS:.0f} ms {ok(med <= TARGET_LDBA_MEDIAN_MS)}); "
        f"total {sum(corpus['times']):.1f} s against {sum(corpus['base']):.1f} s for "
        f"`to_buchi` ({sum(corpus['times']) / max(sum(corpus['base']), 1e-9):.1f}x). LDBA "
        f"states {_stats(corpus['states'], 1, '.0f')}; `to_buchi` states "
        f"{_stats(corpus['buchi'], 1, '.0f')}.",
        "",
        f"Formulas with <= 6 propositions: {len(small)} built, "
        f"{len(corpus['slow_small'])} over {TARGET_LDBA_SMALL_S:.0f} s (target: none "
        f"{ok(not corpus['slow_small'])})"
        + ("" if not corpus["slow_small"] else ": " + "; ".join(
            f"`{t[:60]}{'...' if len(t) > 60 else ''}` {s:.2f} s, {n} states"
            for s, n, t in sorted(corpus["slow_small"], reverse=True)))
        + ".",
    ]
    for kind in ("cosafe", "deterministic"):
        pairs = [p for p in corpus["pairs"] if p[0] == kind]
        if pairs:
            lines += ["", f"*{kind}* formulas ({len(pairs)}), both constructions: states "
                      f"{_stats([p[1] for p in pairs], 1, '.0f')} as built, "
                      f"{_stats([p[2] for p in pairs], 1, '.0f')} with "
                      "`construction=\"breakpoint\"` (median / p95 / max); deterministic: "
                      f"{sum(p[3] for p in pairs)} of {len(pairs)}."]
    if corpus["capped"]:
        lines += ["", "Over a cap: " + "; ".join(
            f"{msg} ({atoms} propositions)" for atoms, msg in corpus["capped"]) + "."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", type=int, default=10, help="tasks per preset (default 10)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-write", action="store_true", help="do not update the docs")
    ap.add_argument("--ldba", action="store_true",
                    help="only the LDBA benchmark (written to docs/performance.md)")
    args = ap.parse_args(argv)
    if args.tasks < 1:
        ap.error("--tasks must be >= 1")
    if not (CORPUS / "equivalences.tsv").is_file():
        ap.error(f"the LTL corpus is not at {CORPUS} (set LTL_CORPUS)")
    if args.ldba:
        print("LDBAs of the task shapes and the corpus ...", file=sys.stderr)
        body = render_ldba(bench_ldba_shapes(), bench_ldba_corpus())
        print(body)
        if not args.no_write:
            replace_section("ldba", body, PERFORMANCE)
            print(f"\nwrote the bench:ldba section of {PERFORMANCE}")
        return 0
    print("equivalence pairs ...", file=sys.stderr)
    pairs = bench_pairs()
    print("Büchi automata of the corpus formulas ...", file=sys.stderr)
    buchi = bench_buchi()
    print("task DFAs ...", file=sys.stderr)
    body = render(pairs, buchi, bench_tasks(args.tasks, args.seed), args)
    print(body)
    if not args.no_write:
        replace_section("automata", body, DOC)
        print(f"\nwrote the bench:automata section of {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
