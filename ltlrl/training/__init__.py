"""Training: PPO presets from the paper, the training loop, checkpoints and logs."""

from .checkpoint import Run, load_run
from .config import (
           ENVS,
           METHODS,
           TASK_FAMILIES,
           PPOConfig,
           TrainConfig,
           make_config,
           preset,
)
from .trainer import pretrain, train

__all__ = ["METHODS", "ENVS", "TASK_FAMILIES", "PPOConfig", "TrainConfig", "make_config",
           "preset", "Run", "load_run", "pretrain", "train"]
