"""Why the Gaussian head's std sits at its ceiling on ZoneEnv (issue 25): the two forces on it.

    .venv/bin/python bench/zones_std.py RUN [--steps 256] [--init]

Loads a ZoneEnv run's last checkpoint (a GNN_prog trial of ``runs/``, or any run directory with
``checkpoint.pt``; ``--init``: the same model untrained, at the run's seed, which needs only
its ``config.json``, e.g. a committed result), collects one rollout
with it (``--steps`` per env, 16 envs), and computes, on
that rollout, the gradient of PPO's policy term and of its entropy term separately with respect
to the head's std pre-activation (``spread``, before ``softplus(tanh(.))``), as one minibatch of
the whole rollout. It prints their mean absolute values per action dimension, the share of
samples whose std is within 1% of the ceiling (``softplus(1) + 1e-3 = 1.314``), and the scale of
the advantages. A std at the ceiling has ``tanh`` saturated, so both gradients are small there;
the ratio says which force decides where it goes.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ltlrl.agents.ppo import clipped_surrogate  # noqa: E402
from ltlrl.training.checkpoint import load_checkpoint  # noqa: E402
from ltlrl.training.config import TrainConfig  # noqa: E402
from ltlrl.training.factories import make_envs, make_model  # noqa: E402
from ltlrl.training.rollout import collect_rollout, fresh_live, new_stats  # noqa: E402
from ltlrl.training.runfiles import read_config  # noqa: E402

CEILING = math.log1p(math.e) + 1e-3   # softplus(tanh(x) -> 1) + 1e-3


def forces(run: Path, steps: int, init: bool = False) -> dict[str, Any]:
    """The two gradients on the std pre-activation over one rollout of ``run``'s policy
    (``init``: of its untrained model)."""
    if init and not (run / "checkpoint.pt").is_file():   # a committed result: its config
        data, config = {}, read_config(run)[0]
    else:
        data = load_checkpoint(run / "checkpoint.pt")
        config = TrainConfig.from_dict(data["config"])
    if config.env != "zones":
        raise SystemExit(f"{run} is a {config.env} run; this bench is for ZoneEnv")
    torch.manual_seed(config.seed)
    envs = make_envs(config, 12345)
    model = make_model(config, envs)
    if not init:
        model.load_state_dict(data["model"])
    live = fresh_live(envs, model, config.num_envs, 12345)
    batch = collect_rollout(model, live, steps, config.ppo, new_stats())
    envs.close()
    captured: dict[str, torch.Tensor] = {}
    head = model.std_head
    hook = head.register_forward_hook(lambda m, i, out: captured.setdefault("spread", out))
    dist, _, _ = model(batch.obs)
    hook.remove()
    spread = captured["spread"]
    spread.retain_grad()
    acts = batch.actions.float()
    policy = clipped_surrogate(dist.log_prob(acts), batch.log_probs, batch.advantages,
                               config.ppo.clip)
    entropy = dist.entropy().mean()
    ent_loss = -config.ppo.entropy_coef * entropy
    grad_policy = torch.autograd.grad(policy, spread, retain_graph=True)[0]
    grad_entropy = torch.autograd.grad(ent_loss, spread, retain_graph=True)[0]
    # the net push of each term on the head's bias (summed over samples): < 0 raises the std
    bias_policy = torch.autograd.grad(policy, head.bias, retain_graph=True)[0]
    bias_entropy = torch.autograd.grad(ent_loss, head.bias)[0]
    std = (torch.nn.functional.softplus(torch.tanh(spread)) + 1e-3).detach()
    adv = batch.advantages.abs()
    return {"frames": 0.0 if init else float(data["frames"]), "samples": float(len(acts)),
            "at_ceiling": float((std > 0.99 * CEILING).float().mean()),
            "mean_std": float(std.mean()),
            "adv_abs_mean": float(adv.mean()), "adv_nonzero": float((adv > 1e-3).float().mean()),
            "policy_grad": float(grad_policy.abs().mean()),
            "entropy_grad": float(grad_entropy.abs().mean()),
            "policy_push_up": float((grad_policy < 0).float().mean()),
            "bias_policy": bias_policy.tolist(), "bias_entropy": bias_entropy.tolist(),
            "entropy_coef": config.ppo.entropy_coef}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--steps", type=int, default=256, help="rollout steps per env")
    parser.add_argument("--init", action="store_true", help="the run's model untrained")
    args = parser.parse_args()
    f = forces(args.run, args.steps, args.init)
    print(f"{args.run.name} at {f['frames']:,.0f} frames, {f['samples']:,.0f} samples "
          f"(entropy coefficient {f['entropy_coef']})")
    print(f"std: mean {f['mean_std']:.3f}, {f['at_ceiling']:.0%} of samples within 1% of the "
          f"ceiling {CEILING:.3f}")
    print(f"advantages: mean |A| {f['adv_abs_mean']:.4f}, {f['adv_nonzero']:.0%} with |A| > 1e-3")
    print(f"mean |d loss / d spread|: policy term {f['policy_grad']:.2e}, entropy term "
          f"{f['entropy_grad']:.2e} (entropy / policy = "
          f"{f['entropy_grad'] / max(f['policy_grad'], 1e-30):.2f}); the policy term pushes the "
          f"std up on {f['policy_push_up']:.0%} of the samples")
    print("net gradient on the std head's bias per action dimension (< 0: raises the std): "
          f"policy term {', '.join(f'{g:+.2e}' for g in f['bias_policy'])}; entropy term "
          f"{', '.join(f'{g:+.2e}' for g in f['bias_entropy'])}")


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    main()
