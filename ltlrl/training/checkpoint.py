"""Atomic training checkpoints: everything needed to continue a run exactly where it stopped.

A checkpoint holds the model and optimizer, the RNG states (torch, numpy, python and the
trainer's minibatch generator), the pickled vector env (positions, tasks, its own RNGs) with the
current observation and recurrent state, the episode statistics in flight, the frame and
update counters, and the config. If the env cannot be pickled, the checkpoint records that and
a resumed run re-seeds the env from (seed, update) instead (documented in docs/training.md).
"""

from __future__ import annotations

import pickle
import random
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ..atomic import atomic_output

FORMAT = "ltlrl-checkpoint-1"


class CheckpointError(ValueError):
    """A checkpoint is missing, unreadable or from something else."""


def rng_states(minibatch_rng: np.random.Generator) -> dict[str, Any]:
    """The global torch / numpy / python RNG states and the trainer's own generator."""
    return {"torch": torch.get_rng_state(), "numpy": np.random.get_state(),
            "python": random.getstate(), "minibatch": minibatch_rng.bit_generator.state}


def restore_rng_states(states: dict[str, Any], minibatch_rng: np.random.Generator) -> None:
    """Put back what :func:`rng_states` saved."""
    torch.set_rng_state(states["torch"])
    np.random.set_state(states["numpy"])
    random.setstate(states["python"])
    minibatch_rng.bit_generator.state = states["minibatch"]


def pickle_or_none(obj: Any) -> bytes | None:
    """``pickle.dumps(obj)``, or None when the object cannot be pickled."""
    try:
        return pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:  # noqa: BLE001 - any env-specific pickling failure means "not picklable"
        return None


def atomic_save(payload: dict[str, Any], path: str | Path) -> None:
    """``torch.save`` to a temp file in the same folder, fsync, then ``os.replace``."""
    with atomic_output(path) as tmp:
        torch.save(payload, tmp)


def save_checkpoint(path: str | Path, **payload: Any) -> None:
    """Write a checkpoint (tagged with the format) atomically."""
    atomic_save({"format": FORMAT, **payload}, path)


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """Read a checkpoint; a missing, corrupt or foreign file raises :class:`CheckpointError`."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint at {path} (nothing to resume)")
    try:
        data = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # noqa: BLE001 - torch raises many types for a damaged file
        raise CheckpointError(f"checkpoint {path} is corrupt or unreadable "
                              f"({type(exc).__name__}: {exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not an ltlrl training checkpoint (expected format {FORMAT})")
    return data
