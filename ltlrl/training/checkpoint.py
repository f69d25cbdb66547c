"""Atomic training checkpoints: everything needed to continue a run exactly where it stopped.

A checkpoint holds the model and optimizer, the RNG states (torch, numpy, python and the
trainer's minibatch generator), the pickled vector env (positions, tasks, its own RNGs) with the
current observation and recurrent state, the episode statistics in flight, the frame and
update counters, and the config. If the env cannot be pickled, the checkpoint records that and
a resumed run re-seeds the env from (seed, update) instead (documented in docs/training.md).

Writing a new checkpoint first keeps the current one as ``checkpoint.prev.pt``, so a run whose
latest checkpoint gets damaged still has the one before.
"""

from __future__ import annotations

import os
import pickle
import random
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ..atomic_write import atomic_output
from ..errors import RunFileError, brief
from ..runformat import stamp

FORMAT = "ltlrl-checkpoint-1"        # the kind tag (the file's version is its run_format)
PREVIOUS = "checkpoint.prev.pt"
KEYS = ("config", "model", "optimizer", "rng", "frames", "updates", "envs")


class CheckpointError(RunFileError):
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


def keep_previous(path: Path) -> None:
    """Copy the current checkpoint to ``checkpoint.prev.pt`` (atomically; a hard link where
    the file system has them) before it is replaced."""
    if not path.is_file():
        return
    with atomic_output(path.with_name(PREVIOUS)) as tmp:
        try:
            tmp.unlink()
            os.link(path, tmp)
        except OSError:
            shutil.copyfile(path, tmp)


def save_checkpoint(path: str | Path, **payload: Any) -> None:
    """Write a checkpoint (tagged with the kind and run format) atomically, keeping the one
    before it as ``checkpoint.prev.pt`` until the new one is complete."""
    path = Path(path)
    keep_previous(path)
    atomic_save({"format": FORMAT, **stamp(), **payload}, path)


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """Read a checkpoint; a missing, corrupt, foreign or too new file raises
    :class:`CheckpointError` naming it (the run format is in ``data["run_format"]``)."""
    from ..runformat import file_format

    path = Path(path)
    if not path.is_file():
        raise CheckpointError(path, "no checkpoint here (nothing to resume)")
    try:
        data = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # noqa: BLE001 - torch raises many types for a damaged file
        raise CheckpointError(path, f"checkpoint is corrupt or truncated: torch cannot read it "
                                    f"({brief(exc)})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(path, f"not an ltlrl training checkpoint (expected format {FORMAT})")
    try:
        data["run_format"] = file_format(path, data)
    except RunFileError as exc:
        raise CheckpointError(path, exc.problem) from None
    missing = [k for k in KEYS if k not in data]
    if missing:
        raise CheckpointError(path, f"incomplete checkpoint: lacks {missing}")
    return data


def last_good(run: Path) -> tuple[Path, dict[str, Any]] | None:
    """The previous checkpoint of ``run`` and its data, if it exists and loads."""
    path = run / PREVIOUS
    try:
        return path, load_checkpoint(path)
    except CheckpointError:
        return None
