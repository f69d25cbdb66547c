"""ltlrl: reinforcement learning with LTL instructions (Taskable MDPs, encoders, PPO).

Importing ``ltlrl`` registers the gymnasium ids (``ltlrl/LetterWorld-v0`` ...); the training
API (which needs torch) is imported on first use: ``ltlrl.train``, ``ltlrl.evaluate`` ...
"""

from __future__ import annotations

import importlib
from typing import Any

from . import (
    envs,  # noqa: F401  (registers the environments with gymnasium)
    moved,
)

moved.install()  # ltlrl.sweep, ltlrl.report ... keep working for one release

__version__ = "0.1.0"

_LAZY = {
    "make_config": "ltlrl.training.config",
    "TrainConfig": "ltlrl.training.config",
    "PPOConfig": "ltlrl.agents.ppo",
    "train": "ltlrl.training.trainer",
    "pretrain": "ltlrl.training.trainer",
    "load": "ltlrl.loading",
    "Agent": "ltlrl.loading",
    "register_world": "ltlrl.envs.user",
    "load_run": "ltlrl.training.trainer",
    "evaluate": "ltlrl.evaluation",
    "aggregate": "ltlrl.evaluation",
    "plot_runs": "ltlrl.experiments.plotting",
    "load_experiment": "ltlrl.experiments.files",
    "run_sweep": "ltlrl.experiments.sweep",
    "sweep_status": "ltlrl.experiments.sweep",
    "write_report": "ltlrl.experiments.report",
    "run_demo": "ltlrl.demo",
    "DemoConfig": "ltlrl.demo",
    "load_pretrained": "ltlrl.shipped",
}

__all__ = ["envs", *_LAZY]


def __dir__() -> list[str]:
    """The module's names, the lazily imported API included (``train``, ``evaluate`` ...)."""
    return sorted({*globals(), *_LAZY})


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'ltlrl' has no attribute {name!r}")
