"""The best success a LetterWorld sequence curriculum allows, stage by stage: can a perfect agent
finish the drawn sequences on the drawn maps within the time limit?

Per stage, ``--episodes`` tasks are drawn as the sequence env draws them (the curriculum's own
sampler, a fresh map each), and a breadth-first search over (square, step of the sequence) finds
the fewest moves that finish the sequence without stepping on an avoided letter. A sequence
that ends in a loop counts as finished after one lap. Prints each stage's threshold beside the
share a perfect agent would finish and the mean shortest length, so a stage whose threshold
is out of reach would show. Used in docs/results.md (the LetterWorld 15M runs):
`.venv/bin/python bench/curriculum_ceiling.py --curriculum adaptive`.

With ``--log LOG.csv`` (a sequence run's training log, ZoneEnv's too) it prints instead where
the run's curriculum passed each stage, beside the training success of the ``--before``
updates logged before the pass (their mean and best): how far from its threshold a stage was
passed. docs/results.md and docs/models.md: `--log
results/probes/letterworld-seq-adaptive-s1-6.0M/log.csv` (20 updates) and `--log
results/generalisation-zones-local/zones-avoidance-seq-adaptive-s1/log.csv --before 5`.
"""

from __future__ import annotations

import argparse
from collections import deque
from pathlib import Path

import numpy as np

from ltlcore.automata.reach_avoid import LetterSet, Step
from ltlrl.envs.curriculum import CURRICULA, make_curriculum
from ltlrl.envs.letterworld import LETTERS, MOVES, draw_map
from ltlrl.envs.registry import WORLDS
from ltlrl.training.logging import read_log

SIZE = 7


def _indices(letters: LetterSet) -> set[int]:
    """The letter indices of a set of one-letter (or empty) letters; -1 is the empty square."""
    return {LETTERS.index(next(iter(x))) if x else -1 for x in letters}


def shortest(grid: np.ndarray, steps: tuple[Step, ...], limit: int) -> int | None:
    """Fewest moves from the start corner that finish ``steps`` in order without an avoided
    letter (ε-steps pass at once), or None if no path of at most ``limit`` moves does."""
    steps = tuple(s for s in steps if not s.epsilon)
    if not steps:
        return 0
    flat = grid.reshape(-1)
    reach = [_indices(s.reach) for s in steps]
    avoid = [_indices(s.avoid) for s in steps]
    seen, queue = {(0, 0)}, deque([(0, 0, 0)])
    while queue:
        pos, k, t = queue.popleft()
        if t == limit:
            continue
        r, c = divmod(pos, SIZE)
        for dr, dc in MOVES:
            nxt = int(((r + dr) % SIZE) * SIZE + (c + dc) % SIZE)
            letter = int(flat[nxt])
            if letter in avoid[k]:
                continue
            k2 = k + 1 if letter in reach[k] else k
            if k2 == len(steps):
                return t + 1
            if (nxt, k2) not in seen:
                seen.add((nxt, k2))
                queue.append((nxt, k2, t + 1))
    return None


def stage_ceilings(curriculum: str, episodes: int, seed: int) -> list[tuple[str, float, float,
                                                                             float]]:
    """Per stage: (name, threshold, share finishable, mean shortest moves of those)."""
    limit = WORLDS["letterworld"].timeout
    cur = make_curriculum(LETTERS, curriculum)
    rng = np.random.default_rng(seed)
    rows = []
    for stage in range(len(cur.stages)):
        cur.stage = stage
        lengths = []
        for _ in range(episodes):
            grid = draw_map(rng, SIZE, len(LETTERS), 2)
            seq = cur.sample(rng)
            lengths.append(shortest(grid, seq.prefix + seq.loop, limit))
        done = [n for n in lengths if n is not None]
        rows.append((cur.current.name, cur.stage_threshold, len(done) / episodes,
                     float(np.mean(done)) if done else float("nan")))
    return rows


def stage_passes(log: Path, before: int) -> list[tuple[int, int, int, float, float]]:
    """Per stage change in ``log``: (stage left, stage entered, frames, mean and best training
    success over the ``before`` updates logged before it)."""
    rows = read_log(log)
    passes = []
    for i in range(1, len(rows)):
        old, new = rows[i - 1]["curriculum_stage"], rows[i]["curriculum_stage"]
        if old != new:
            rates = [r["satisfied_rate"] for r in rows[max(0, i - before):i]]
            passes.append((int(old), int(new), int(rows[i]["frames"]),
                           float(np.mean(rates)), max(rates)))
    return passes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--curriculum", default="adaptive", choices=sorted(CURRICULA))
    parser.add_argument("--episodes", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--log", type=Path, help="a sequence run's log.csv: its stage passes")
    parser.add_argument("--before", type=int, default=20, help="updates before a pass (--log)")
    args = parser.parse_args()
    if args.log:
        print(f"| stage left | entered | at frames | training success, {args.before} updates "
              "before: mean | best |")
        print("|---:|---:|---:|---:|---:|")
        for old, new, frames, mean, best in stage_passes(args.log, args.before):
            print(f"| {old} | {new} | {frames:,} | {mean:.2f} | {best:.2f} |")
        return
    print(f"curriculum {args.curriculum}, {args.episodes} drawn tasks a stage on fresh 7x7 maps, "
          f"time limit {WORLDS['letterworld'].timeout} steps\n")
    print("| stage | name | threshold | a perfect agent finishes | its mean moves |")
    print("|---:|---|---:|---:|---:|")
    for k, (name, threshold, share, moves) in enumerate(
            stage_ceilings(args.curriculum, args.episodes, args.seed), 1):
        print(f"| {k} | `{name}` | {threshold:.2f} | {share:.3f} | {moves:.1f} |")


if __name__ == "__main__":
    main()
