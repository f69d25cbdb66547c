"""Encoding speed of the LTL modules: R-GCN tree by tree vs one forest vs union of subformulas.

All three R-GCN paths compute the same embeddings (checked here to 1e-5 before timing):
* tree-by-tree: each formula's expanded tree encoded on its own (the reference);
* forest: the expanded trees batched as one disjoint graph (how DGL-style batching works);
* forest-gather: the same forest, encoded with the union path's gather kernel (isolates sharing);
* union: one DAG of the batch's distinct subformulas (graph construction included).
Batches are LetterWorld tasks from ``ltlcore.tasks`` presets ("sampled"), and "rollout"
batches: the progressed formulas of B environments after random steps, which repeat a lot.

Run:  .venv/bin/python bench/encoders.py [--batch 16 64] [--reps 20] [--threads 1]
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from collections.abc import Callable, Sequence

import torch

from ltlcore.formula import And, Atom, Eventually, Formula, Not, Until
from ltlrl.agents.encoders import RGCNEncoder, build_encoder, count_parameters
from ltlrl.agents.graph_batch import concat_trees, forest_as_gather
from ltlrl.agents.vocabulary import Vocabulary

LETTERS = tuple("abcdefghijkl")


def paper_task(rng: random.Random, family: str) -> Formula:
    """Fallback sampler shaped like the paper's tasks (used if ltlcore.tasks is unavailable)."""
    if family == "avoidance":
        props = rng.sample(LETTERS, 6)
        f = Until(Not(Atom(props[-2])), Atom(props[-1]))
        for i in range(rng.randint(0, 2)):
            f = Until(Not(Atom(props[2 * i])), And(Atom(props[2 * i + 1]), f))
        return f
    seqs = []
    for _ in range(rng.randint(1, 4)):
        f = Eventually(Atom(rng.choice(LETTERS)))
        for _ in range(rng.randint(0, 4)):
            f = Eventually(And(Atom(rng.choice(LETTERS)), f))
        seqs.append(f)
    return And(*seqs)


def sample_tasks(family: str, n: int, seed: int) -> list[Formula]:
    """``n`` tasks of a family ('partially-ordered' or 'avoidance') over the 12 letters."""
    rng = random.Random(seed)
    try:
        from ltlcore.tasks import preset

        sampler = preset(family, LETTERS)
        return [sampler.sample(rng) for _ in range(n)]
    except Exception as exc:  # noqa: BLE001 - the bench must run while ltlcore.tasks is in flux
        print(f"(ltlcore.tasks unavailable: {exc}; using the bench's own sampler)")
        return [paper_task(rng, family) for _ in range(n)]


def rollout_tasks(family: str, n: int, seed: int, steps: int = 20) -> list[Formula]:
    """Progressed tasks of ``n`` envs after random steps (each step: one letter or none true)."""
    from ltlcore import progress
    from ltlcore.formula import FALSE, TRUE

    rng = random.Random(seed)
    live = sample_tasks(family, n, seed)
    for _ in range(steps):
        for i, f in enumerate(live):
            sigma = frozenset() if rng.random() < 0.7 else frozenset({rng.choice(LETTERS)})
            f = progress(f, sigma)
            live[i] = sample_tasks(family, 1, rng.randint(0, 10**9))[0] if f in (TRUE, FALSE) else f
    return live


def timeit(fn: Callable[[], object], reps: int) -> float:
    """Median wall time of ``fn()`` in milliseconds."""
    fn()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1000 * statistics.median(times)


def bench_batch(enc: RGCNEncoder, batch: Sequence[Formula], reps: int) -> dict[str, float]:
    """Forward and forward+backward times (ms) of the R-GCN paths on one batch."""
    ref = enc.encode_tree_by_tree(batch)
    assert torch.allclose(enc(batch), ref, atol=1e-5)
    assert torch.allclose(enc.encode_forest(batch), ref, atol=1e-5)
    gather = lambda fs: enc.encode_union(forest_as_gather(*concat_trees([enc.tree(f) for f in fs])))  # noqa: E731
    assert torch.allclose(gather(batch), ref, atol=1e-5)
    paths = {"tree": enc.encode_tree_by_tree, "forest": enc.encode_forest, "gather": gather,
             "union": enc}
    out = {}
    for name, fn in paths.items():
        with torch.no_grad():
            out[f"{name}_fwd"] = timeit(lambda: fn(batch), reps)
        out[f"{name}_train"] = timeit(lambda: fn(batch).sum().backward(), reps)
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, nargs="+", default=[16, 64])
    parser.add_argument("--reps", type=int, default=20)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    vocab = Vocabulary(LETTERS)
    enc = RGCNEncoder(vocab)
    print(f"parameters (12 letters): gnn {count_parameters(enc)}, gru "
          f"{count_parameters(build_encoder('gru', vocab))}, lstm "
          f"{count_parameters(build_encoder('lstm', vocab))}; torch threads {args.threads}")
    print("ms per batch (median); speed-up = other path's time / union's time")
    print(f"{'family':18} {'batch':>11} {'nodes tree/union':>17} {'mode':>5} "
          f"{'tree':>7} {'forest':>7} {'gather':>7} {'union':>7} "
          f"{'x tree':>7} {'x forest':>8} {'x gather':>8}")
    for family in ("partially-ordered", "avoidance"):
        for size in args.batch:
            for kind, batch in (("sampled", sample_tasks(family, size, args.seed)),
                                ("rollout", rollout_tasks(family, size, args.seed))):
                t = bench_batch(enc, batch, args.reps)
                tree_nodes = sum(f.fold(lambda n, k: 1 + sum(k)) for f in batch)
                union_nodes = enc.builder.build(batch).num_nodes
                for mode in ("fwd", "train"):
                    tu = t[f"union_{mode}"]
                    print(
                        f"{family:18} {kind + ' ' + str(size):>11} "
                        f"{tree_nodes:>8}/{union_nodes:<8} {mode:>5} "
                        + " ".join(
                            f"{t[f'{p}_{mode}']:7.2f}"
                            for p in ("tree", "forest", "gather", "union")
                        )
                        + f" {t[f'tree_{mode}'] / tu:7.1f} {t[f'forest_{mode}'] / tu:8.1f}"
                        f" {t[f'gather_{mode}'] / tu:8.2f}"
                    )
    for kind in ("gru", "lstm"):
        seq = build_encoder(kind, vocab)
        batch = sample_tasks("partially-ordered", 64, args.seed)
        with torch.no_grad():
            fwd = timeit(lambda: seq(batch), args.reps)
        print(f"{kind}: sampled partially-ordered 64: fwd {fwd:.2f} ms, "
              f"train {timeit(lambda: seq(batch).sum().backward(), args.reps):.2f} ms")
    cached = sample_tasks("partially-ordered", 64, args.seed)
    enc.embed_formulas(cached)
    print(
        f"cached embed_formulas (all hits), 64: {timeit(lambda: enc.embed_formulas(cached), args.reps):.3f} ms"
    )


if __name__ == "__main__":
    main()
