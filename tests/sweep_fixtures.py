"""Tiny experiments for the sweep tests: a few updates of 256 frames per trial."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from ltlrl.experiments.files import load_experiment

TINY = """
env = "letterworld"
tasks = ["avoidance"]
methods = {methods}
seeds = {seeds}
frames = {frames}

[ppo]
steps_per_update = 256
minibatch_size = 128
epochs = 1

[train]
num_envs = 4
checkpoint_every = 1

[pretraining]
frames = 512
ppo = {{ steps_per_update = 256, minibatch_size = 128 }}
train = {{ num_envs = 4, checkpoint_every = 1 }}

[evaluation]
splits = ["iid"]
episodes = 2
"""


def tiny_experiment(tmp_path: Path, methods=("gnn", "myopic"), seeds: int = 2,
                    frames: int = 1024, extra: str = "", name: str = "tiny",
                    overrides: dict | None = None):
    """Write and load a tiny experiment file in ``tmp_path`` (``overrides`` as --set gives)."""
    path = tmp_path / f"{name}.toml"
    path.write_text(TINY.format(methods=json.dumps(list(methods)), seeds=seeds,
                                frames=frames) + extra)
    return load_experiment(path, overrides=overrides)


def log_updates(path: Path) -> list[int]:
    """The update numbers of a log.csv, in order."""
    with open(path, newline="") as handle:
        return [int(row["update"]) for row in csv.DictReader(handle)]
