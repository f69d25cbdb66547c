"""A run directory's ``config.json`` and ``model.pt``: written with the run-format stamp, read
with checks that turn every damaged, foreign or outdated file into a one-line
:class:`~ltlrl.errors.RunFileError` naming the file and the problem.

A model's weights are matched against the model this ltlrl builds before loading: a mismatch
lists the missing and unexpected parameters and says which model option or version fits.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeGuard

import torch

from ..artefacts import is_shipped
from ..atomic_write import atomic_output
from ..errors import RunFileError, UserError, brief
from ..runformat import file_format, package_version, stamp, strip_stamp, written_by
from .config import TrainConfig

MODEL_FILE_FORMAT = "ltlrl-model-1"      # the kind tag of model.pt (its version is run_format)
# what identifies a run: every config.json ever written has these (later fields have defaults)
REQUIRED_CONFIG_FIELDS = ("env", "tasks", "method", "seed", "num_envs", "ppo")
# the fields that hold paths: config.json stores them relative to the run's parent folder
PATH_FIELDS = ("out", "pretrained")


# --------------------------------------------------------------------------- config.json


def write_config(config: TrainConfig, out: Path) -> None:
    """Write ``out/config.json`` (stamped, its paths portable: :func:`portable_paths`)
    atomically."""
    out.mkdir(parents=True, exist_ok=True)
    data = portable_paths({**stamp(), **config.to_dict()}, out)
    with atomic_output(out / "config.json") as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


def portable_paths(data: dict[str, Any], run: Path) -> dict[str, Any]:
    """A config.json's ``data`` about to be written into ``run`` (its paths relative to the
    working directory), with its paths relative to the folder holding the run instead."""
    shipped = is_shipped(data.get("out") or "")   # a shipped policy keeps its name
    absolute = {**data, "out": data["out"] if shipped else str(Path(run).resolve())}
    if _is_path(data.get("pretrained")):
        absolute["pretrained"] = str(Path(data["pretrained"]).resolve())
    return relative_paths(absolute)


def relative_paths(data: dict[str, Any]) -> dict[str, Any]:
    """A config.json's ``data`` without machine paths: an absolute ``out`` becomes the run's
    name, an absolute ``pretrained`` a path from the run's parent; relative values (already
    so) and ``shipped:`` names stay as they are. Used on write and when results are committed."""
    out, pretrained = data.get("out"), data.get("pretrained")
    fixed = dict(data)
    if _is_path(out) and os.path.isabs(out):
        fixed["out"] = os.path.basename(os.path.normpath(out))
    if _is_path(pretrained) and os.path.isabs(pretrained):
        parent = os.path.dirname(os.path.normpath(out)) if _is_path(out) and os.path.isabs(out) \
            else None
        fixed["pretrained"] = (os.path.relpath(pretrained, parent) if parent
                               else os.path.basename(pretrained))
    return fixed


def _is_path(value: Any) -> TypeGuard[str]:
    """Whether a path field's value is a path (not empty, not ``shipped:``; a damaged file's
    other values are left for the config's own checks)."""
    return isinstance(value, str) and bool(value) and not is_shipped(value)


def resolved_paths(data: dict[str, Any], run: Path) -> dict[str, Any]:
    """A config.json's ``data`` read from ``run``, its relative paths taken from the folder
    holding the run (absolute ones, which older versions wrote, are left as they are)."""
    return {**data, **{key: os.path.normpath(Path(run).parent / data[key])
                       for key in PATH_FIELDS if _is_path(data.get(key))}}


def read_config(run: Path) -> tuple[TrainConfig, int]:
    """The run's validated config and the run format of its ``config.json``."""
    if not run.exists():
        raise RunFileError(run, "no such run directory")
    if not run.is_dir():
        raise RunFileError(run, "not a run directory (a file; a run is a folder with "
                                "config.json)")
    path = run / "config.json"
    if not path.is_file():
        raise RunFileError(run, "not a run directory (no config.json)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise RunFileError(path, "not a text file (damaged?)") from None
    except json.JSONDecodeError as exc:
        raise RunFileError(path, f"not valid JSON: {exc.msg} at line {exc.lineno}, column "
                                 f"{exc.colno} (damaged or truncated?)") from None
    if not isinstance(data, dict):
        raise RunFileError(path, f"holds a JSON {type(data).__name__}, not a run config object")
    fmt = file_format(path, data)
    missing = [k for k in REQUIRED_CONFIG_FIELDS if k not in data]
    if missing:
        raise RunFileError(path, f"incomplete run config: lacks {missing}")
    try:
        config = TrainConfig.from_dict(resolved_paths(strip_stamp(data), run)).validate()
    except UserError as exc:
        raise RunFileError(path, f"invalid run config: {exc}") from None
    return config, fmt


# --------------------------------------------------------------------------- model.pt


def model_config_of(model: Any) -> dict[str, Any] | None:
    """The resolved ``ModelConfig`` of a model as plain data (None for other models)."""
    config = getattr(model, "config", None)
    return None if config is None or not hasattr(config, "to_dict") else config.to_dict()


def save_model(model: Any, config: TrainConfig, path: Path, frames: int, updates: int) -> None:
    """Save the final model (state dict, config, ModelConfig; stamped) atomically."""
    payload = {"format": MODEL_FILE_FORMAT, **stamp(), "config": config.to_dict(),
               "model_config": model_config_of(model), "model": model.state_dict(),
               "frames": frames, "updates": updates}
    with atomic_output(path) as tmp:
        torch.save(payload, tmp)


def load_torch_file(path: Path, what: str) -> Any:
    """``torch.load`` a run file; a missing, truncated or corrupt one is a RunFileError."""
    if not path.is_file():
        raise RunFileError(path, f"missing (no {what})")
    try:
        return torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # noqa: BLE001 - torch raises many types for a damaged file
        raise RunFileError(path, f"corrupt or truncated {what}: torch cannot read it "
                                 f"({brief(exc)})") from None


def check_payload(path: Path, data: Any, kind: str, what: str, keys: tuple[str, ...]) -> int:
    """Check a loaded file's kind tag, run format and required keys; return its run format."""
    if not isinstance(data, dict) or data.get("format") != kind:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise RunFileError(path, f"not an {what} (format {found!r}, expected {kind!r})")
    fmt = file_format(path, data)
    missing = [k for k in keys if k not in data]
    if missing:
        raise RunFileError(path, f"incomplete {what}: lacks {missing}")
    if not isinstance(data["model"], Mapping) or not all(
            isinstance(v, torch.Tensor) for v in data["model"].values()):
        raise RunFileError(path, f"damaged {what}: 'model' is not a state dict of tensors")
    for key in ("frames", "updates"):
        if key in keys and (isinstance(data[key], bool) or not isinstance(data[key], int)):
            raise RunFileError(path, f"damaged {what}: {key!r} is {data[key]!r}, not an int")
    return fmt


def read_model_file(path: Path) -> tuple[dict[str, Any], int]:
    """A checked ``model.pt`` payload and its run format."""
    data = load_torch_file(path, "model file")
    fmt = check_payload(path, data, MODEL_FILE_FORMAT, "ltlrl model file",
                        ("model", "frames", "updates"))
    return data, fmt


# --------------------------------------------------------------------------- fitting weights


def with_saved_model_config(config: TrainConfig, saved: Mapping[str, Any] | None,
                            path: Path, data: Mapping[str, Any]) -> TrainConfig:
    """``config`` whose model options are the ModelConfig recorded in the file (format 2+), so
    that a later change of ModelConfig defaults cannot change the architecture of old runs."""
    if not saved:
        return config
    from ..agents.model import ModelConfig
    known = {f.name for f in dataclasses.fields(ModelConfig)}
    unknown = sorted(set(saved) - known)
    if unknown:
        raise RunFileError(path, f"records model option(s) {unknown} that this ltlrl "
                                 f"{package_version()} does not know (written by "
                                 f"{written_by(data)}): load it with that version or a newer one")
    own = {k: v for k, v in saved.items() if k not in ("encoder", "recurrent")}
    return dataclasses.replace(config, model=own)


def state_differences(model: Any, state: Mapping[str, Any]) -> list[str]:
    """What keeps ``state`` from loading into ``model``: missing, unexpected, reshaped."""
    own = model.state_dict()
    missing = sorted(set(own) - set(state))
    unexpected = sorted(set(state) - set(own))
    reshaped = sorted(k for k in set(own) & set(state)
                      if tuple(own[k].shape) != tuple(state[k].shape))
    out = []
    if missing:
        out.append(f"missing parameters {_short(missing)}")
    if unexpected:
        out.append(f"unexpected parameters {_short(unexpected)}")
    if reshaped:
        out.append("other shapes " + _short([f"{k} {tuple(state[k].shape)} here "
                                             f"{tuple(own[k].shape)}" for k in reshaped]))
    return out


def _short(items: list[str], limit: int = 6) -> str:
    shown = ", ".join(items[:limit])
    return f"[{shown}{f', ... ({len(items)} in all)' if len(items) > limit else ''}]"


# ModelConfig options that change parameters, with the values worth trying on a mismatch.
def _candidate_options() -> dict[str, tuple[Any, ...]]:
    from ..agents.encoders import RNN_VARIANTS
    from ..agents.env_modules import ENV_MODULES
    from ..agents.model import HEADS, MEMORIES, ModelConfig
    from ..agents.vocabulary import ENCODINGS
    choices: dict[str, tuple[Any, ...]] = {
        "memory": MEMORIES, "env_module": ENV_MODULES, "heads": HEADS,
        "proposition_encoding": ENCODINGS, "gnn_input": ("linear", "pad"),
        "rnn_variant": RNN_VARIANTS}
    for f in dataclasses.fields(ModelConfig):
        if isinstance(f.default, bool) and f.name != "recurrent":
            choices[f.name] = (True, False)
    return choices


def suggest_options(config: TrainConfig, state: Mapping[str, Any],
                    build: Callable[[TrainConfig], Any]) -> list[dict[str, Any]]:
    """Single model options (``{name: value}``) under which ``state`` would load."""
    fits = []
    for name, values in _candidate_options().items():
        current = config.model.get(name)
        for value in values:
            if value == current:
                continue
            trial = dataclasses.replace(config, model={**config.model, name: value})
            try:
                model = build(trial)
            except (UserError, TypeError):
                continue
            if not state_differences(model, state):
                fits.append({name: value})
    return fits


def load_weights(model: Any, state: Mapping[str, Any], path: Path, data: Mapping[str, Any],
                 config: TrainConfig, build: Callable[[TrainConfig], Any] | None) -> None:
    """Load ``state`` into ``model`` or refuse, listing the differences and what would fit."""
    diffs = state_differences(model, state)
    if not diffs:
        model.load_state_dict(state)
        return
    hint = f"it was written by {written_by(data)}, this is ltlrl {package_version()}"
    fits = suggest_options(config, state, build) if build is not None else []
    if fits:
        opts = " or ".join(json.dumps(f) for f in fits)
        hint += f"; it loads with the model option {opts} (config.json \"model\" field)"
    else:
        hint += "; load it with the ltlrl version that wrote it"
    raise RunFileError(path, f"its weights do not fit the {config.method} model this ltlrl "
                             f"builds for the run's config: {'; '.join(diffs)}; {hint}")
