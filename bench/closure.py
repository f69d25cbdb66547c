"""Progression closure of the paper's tasks, and simplifier speed on large inputs.

Closure: for a sampled task, BFS over every progression under every assignment of
LetterWorld (one task letter, or nothing), simplifying each step with
``ltlcore.simplifier.simplify`` on top of ``ltlcore.progression.progress_raw`` (constant
folding only). Alongside, the same BFS runs an abstract "remaining task" machine:

* Partially-Ordered: per sequence, how many of its terms are done (0..depth); a letter
  completes the next term of every sequence whose next term it satisfies (and, as
  ``F`` includes the present, following terms the same letter also satisfies).
* Avoidance: per sequence ``S_1 = !p_1 U (q_1 & S_2)``, ``S_d = !p_d U q_d``, the set of
  levels ``i`` whose suffix ``S_i`` is still a way to finish (the progressed formula is
  their disjunction); letter ``q_i`` adds ``i+1`` (or finishes the sequence when
  ``i = d``), letter ``p_i`` removes ``i``; an empty set violates the task.

All sequences done is one state (TRUE); any violation is one state (FALSE). The BFS
counts distinct formulas, distinct abstract states and distinct (abstract, formula)
pairs: pairs == abstract means each remaining-task state has exactly one formula.
Formulas < abstract happens when one conjunct implies another (``F(a & F b) & F b``):
those abstract states are the same remaining task.

Usage: ``python bench/closure.py [--samples 100] [--seed 0] [--max-states 20000]``
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ltlcore.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Eventually,
    Formula,
    Next,
    Not,
    Op,
    Or,
    Until,
)
from ltlcore.progression import progress_raw
from ltlcore.simplifier import clear_caches, simplify
from ltlcore.tasks import preset

DONE = "done"


# ------------------------------------------------------------------ abstract machines
def po_terms(seq: Formula) -> list[frozenset[str]]:
    """The terms of ``F(t1 & F(t2 & ... F tn))`` as sets of propositions (a term is p or p|q)."""
    terms = []
    node = seq
    while True:
        if node.op is not Op.EVENTUALLY:
            raise ValueError(f"not a partially-ordered sequence: {seq}")
        body = node.children[0]
        if body.op is Op.AND:
            rest = [c for c in body.children if c.op is Op.EVENTUALLY]
            term = [c for c in body.children if c.op is not Op.EVENTUALLY]
            terms.append(frozenset().union(*(t.atoms for t in term)))
            node = rest[0]
        else:
            terms.append(body.atoms)
            return terms


def avoidance_levels(seq: Formula) -> list[tuple[str, str]]:
    """The levels ``(p_i, q_i)`` of ``!p_1 U (q_1 & (... !p_n U q_n))``."""
    levels = []
    node = seq
    while True:
        avoid, right = node.children
        if right.op is Op.AND:
            goal = next(c for c in right.children if c.op is Op.AP)
            levels.append((avoid.children[0].name, goal.name))
            node = next(c for c in right.children if c.op is Op.UNTIL)
        else:
            levels.append((avoid.children[0].name, right.name))
            return levels


def conjuncts(task: Formula) -> tuple[Formula, ...]:
    return task.children if task.op is Op.AND else (task,)


def po_start(task: Formula):
    return tuple((tuple(po_terms(s)), 0) for s in conjuncts(task))


def po_step(state, letter: frozenset[str]):
    if state in ("TRUE", "FALSE"):
        return state
    out = []
    for terms, i in state:
        while i < len(terms) and terms[i] & letter:
            i += 1
        if i < len(terms):
            out.append((terms, i))
    return tuple(out) if out else "TRUE"


def av_start(task: Formula):
    return tuple((tuple(avoidance_levels(s)), frozenset({0})) for s in conjuncts(task))


def _av_level(levels, i: int, letter: frozenset[str]):
    """Levels still open after ``letter`` from level ``i`` (or DONE)."""
    avoid, goal = levels[i]
    out: set[int] = set()
    if goal in letter:
        if i == len(levels) - 1:
            return DONE
        deeper = _av_level(levels, i + 1, letter)
        if deeper == DONE:
            return DONE
        out |= deeper
    if avoid not in letter:
        out.add(i)
    return out


def av_step(state, letter: frozenset[str]):
    if state in ("TRUE", "FALSE"):
        return state
    out = []
    for levels, active in state:
        new: set[int] = set()
        finished = False
        for i in active:
            r = _av_level(levels, i, letter)
            if r == DONE:
                finished = True
                break
            new |= r
        if finished:
            continue
        if not new:
            return "FALSE"
        out.append((levels, frozenset(new)))
    return tuple(out) if out else "TRUE"


# ------------------------------------------------------------------ closure BFS
def closure(task: Formula, start, step, max_states: int) -> dict:
    """Joint BFS of progression+simplify and the abstract machine from ``task``."""
    letters = [frozenset()] + [frozenset({a}) for a in sorted(task.atoms)]
    first = (start(task), simplify(task))
    seen = {first}
    frontier = [first]
    max_size = first[1].size
    terminal_ok = True
    while frontier and len(seen) < max_states:
        nxt = []
        for abstract, f in frontier:
            for letter in letters:
                pair = (step(abstract, letter), simplify(progress_raw(f, letter)))
                if pair[0] == "TRUE" and pair[1] is not TRUE:
                    terminal_ok = False
                if pair[0] == "FALSE" and pair[1] is not FALSE:
                    terminal_ok = False
                if pair[1] in (TRUE, FALSE) and pair[0] not in ("TRUE", "FALSE"):
                    terminal_ok = False
                if pair not in seen:
                    seen.add(pair)
                    nxt.append(pair)
                    max_size = max(max_size, pair[1].size)
        frontier = nxt
    return {
        "pairs": len(seen),
        "abstract": len({a for a, _ in seen}),
        "formulas": len({f for _, f in seen}),
        "max_size": max_size,
        "task_size": task.size,
        "terminal_ok": terminal_ok,
        "truncated": bool(frontier),
    }


def report_family(name: str, start, step, samples: int, seed: int, max_states: int) -> dict:
    sampler = preset(name)
    rng = random.Random(seed)
    rows = [closure(sampler.sample(rng), start, step, max_states) for _ in range(samples)]
    done = [r for r in rows if not r["truncated"]]
    summary = {
        "family": name,
        "samples": samples,
        "truncated": len(rows) - len(done),
        "sum_abstract": sum(r["abstract"] for r in done),
        "sum_formulas": sum(r["formulas"] for r in done),
        "max_abstract": max((r["abstract"] for r in done), default=0),
        "max_formulas": max((r["formulas"] for r in done), default=0),
        "one_formula_per_state": sum(r["pairs"] == r["abstract"] for r in done),
        "bijective": sum(r["pairs"] == r["abstract"] == r["formulas"] for r in done),
        "more_formulas_than_states": sum(r["formulas"] > r["abstract"] for r in done),
        "never_larger": sum(r["max_size"] <= r["task_size"] for r in done),
        "max_size_ratio": max((r["max_size"] / r["task_size"] for r in done), default=0.0),
        "terminal_ok": sum(r["terminal_ok"] for r in done),
    }
    return summary


# ------------------------------------------------------------------ speed
def po_sequence(props: list[str]) -> Formula:
    f = Eventually(Atom(props[-1]))
    for p in reversed(props[:-1]):
        f = Eventually(And(Atom(p), f))
    return f


def timed(label: str, make, repeat: int = 3) -> None:
    """Best-of-``repeat`` wall time of simplify on a fresh cache."""
    f = make()
    best = float("inf")
    for _ in range(repeat):
        clear_caches()
        t0 = time.perf_counter()
        g = simplify(f)
        best = min(best, time.perf_counter() - t0)
    print(f"  {label:58s} size {f.size:7d} -> {g.size:7d}  {best * 1000:9.2f} ms")


def speed() -> None:
    rng = random.Random(1)
    letters = [chr(ord("a") + i) for i in range(12)]
    seqs = [po_sequence([rng.choice(letters) for _ in range(rng.randint(3, 5))])
            for _ in range(200)]
    print("simplify speed (cold caches, best of 3):")
    timed("conjunction of 200 PO sequences (depth 3-5)", lambda: And(*seqs))
    timed("disjunction of 200 PO sequences", lambda: Or(*seqs))
    clear_caches()
    for s in seqs:
        simplify(s)
    t0 = time.perf_counter()
    simplify(And(*seqs[1:]))
    print(f"  {'same 199 sequences, conjuncts already cached (top & only)':58s} "
          f"{'':22s}{(time.perf_counter() - t0) * 1000:9.2f} ms")
    timed("conjunction of 200 distinct atoms", lambda: And(*[Atom(f"p{i}") for i in range(200)]))
    timed(
        "conjunction of 50,000 distinct atoms",
        lambda: And(*[Atom(f"p{i}") for i in range(50_000)]),
        repeat=1,
    )

    def nested(build, n):
        f = Atom("a")
        for _ in range(n):
            f = build(f)
        return f

    timed("50,000 nested !", lambda: nested(Not, 50_000), repeat=1)
    timed("50,000 nested X", lambda: nested(Next, 50_000), repeat=1)
    timed("50,000 nested !X", lambda: nested(lambda f: Not(Next(f)), 50_000), repeat=1)
    timed("50,000 nested F(p & .)", lambda: nested(lambda f: Eventually(And(Atom("p"), f)), 50_000),
          repeat=1)
    timed("Avoidance, 200 sequences of depth 3", lambda: _big_avoidance(200, 3))


def _big_avoidance(k: int, depth: int) -> Formula:
    seqs = []
    for j in range(k):
        f = Until(Not(Atom(f"p{j}_{depth}")), Atom(f"q{j}_{depth}"))
        for i in reversed(range(depth - 1)):
            f = Until(Not(Atom(f"p{j}_{i}")), And(Atom(f"q{j}_{i}"), f))
        seqs.append(f)
    return And(*seqs)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-states", type=int, default=20_000)
    ap.add_argument("--families", nargs="*", default=[
        "partially-ordered", "avoidance", "avoidance-depth", "avoidance-conjuncts",
        "partially-ordered-depth"])
    ap.add_argument("--no-speed", action="store_true")
    args = ap.parse_args(argv)
    machines = {"partially": (po_start, po_step), "avoidance": (av_start, av_step)}
    for fam in args.families:
        start, step = machines["avoidance" if fam.startswith("avoidance") else "partially"]
        n = args.samples if "depth" not in fam or fam.startswith("avoidance") else max(
            1, args.samples // 10)
        t0 = time.perf_counter()
        s = report_family(fam, start, step, n, args.seed, args.max_states)
        s["seconds"] = round(time.perf_counter() - t0, 1)
        print(s)
    if not args.no_speed:
        speed()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
