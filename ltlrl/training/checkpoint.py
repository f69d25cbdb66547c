"""Atomic training checkpoints: everything needed to continue a run exactly where it stopped.

A checkpoint holds the model and optimizer, the RNG states (torch, numpy, python and the
trainer's minibatch generator), the pickled vector env (positions, tasks, its own RNGs) with the
current observation and recurrent state, the episode statistics in flight, the frame and
update counters, and the config. If the env cannot be pickled, the checkpoint records that and
a resumed run re-seeds the env from (seed, update) instead (documented in docs/training.md).

Writing a new checkpoint first keeps the current one as ``checkpoint.prev.pt``, so a run whose
latest checkpoint gets damaged still has the one before.

The run level sits here too: ``write_checkpoint``/``restore`` save and put back a training run
(``check_fresh``/``checked_resume`` guard its directory), and ``load_run`` rebuilds a finished
or interrupted run's model for evaluation.
"""

from __future__ import annotations

import os
import pickle
import random
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .. import artefacts
from ..agents.policy import Actor
from ..atomic_write import atomic_output
from ..errors import RunFileError, UserError, brief
from ..runformat import note_migrated, stamp
from .config import TrainConfig
from .factories import EnvFactory, ModelFactory, make_envs, make_model, pretrained_digest
from .logging import read_log
from .rollout import Live, fresh_live
from .runfiles import (
    load_weights,
    model_config_of,
    read_config,
    read_model_file,
    with_saved_model_config,
)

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


# --------------------------------------------------------------------- runs: save, resume, load


@dataclass
class Run:
    """A trained (or loaded) run: its config, model, directory, counters and log rows."""

    config: TrainConfig
    model: Actor  # the trained Policy, or a stand-in such as evaluation.RandomPolicy
    path: Path
    frames: int = 0
    updates: int = 0
    log: list[dict[str, float]] = field(default_factory=list)


_RUN_FILES = ("checkpoint.pt", PREVIOUS, "model.pt")


def check_fresh(out: Path) -> None:
    """Refuse to start a fresh run over an existing one (it would be overwritten)."""
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out} is a file, not a run directory")
    if any((out / name).exists() for name in _RUN_FILES):
        raise UserError(f"{out} already holds a run; pass --resume to continue it or choose "
                         "another --out")
    return None


def remove_stale(out: Path) -> None:
    """A fresh run starts from an empty log (old checkpoints/models would mislead)."""
    for name in ("log.csv", *_RUN_FILES):
        (out / name).unlink(missing_ok=True)


def _load_resumable(out: Path) -> dict[str, Any]:
    """``out/checkpoint.pt``, or an error that names the last good checkpoint if it is
    damaged (a resume never starts over silently)."""
    path = out / "checkpoint.pt"
    try:
        return load_checkpoint(path)
    except CheckpointError as exc:
        if not path.exists():
            raise
        good = last_good(out)
        if good is None:
            raise CheckpointError(path, f"{exc.problem}; cannot resume, and there is no "
                                             "earlier good checkpoint (nothing was changed)"
                                       ) from None
        prev, data = good
        raise CheckpointError(path, f"{exc.problem}; cannot resume from it. The last good "
                                         f"checkpoint is {prev} (update {data['updates']}, "
                                         f"{data['frames']:,} frames): move it to {path} to "
                                         "resume from there (nothing was changed)") from None


def checked_resume(config: TrainConfig, out: Path) -> dict[str, Any]:
    """Load ``out/checkpoint.pt`` and check that it belongs to the same configuration."""
    data = _load_resumable(out)
    path = out / "checkpoint.pt"
    try:
        saved = TrainConfig.from_dict(data["config"])
    except UserError as exc:
        raise CheckpointError(path, f"its config is invalid: {exc}") from None
    note_migrated(path, [("checkpoint.pt", data["run_format"])])
    mine, theirs = config.to_dict(), saved.to_dict()
    ignored = {"frames", "progress_bar", "tensorboard", "out", "config_version", "pretrained"}
    diff = sorted(k for k in mine if k not in ignored and mine[k] != theirs.get(k))
    if diff:
        raise UserError(f"cannot resume {out}: the config differs from the checkpoint's in {diff}")
    if config.pretrained != saved.pretrained:
        _check_same_module(config, data, out)
    return data


def started_from(data: dict[str, Any]) -> str | None:
    """SHA-256 of the LTL module that a checkpointed run started from: its recorded
    ``pretrained_sha256``, or (checkpoints written before it was recorded) that of the file
    still at the recorded path; None: no module, or it is gone."""
    recorded = data.get("pretrained_sha256")
    return recorded or pretrained_digest(data["config"].get("pretrained"))


def _check_same_module(config: TrainConfig, data: dict[str, Any], out: Path) -> None:
    """A resumed run may find its pretrained module at another path, but it must be the same."""
    mine, theirs = pretrained_digest(config.pretrained), started_from(data)
    if mine is None or mine != theirs:
        was = data["config"].get("pretrained")
        raise UserError(f"cannot resume {out}: it was trained from the LTL module {was!r}, and "
                        f"--pretrained {config.pretrained!r} is not the same file (SHA-256 "
                        f"{(mine or 'unreadable')[:12]} vs {(theirs or 'unknown')[:12]})")


def write_checkpoint(out: Path, config: TrainConfig, model, optimizer, rng, live: Live,
                     frames: int, updates: int, pretrained_sha256: str | None = None) -> None:
    """Write ``checkpoint.pt`` atomically with everything :func:`_restore` needs (and the
    SHA-256 of the LTL module the run started from, :func:`started_from`)."""
    env_bytes = pickle_or_none(live.envs)
    save_checkpoint(
        out / "checkpoint.pt", config=config.to_dict(), model_config=model_config_of(model),
        pretrained_sha256=pretrained_sha256,
        model=model.state_dict(),
        optimizer=optimizer.state_dict(), rng=rng_states(rng), frames=frames,
        updates=updates, envs=env_bytes, obs=pickle_or_none(live.obs) if env_bytes else None,
        state=live.state, episode_start=live.episode_start, ep_return=live.ep_return,
        ep_disc=live.ep_disc, ep_len=live.ep_len)


def restore(data: dict, model, optimizer, rng, envs, config: TrainConfig, out: Path):
    """Put a checkpoint back: weights, optimizer, RNGs, env and episodes in flight."""
    import pickle
    load_weights(model, data["model"], out / "checkpoint.pt", data, config, None)
    optimizer.load_state_dict(data["optimizer"])
    if data["envs"] is not None:
        envs.close()
        envs = pickle.loads(data["envs"])
        live = Live(envs, pickle.loads(data["obs"]), data["state"], data["episode_start"],
                    data["ep_return"], data["ep_disc"], data["ep_len"])
    else:  # env not picklable: a reproducible re-seed from (seed, update)
        live = fresh_live(envs, model, config.num_envs, config.seed + 7919 * data["updates"])
    restore_rng_states(data["rng"], rng)
    return live, data["frames"], data["updates"]


def load_run(path: str | Path, env_factory: EnvFactory | None = None,
             model_factory: ModelFactory | None = None) -> Run:
    """Rebuild a run's model from ``config.json`` + ``model.pt`` (else ``checkpoint.pt``).

    Every file is checked (see ``ltlrl.training.runfiles``): a missing, damaged, foreign or
    too new one raises a ``RunFileError`` naming it; older run formats are read with a note.
    ``shipped:<name>`` loads a policy that ships with the package.
    """
    path = artefacts.resolve(path)
    config, config_format = read_config(path)
    weights = path / "model.pt"
    if weights.is_file():
        data, fmt = read_model_file(weights)
    elif (path / "checkpoint.pt").is_file():
        weights = path / "checkpoint.pt"
        data = load_checkpoint(weights)
        fmt = data["run_format"]
    else:
        raise RunFileError(path, "has config.json but neither model.pt nor checkpoint.pt (the "
                                 "run ended before its first checkpoint, or they were not copied)")
    note_migrated(path, [("config.json", config_format), (weights.name, fmt)])
    loaded = with_saved_model_config(dataclass_replace_pretrained(config),
                                     data.get("model_config"), weights, data)
    factory = model_factory or make_model
    envs = (env_factory or make_envs)(loaded, loaded.seed)
    try:
        model = factory(loaded, envs)
        build = None if model_factory is not None else (lambda c: factory(c, envs))
        load_weights(model, data["model"], weights, data, loaded, build)
    finally:
        envs.close()
    model.eval()
    log = read_log(path) if (path / "log.csv").is_file() else []
    return Run(config, model, path, int(data["frames"]), int(data["updates"]), log)


def dataclass_replace_pretrained(config: TrainConfig) -> TrainConfig:
    """The config without the pretrained path (the weights come from the run itself)."""
    import dataclasses
    return dataclasses.replace(config, pretrained=None, freeze_ltl=False,
                               pretrained_columns={})
