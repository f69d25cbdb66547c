"""Trained artefacts that ship inside the package, so a new user sees trained agents at once.

* LTL modules pretrained on LTLBootcamp (Section 4.2), one per encoder and task family:
  ``--method gnn-pre`` uses the matching one when no ``--pretrained PATH`` is given, and
  ``load_pretrained("gnn", "avoidance")`` returns it as a formula encoder.
* One trained LetterWorld policy, a run directory that ``ltlrl evaluate`` and
  ``ltlrl play --agent`` accept as ``shipped:<name>``.

Each artefact has a card (JSON) with the run that made it, the command that remakes it and its
final training return. ``python -m ltlrl.shipped RUN_DIR --module|--policy`` adds a new one.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path
from typing import Any

from . import artefacts
from .artefacts import (
    DATA,
    MODULE_ENVS,
    MODULES,
    POLICIES,
    PREFIX,
    card,
    default_module,
    is_shipped,
    module_name,
    resolve,
    shipped_modules,
    shipped_policies,
)
from .atomic_write import atomic_output
from .errors import UserError

# the lookup, re-exported so that ltlrl.shipped keeps its API
__all__ = [
    "DATA", "MODULE_ENVS", "MODULES", "POLICIES", "PREFIX", "card", "default_module", "is_shipped",
    "module_name", "resolve", "shipped_modules", "shipped_policies",
    "module_of_run", "load_pretrained", "ship_module", "ship_policy",
]


def module_of_run(config: dict[str, Any]) -> Path | None:
    """The shipped module that a run with this ``config.json`` trained, if one ships: its card
    records the same config (training is deterministic, so the same module)."""
    from .training.config import TrainConfig

    def settings(data: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in TrainConfig.from_dict(data).to_dict().items() if k != "out"}

    try:
        wanted = settings(config)
    except UserError:
        return None
    for name, path in shipped_modules().items():
        if settings(card(name)["config"]) == wanted:
            return path
    return None


def load_pretrained(encoder: str = "gnn", family: str = "avoidance"):
    """The shipped LTL module for ``encoder`` ('gnn', 'gru') and task ``family``, as a formula
    encoder in eval mode (``module([formula, ...])`` gives one embedding per formula)."""
    from .agents.transfer import read_ltl_module

    return read_ltl_module(resolve(PREFIX + module_name(encoder, family)))


# --------------------------------------------------------------------------- adding artefacts


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _remake_command(config: dict[str, Any]) -> str:
    """The ``ltlrl`` command line that trains the run ``config`` describes again: the preset,
    plus every setting where the run differs from it."""
    from .training.config import make_config

    verb = "pretrain" if config["env"] == "bootcamp" else "train"
    parts = [f"ltlrl {verb}"] + ([] if verb == "pretrain" else [f"--env {config['env']}"])
    parts += [f"--tasks {config['tasks']}", f"--method {config['method']}",
              f"--frames {config['frames']}", f"--seed {config['seed']}"]
    preset = make_config(config["env"], config["tasks"], config["method"],
                         pretrained=config.get("pretrained")).to_dict()
    parts += [f"--ppo {k}={v}" for k, v in sorted(config["ppo"].items())
              if preset["ppo"].get(k) != v]
    parts += [f"--model {k}={v}" for k, v in sorted(config.get("model", {}).items())]
    parts += [f"--env-option {k}={json.dumps(v)}" for k, v in sorted(config["env_kwargs"].items())]
    if config["task_streams"] != preset["task_streams"]:
        parts.append(f"--task-streams {config['task_streams']}")
    if config.get("pretrained"):
        parts.append(f"--pretrained {config['pretrained']}")
    if config["num_envs"] != preset["num_envs"]:
        parts.append(f"--num-envs {config['num_envs']}")
    return " ".join(parts + ["--out RUN"])


def _card(run: Path, config: dict[str, Any], name: str, kind: str, rows: int = 5
          ) -> dict[str, Any]:
    """What made a shipped artefact: its run, the command that remakes it, its final return
    (mean discounted return of the last ``rows`` log rows)."""
    from .training.logging import read_log

    log = read_log(run / "log.csv")
    if not log:
        raise UserError(f"{run}: no training log (log.csv) to take the final return from")
    tail = log[-rows:]
    final = round(sum(r["discounted_return_mean"] for r in tail) / len(tail), 4)
    return {"name": name, "kind": kind, "source_run": run.name, "frames": int(log[-1]["frames"]),
            "final_discounted_return": final, "remake": _remake_command(config),
            "config": {k: v for k, v in config.items() if k != "out"}}


def _write_json(path: Path, data: dict[str, Any]) -> None:
    with atomic_output(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


def _run_config(run: Path) -> dict[str, Any]:
    """The run's config as the trainer reads it (fields older runs lacked filled in)."""
    from .training.runfiles import read_config

    return read_config(run)[0].to_dict()


def ship_module(run: Path) -> Path:
    """Copy a finished pretraining run's LTL module into the package, re-saved in the current
    file format, with its card."""
    from .agents.transfer import read_ltl_module, save_ltl_module

    config = _run_config(run)
    name = module_name(config["method"], config["tasks"])
    modules = artefacts.MODULES     # read here, so that a test can point the lookup elsewhere
    modules.mkdir(parents=True, exist_ok=True)
    dest = save_ltl_module(read_ltl_module(run / "ltl_module.pt"), modules / f"{name}.pt")
    info = _card(run, config, name, "ltl-module") | {"sha256": _sha256(dest)}
    _write_json(modules / f"{name}.json", info)
    return dest


def ship_policy(run: Path, name: str | None = None) -> Path:
    """Copy a finished training run's config and model (not its checkpoints) into the package
    as a shipped policy, re-saved in the current file format, with its card."""
    import dataclasses

    from .training.checkpoint import load_run
    from .training.runfiles import save_model, write_config

    config = _run_config(run)
    name = name or f"{config['env']}-{config['tasks']}-{config['method']}"
    dest = artefacts.POLICIES / name
    loaded = load_run(run)
    shipped_config = dataclasses.replace(loaded.config, out=PREFIX + name)
    write_config(shipped_config, dest)
    save_model(loaded.model, shipped_config, dest / "model.pt", loaded.frames, loaded.updates)
    _write_json(dest / "card.json",
                _card(run, config, name, "policy") | {"sha256": _sha256(dest / "model.pt")})
    return dest


def main(argv: list[str] | None = None) -> int:
    """``python -m ltlrl.shipped RUN --module|--policy [--name NAME]`` (maintainers)."""
    parser = argparse.ArgumentParser(prog="python -m ltlrl.shipped", description=main.__doc__)
    parser.add_argument("run", type=Path, help="a finished run directory")
    kind = parser.add_mutually_exclusive_group(required=True)
    kind.add_argument("--module", action="store_true", help="ship its LTL module (a pretraining)")
    kind.add_argument("--policy", action="store_true", help="ship the whole trained policy")
    parser.add_argument("--name", help="the policy's shipped name (default env-tasks-method)")
    args = parser.parse_args(argv)
    dest = ship_module(args.run) if args.module else ship_policy(args.run, args.name)
    print(f"shipped {dest}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
