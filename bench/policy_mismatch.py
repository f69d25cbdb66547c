"""How far PPO's update-time policy is from the policy that acted, before any gradient step.

    .venv/bin/python bench/policy_mismatch.py RUN [RUN ...] [--seed 7] [--write]

For each trained run (a directory with config.json and model.pt), one rollout is collected with
the run's preset, then its actions are scored again as PPO's first minibatch would score them,
with the same weights: padded to the rollout's longest formula (``rnn_padding="rollout"``, the
authors' torch-ac) and padded per shuffled minibatch (``"minibatch"``). A padded-last GRU/LSTM
reads its embedding out at the last padded position, so it acts on one embedding and is updated
on another; any other encoder scores the same (a check of this benchmark). Printed per run: the
approximate KL (mean of old minus new log-probability) and the share of samples whose ratio is
already outside PPO's clip range, which get no gradient from the clipped objective.
``--write`` puts the table in docs/fidelity.md (section ``policy-mismatch``).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from report import replace_section  # noqa: E402

from ltlrl.training import factories as F  # noqa: E402
from ltlrl.training import load_run  # noqa: E402
from ltlrl.training import rollout as R  # noqa: E402


def _gap(old: torch.Tensor, new: torch.Tensor, clip: float) -> tuple[float, float]:
    """(approximate KL, share of ratios outside [1 - clip, 1 + clip])."""
    ratio = (new - old).exp()
    return (old - new).mean().item(), ((ratio - 1).abs() > clip).float().mean().item()


def _take(obs: dict, rows: np.ndarray) -> dict:
    return {k: [v[i] for i in rows] if isinstance(v, list) else v[rows] for k, v in obs.items()}


def _lengths(model, obs: dict) -> np.ndarray | None:
    """Each row's formula length in tokens, for a padded-last sequence encoder (else None)."""
    module = getattr(model, "ltl_module", None)
    if getattr(module, "embedding", None) is None or "task" not in obs:
        return None
    return np.array([len(module.token_ids(f)) for f in obs["task"]])


def mismatch(run_dir: str, seed: int) -> dict:
    """The gap under rollout and under minibatch padding for one run's final weights."""
    run = load_run(run_dir)
    cfg = dataclasses.replace(run.config, seed=seed)
    torch.set_num_threads(1)
    rng = F.seed_everything(seed)
    envs = F.make_envs(cfg, seed)
    model = run.model
    try:
        live = R.fresh_live(envs, model, cfg.num_envs, seed)
        model.eval()
        batch = R.collect_rollout(model, live, cfg.steps_per_env, cfg.ppo, R.new_stats())
    finally:
        envs.close()
    evaluate, n = R.evaluate_fn(model), len(batch.log_probs)
    model.train()
    with torch.no_grad():
        model.start_update(batch.obs)
        rollout = evaluate(batch.obs, batch.actions, None, batch.episode_start)[0]
        model.clear_cache()
        order = rng.permutation(n)
        per_minibatch = torch.empty(n)
        shorter = 0  # minibatches whose longest formula is shorter than the rollout's
        length = _lengths(model, batch.obs)
        for start in range(0, n, cfg.ppo.minibatch_size):
            rows = np.sort(order[start:start + cfg.ppo.minibatch_size])
            if length is not None:
                shorter += int(length[rows].max() < length.max())
            per_minibatch[rows] = evaluate(_take(batch.obs, rows), batch.actions[rows], None,
                                           batch.episode_start[rows])[0]
            model.clear_cache()
    minibatches = -(-n // cfg.ppo.minibatch_size)
    return {"run": run_dir, "env": cfg.env, "method": cfg.method, "frames": run.frames,
            "shorter": f"{shorter} of {minibatches}" if length is not None else "–",
            "clip": cfg.ppo.clip, "rows": n, "variant": model.config.rnn_variant,
            "rollout": _gap(batch.log_probs, rollout, cfg.ppo.clip),
            "minibatch": _gap(batch.log_probs, per_minibatch, cfg.ppo.clip)}


def table(rows: list[dict], seed: int) -> str:
    lines = [f"One rollout per run (seed {seed}), scored again with the same weights before any "
             "PPO step. Command: `.venv/bin/python bench/policy_mismatch.py "
             + " ".join(r["run"] for r in rows) + f" --seed {seed}`.", "",
             "| run | env | method | frames trained | rollout | PPO clip | approx. KL, rollout "
             "padding | outside the clip range | approx. KL, minibatch padding | outside the "
             "clip range | minibatches padded shorter than the rollout |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        (kl_r, out_r), (kl_m, out_m) = r["rollout"], r["minibatch"]
        lines.append(f"| `{Path(r['run']).name}` | {r['env']} | {r['method']} | "
                     f"{r['frames']:,} | {r['rows']:,} | {r['clip']} | {kl_r:.4f} | "
                     f"{out_r:.0%} | {kl_m:.4f} | {out_m:.0%} | {r['shorter']} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="run directories (config.json + model.pt)")
    parser.add_argument("--seed", type=int, default=7, help="seed of the scored rollout")
    parser.add_argument("--write", action="store_true", help="update docs/fidelity.md")
    args = parser.parse_args(argv)
    rows = [mismatch(run, args.seed) for run in args.runs]
    text = table(rows, args.seed)
    print(text)
    if args.write:
        replace_section("policy-mismatch", "### Acting and updating on different embeddings "
                        "(bench/policy_mismatch.py)\n\n" + text, ROOT / "docs" / "fidelity.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
