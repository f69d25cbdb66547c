"""Bringing runs trained outside a sweep into it (``ltlrl sweep EXP --adopt DIR``).

A researcher often has runs made by hand, or by another experiment, that are exactly some of
a sweep's trials. A finished run in ``DIR/<trial name>/`` is adopted when its settings equal
the trial's in everything but where it was written and how long it trained:

* trained for no more frames than the trial asks (it resumes from its last checkpoint to the
  trial's frames, training no frame twice);
* a ``*-pre`` trial's run started from the very module that the sweep's pretraining trial
  holds: the same bytes, by the SHA-256 that its checkpoint records (older checkpoints: the
  file still at its recorded path). Resuming it then finds the module at the sweep's path.

Its files are copied into the sweep's run folder (the source is left as it is), with an
``adopted.json`` saying where they came from; the trial's record repeats it.

Another sweep's *results* of the very same trial (its ``trial.json`` record, e.g. Figure 3's
``gnn`` trials, which Figure 4 runs too) are adopted as they are, without a run
(:func:`adopt_results`).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..atomic_write import atomic_output
from .portable import committed_text, source_path

ADOPTED_FILE = "adopted.json"
RECORD_FILE = "trial.json"   # a sweep's record of a finished trial (ltlrl.sweep)
RUN_FILES = ("config.json", "log.csv", "checkpoint.pt", "checkpoint.prev.pt", "model.pt",
             "ltl_module.pt")
# Settings that say where and how long a run trained, not what it trained.
UNCOMPARED = {"out", "frames", "progress_bar", "tensorboard", "config_version", "pretrained",
              "run_format", "written_by"}


@dataclass(frozen=True)
class Adoption:
    """One adopted run: which trial, from where, and how far it had trained."""

    trial: str
    source: Path
    frames: int


def settings(config: dict[str, Any]) -> dict[str, Any]:
    """What a run trained (env, tasks, method, seed, PPO, model...), without where and how long."""
    return {k: v for k, v in config.items() if k not in UNCOMPARED}


def finished_frames(run: Path) -> int | None:
    """Frames of a finished run's model.pt (None: not finished, or not readable)."""
    import torch

    try:
        return int(torch.load(run / "model.pt", map_location="cpu", weights_only=False)["frames"])
    except Exception:  # noqa: BLE001 - an unreadable model is simply not adoptable
        return None


def checkpointed_frames(run: Path) -> int:
    """Frames of the run's checkpoint (0: none), which a run resumed and stopped again has
    past its model.pt."""
    from ..errors import UserError
    from ..training.checkpoint import load_checkpoint

    if not (run / "checkpoint.pt").is_file():
        return 0
    try:
        return int(load_checkpoint(run / "checkpoint.pt")["frames"])
    except UserError:
        return 0


def _trained_past(config: dict[str, Any], model_frames: int, run: Path, trial_frames: int
                  ) -> int | None:
    """The frames the run trained when they are past the trial's (None: not past). Neither
    config.json (a resumed run keeps its first) nor model.pt (a resumed run that stopped has
    its checkpoint further on) says it alone; training stops at the first whole update at or
    past the frames asked, so the trial's own end is that update."""
    per_update = int(config["ppo"]["steps_per_update"])
    trained = max(model_frames, checkpointed_frames(run))
    trial_end = -(-trial_frames // per_update) * per_update
    return trained if trained > trial_end else None


def _read_config(run: Path) -> dict[str, Any] | None:
    """The run's config as the trainer reads it (legacy fields filled in), or None."""
    from ..errors import UserError
    from ..training.runfiles import read_config

    try:
        return read_config(run)[0].to_dict()
    except UserError:
        return None


def why_not(trial: Any, source: Path, expected: dict[str, Any], module: Path | None) -> str | None:
    """Why ``source`` cannot stand for ``trial`` (None: it can). ``module`` is the LTL module
    that the sweep's pretraining trial holds, for a ``*-pre`` trial."""
    config = _read_config(source)
    if config is None:
        return "no readable config.json"
    frames = finished_frames(source)
    if frames is None:
        return "not finished (no readable model.pt)"
    past = _trained_past(config, frames, source, trial.frames)
    if past is not None:
        return f"trained {past:,} frames, more than the trial's {trial.frames:,}"
    diff = sorted(k for k in set(settings(config)) | set(settings(expected))
                  if config.get(k) != expected.get(k))
    if diff:
        return f"settings differ in {diff}"
    if trial.pretrained_from and not _same_module(source, module):
        return f"did not start from the module of the sweep's {trial.pretrained_from}"
    if trial.is_pretraining and not (source / "ltl_module.pt").is_file():
        return "a pretraining without its ltl_module.pt"
    return None


def _same_module(run: Path, module: Path | None) -> bool:
    """Whether ``run`` started from the LTL module ``module`` (the same bytes)."""
    from ..errors import UserError
    from ..training.checkpoint import load_checkpoint, started_from
    from ..training.factories import pretrained_digest

    if module is None or not module.is_file():
        return False
    try:
        used = started_from(load_checkpoint(run / "checkpoint.pt"))
    except UserError:
        return False
    return used is not None and used == pretrained_digest(str(module))


def _recorded_results(folder: Path) -> bool:
    """Whether ``folder`` holds a sweep's recorded results of a trial, without its run."""
    return (folder / RECORD_FILE).is_file() and not (folder / "model.pt").exists()


def _copy_run(source: Path, dest: Path) -> None:
    """Copy a run's files into ``dest`` (each atomically), then mark it adopted."""
    dest.mkdir(parents=True, exist_ok=True)
    for name in RUN_FILES:
        if (source / name).is_file():
            with atomic_output(dest / name) as tmp:
                shutil.copyfile(source / name, tmp)
    with atomic_output(dest / ADOPTED_FILE) as tmp:
        tmp.write_text(json.dumps({"source": str(source.resolve())}, indent=2) + "\n")


def adopt_runs(trials: Iterable[Any], pending: set[str], run_dir: Any, sources: Iterable[Path],
               expected_config: Any, write: Any = print) -> list[Adoption]:
    """Adopt, for each trial named in ``pending`` (no run folder yet), the first matching run
    of ``sources``; ``expected_config(trial)`` is the config dict the sweep would train it with.
    Pretraining trials come first, so that their ``*-pre`` trials can match them."""
    trials = list(trials)
    by_name = {t.name: t for t in trials}
    done: list[Adoption] = []
    for trial in sorted(trials, key=lambda t: not t.is_pretraining):
        if trial.name not in pending:
            continue
        parent = by_name.get(trial.pretrained_from) if trial.pretrained_from else None
        module = run_dir(parent) / "ltl_module.pt" if parent is not None else None
        if parent is not None and (finished_frames(run_dir(parent)) or 0) < parent.frames:
            write(f"not adopting {trial.name} yet: its pretraining {parent.name} is not "
                  "trained to its frames (its final module is not known)")
            continue
        for folder in sources:
            source = Path(folder) / trial.name
            if not source.is_dir() or _recorded_results(source):
                continue                 # nothing, or another sweep's results (adopt_results)
            reason = why_not(trial, source, expected_config(trial), module)
            if reason:
                write(f"not adopting {source}: {reason}")
                continue
            _copy_run(source, run_dir(trial))
            done.append(Adoption(trial.name, source, finished_frames(source) or 0))
            write(f"adopted {source} as {trial.name}")
            break
    return done


def adopt_results(trials: Iterable[Any], pending: set[str], result_dir: Any,
                  sources: Iterable[Path], recorded: Any, write: Any = print) -> list[Adoption]:
    """Adopt, for each trial named in ``pending``, the results that another sweep recorded for
    the very same trial: ``DIR/<trial name>/`` with a record (``trial.json``), when
    ``recorded(trial, DIR/<trial name>)`` holds (the record is of this trial, and the results
    it needs are there). Its files are copied into ``result_dir(trial)``, the
    record last (it marks the trial done) with ``adopted_from`` naming the source. No model
    comes with them, so a trial that still needs one (a ``*-pre`` trial, whose module must be
    this sweep's) is left to :func:`adopt_runs`."""
    done: list[Adoption] = []
    for trial in trials:
        if trial.name not in pending:
            continue
        for folder in sources:
            source = Path(folder) / trial.name
            record = source / RECORD_FILE
            if not record.is_file():
                continue                         # not recorded results (a run, or nothing)
            if trial.pretrained_from:
                write(f"not adopting {source}: the results of a *-pre trial come only with "
                      "its run (adopt that from runs/), whose module can be checked")
                continue
            if not recorded(trial, source):
                write(f"not adopting {source}: recorded for other settings (or its "
                      "evaluations are missing)")
                continue
            _copy_results(source, result_dir(trial))
            saved = json.loads(record.read_text())
            done.append(Adoption(trial.name, source, int(saved.get("frames", 0))))
            write(f"adopted {source} as {trial.name}")
            break
    return done


def _copy_results(source: Path, dest: Path) -> None:
    """Copy a trial's recorded files into ``dest`` (each atomically), its record last, saying
    where it came from."""
    dest.mkdir(parents=True, exist_ok=True)
    for path in sorted(source.iterdir()):
        if path.is_file() and path.name != RECORD_FILE:
            with atomic_output(dest / path.name) as tmp:
                tmp.write_bytes(path.read_bytes() if path.name != "config.json" else
                                committed_text(path.name, path.read_text()).encode())
    record = json.loads((source / RECORD_FILE).read_text())
    record["adopted_from"] = source_path(source, dest.parents[2])   # root/results/<exp>/<trial>
    with atomic_output(dest / RECORD_FILE) as tmp:
        tmp.write_text(json.dumps(record, indent=2) + "\n")


def adopted_from(run: Path, root: Path) -> str | None:
    """The source a trial's run folder was adopted from, relative to the sweep's ``root``
    (None: trained here)."""
    try:
        source = json.loads((run / ADOPTED_FILE).read_text())["source"]
    except (OSError, ValueError, KeyError):
        return None
    return source_path(Path(source), root)
