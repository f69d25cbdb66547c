"""The one harness of the training-cycle benchmarks (training.py, speedups.py, op_profile.py,
rnn_kernels.py): a LetterWorld trainer's pieces, built as ``ltlrl train`` builds them, and one PPO
cycle to time.

Older checkouts are supported so that a benchmark copied into one gives a ``--before`` baseline:
their trainer had the factories and the rollout in one module and no ``make_optimizer`` or
``start_update``.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from ltlrl.agents.ppo import ppo_update  # noqa: E402
from ltlrl.training import make_config  # noqa: E402

try:  # the trainer's pieces since issue 9
    from ltlrl.training import factories as F
    from ltlrl.training import rollout as R
except ImportError:  # older checkouts
    from ltlrl.training import trainer as F
    R = F


@dataclass
class Bench:
    """A paper-preset LetterWorld Avoidance trainer, built the way ``ltlrl train`` builds it."""

    cfg: Any
    envs: Any
    model: Any
    params: list[torch.nn.Parameter]
    optimizer: torch.optim.Optimizer
    live: Any
    evaluate: Any
    rng: Any

    @classmethod
    def build(cls, method: str, threads: int = 1, out: str = "/tmp/bench-training",
              maps: str | None = None, env: str = "letterworld") -> Bench:
        """``maps``: LetterWorld's map_mode (None: the method's default; ``seq`` trains on
        fresh maps); ``env``: the world, Avoidance tasks on each."""
        extra = {"env_kwargs": {"map_mode": maps}} if maps else {}
        cfg = make_config(env, "avoidance", method, frames=10**9, out=out,
                          threads=threads, progress_bar=False, tensorboard=False, **extra)
        torch.set_num_threads(threads)
        rng = F.seed_everything(cfg.seed)
        envs = F.make_envs(cfg, cfg.seed)
        model = F.make_model(cfg, envs)
        params = [p for p in model.parameters() if p.requires_grad]
        make_optimizer = getattr(F, "make_optimizer", None)
        optimizer = (make_optimizer(params, cfg.ppo) if make_optimizer else
                     torch.optim.Adam(params, lr=cfg.ppo.lr, eps=cfg.ppo.adam_eps))
        live = R.fresh_live(envs, model, cfg.num_envs, cfg.seed)
        return cls(cfg, envs, model, params, optimizer, live, R.evaluate_fn(model), rng)

    @property
    def frames_per_update(self) -> int:
        return self.cfg.ppo.steps_per_update

    def cycle(self, clock=time.perf_counter) -> tuple[float, float]:
        """One rollout and one PPO update; the seconds (by ``clock``) each took."""
        new_stats = getattr(R, "new_stats", None)   # older checkouts: the same keys, inline
        stats = new_stats() if new_stats else {"return": [], "disc": [], "len": [], "sat": []}
        start = clock()
        self.model.eval()
        batch = R.collect_rollout(self.model, self.live, self.cfg.steps_per_env, self.cfg.ppo, stats)
        mid = clock()
        self.model.train()
        if hasattr(self.model, "start_update"):
            self.model.start_update(batch.obs)
        ppo_update(self.evaluate, self.params, self.optimizer, batch, self.cfg.ppo, self.rng)
        self.model.clear_cache()
        return mid - start, clock() - mid

    def close(self) -> None:
        self.envs.close()
