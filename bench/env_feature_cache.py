"""What remembering env features during rollouts saves: one process, the same model and envs,
updates alternating with and without ``ActorCritic``'s rollout cache of env-module outputs.

    .venv/bin/python bench/env_feature_cache.py [--methods gnn myopic gru] [--updates 10]
                                                [--write]

"Without" is the grouping the update uses (each batch's distinct observations through the env
module once, nothing kept between calls). Times are this process's CPU seconds, which vary
less than wall-clock time when other work shares the machine; the first two updates are a
warm-up. ``--write`` puts the table in docs/performance.md (section ``env-cache``).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from ltlrl.agents import model as model_module  # noqa: E402
from ltlrl.agents.ppo import ppo_update  # noqa: E402
from ltlrl.training import factories as F  # noqa: E402
from ltlrl.training import make_config  # noqa: E402
from ltlrl.training import rollout as R  # noqa: E402

REMEMBERED = model_module.ActorCritic._remembered


def compare(method: str, updates: int) -> dict[str, float]:
    """CPU seconds of rollouts and of whole updates, with and without the cache."""
    cfg = make_config("letterworld", "avoidance", method, frames=10**9, out="/tmp/bench-cache",
                      threads=1, progress_bar=False, tensorboard=False)
    torch.set_num_threads(1)
    rng = F.seed_everything(cfg.seed)
    envs = F.make_envs(cfg, cfg.seed)
    model = F.make_model(cfg, envs)
    params = [p for p in model.parameters() if p.requires_grad]
    optimizer = F.make_optimizer(params, cfg.ppo)
    live = R.fresh_live(envs, model, cfg.num_envs, cfg.seed)
    evaluate = R.evaluate_fn(model)
    cpu = {(on, part): 0.0 for on in (True, False) for part in ("rollout", "cycle")}
    try:
        for i in range(updates + 2):
            on = i % 2 == 0
            model_module.ActorCritic._remembered = (REMEMBERED if on
                                                    else model_module.ActorCritic._grouped)
            model.eval()
            start = time.process_time()
            batch = R.collect_rollout(model, live, cfg.steps_per_env, cfg.ppo, R.new_stats())
            mid = time.process_time()
            model.train()
            model.start_update(batch.obs)
            ppo_update(evaluate, params, optimizer, batch, cfg.ppo, rng)
            model.clear_cache()
            if i >= 2:
                cpu[(on, "rollout")] += mid - start
                cpu[(on, "cycle")] += time.process_time() - start
    finally:
        model_module.ActorCritic._remembered = REMEMBERED
        envs.close()
    return {"rollout": cpu[(False, "rollout")] / cpu[(True, "rollout")],
            "cycle": cpu[(False, "cycle")] / cpu[(True, "cycle")],
            "fps_on": cfg.ppo.steps_per_update * updates / 2 / cpu[(True, "cycle")],
            "fps_off": cfg.ppo.steps_per_update * updates / 2 / cpu[(False, "cycle")]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", nargs="+", default=["gnn", "myopic", "gru"])
    parser.add_argument("--updates", type=int, default=10, help="measured updates (even)")
    parser.add_argument("--write", action="store_true", help="update docs/performance.md")
    args = parser.parse_args(argv)
    rows = [(m, compare(m, args.updates)) for m in args.methods]
    text = "\n".join([
        f"LetterWorld Avoidance, paper presets, {args.updates} updates alternating with and "
        f"without the cache after 2 warm-up ones, one torch thread; load average "
        f"{os.getloadavg()[0]:.1f} at the end. Command: `.venv/bin/python "
        f"bench/env_feature_cache.py --methods {' '.join(args.methods)} --updates "
        f"{args.updates}`.", "",
        "| method | frames/CPU-s without | with | rollout speed-up | whole update speed-up |",
        "|---|---:|---:|---:|---:|"] + [
        f"| {m} | {r['fps_off']:,.0f} | {r['fps_on']:,.0f} | {r['rollout']:.2f}x | "
        f"{r['cycle']:.2f}x |" for m, r in rows])
    print(text)
    if args.write:
        from report import replace_section
        replace_section("env-cache", "### Rollout env-feature cache (bench/env_feature_cache.py)"
                        "\n\n" + text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
