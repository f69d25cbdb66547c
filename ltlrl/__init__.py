"""ltlrl: reinforcement learning with LTL instructions (Taskable MDPs, encoders, PPO)."""

__version__ = "0.1.0"
