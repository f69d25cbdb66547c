"""Would a sharper policy do better at test time? A discrete `seq` (or any actor-critic) run's
formula suite played with its action logits divided by a temperature T: T = 1 is the policy as
trained (what `ltlrl evaluate` plays), T < 1 moves it towards the greedy one.

`bench/path_probe.py` found the 15M LetterWorld `seq-adaptive` seed 1 taking 1.9x the fewest
moves, and its greedy actions looping; this says whether the spread is waste or what saves it.

    .venv/bin/python bench/temperature_probe.py RUN --formulas FILE [--temperatures 1 0.5]
        [--episodes 500] [--maps fresh] [--seed 2024]
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

import numpy as np
from torch.distributions import Categorical

from ltlcore.formula_file import read_formula_file
from ltlrl.evaluation import evaluate_formulas
from ltlrl.training.checkpoint import load_run


def network(run: Any) -> Any:
    """The run's actor-critic: a planner's ``net``, else the model itself."""
    return getattr(run.model, "net", run.model)


@contextmanager
def tempered(net: Any, temperature: float) -> Iterator[None]:
    """``net`` samples from softmax(logits / temperature) inside the block (discrete actions)."""
    if temperature <= 0:
        raise ValueError(f"temperature must be positive, got {temperature}")
    if getattr(net, "continuous", False):
        raise ValueError("temperature_probe needs a discrete action space (LetterWorld)")
    plain = net._distribution

    def sharpened(hidden: Any) -> Categorical:
        return Categorical(logits=plain(hidden).logits / temperature, validate_args=False)

    net._distribution = sharpened
    try:
        yield
    finally:
        del net._distribution   # the instance attribute; the class's method shows again


def suite_at(run: Any, formulas: str, temperature: float, episodes: int, maps: str,
             seed: int) -> list[tuple[str, float, float]]:
    """(formula, success rate, mean steps of the successes) per formula at ``temperature``."""
    with tempered(network(run), temperature):
        played = evaluate_formulas(run, formulas, episodes=episodes, seed=seed, maps=maps)
    return [(str(line.formula), s["success_rate"], s["mean_steps_to_success"])
            for line, stats in played for s in [stats.summary()]]


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", help="a run directory (or shipped:<name>) with discrete actions")
    ap.add_argument("--formulas", required=True, help="a formula file, e.g. a suite")
    ap.add_argument("--temperatures", type=float, nargs="+", default=[1.0, 0.5])
    ap.add_argument("--episodes", type=int, default=500, help="episodes per formula")
    ap.add_argument("--maps", default="fresh", choices=["train", "fresh"])
    ap.add_argument("--seed", type=int, default=2024)
    args = ap.parse_args(argv)
    run = load_run(args.run)
    print(f"run: {args.run}; {args.formulas}, {args.episodes} episodes per formula, "
          f"maps {args.maps}, seed {args.seed}")
    print()
    formulas = [line.text for line in read_formula_file(args.formulas)]
    print("| T | " + " | ".join(f"formula {i + 1}" for i in range(len(formulas))) +
          " | mean | steps (successes) |")
    print("|---:|" + "---:|" * (len(formulas) + 2))
    for t in args.temperatures:
        cells = suite_at(run, args.formulas, t, args.episodes, args.maps, args.seed)
        wins = [w for _, w, _ in cells]
        steps = [s for _, _, s in cells if not np.isnan(s)]
        print(f"| {t:g} | " + " | ".join(f"{w:.3f}" for w in wins) +
              f" | {np.mean(wins):.3f} | {np.mean(steps):.1f} |", flush=True)
    print()
    for i, formula in enumerate(formulas):
        print(f"formula {i + 1}: `{formula}`")


if __name__ == "__main__":
    main()
