"""``ltlrl train``: PPO training with the paper's presets (a thin layer over ``ltlrl.training``)."""

from __future__ import annotations

import argparse
import dataclasses
import json
from typing import Any, Literal, get_args, get_origin, get_type_hints

from ..errors import UserError
from ..fielddocs import field_docs
from ..training.config import PPOConfig, TrainConfig

_FIELDS = {f.name: f for f in dataclasses.fields(TrainConfig)}
_HINTS = get_type_hints(TrainConfig)


# The TrainConfig fields that `train` and `pretrain` take as options: each option's type, help
# and default come from its field (docstring included); only what differs is written here.
COMMON_FIELDS = ("tasks", "method", "frames", "seed", "out", "num_envs", "threads", "device",
                 "checkpoint_every", "progress_bar", "tensorboard", "task_streams")
TRAIN_FIELDS = ("env", "pretrained", "freeze_ltl", "eval_every", "eval_tasks", "eval_episodes",
                "eval_maps")
# switches for the fields that default to True
_OFF_SWITCHES = {"progress_bar": "--no-progress", "tensorboard": "--no-tensorboard"}
# fields whose values argparse checks; the others are checked by TrainConfig.validate()
_CHECKED_CHOICES = ("task_streams", "eval_maps")
# defaults the CLI computes later: the run directory's name and the world's env count
_LATER = {"out": "runs/<env>-<tasks>-<method>-s<seed>", "num_envs": "the world's, 16"}
_METAVARS = {"pretrained": "PATH", "eval_every": "UPDATES", "eval_tasks": "SPLIT",
             "eval_episodes": "N"}
# help written for the command line where a field's docstring speaks of the code
_HELP = {
    "env": "the world: letterworld, zones, doors, bootcamp, or a name given to "
           "ltlrl.register_world (see `ltlrl --import MODULE`). (default: letterworld)",
    "tasks": "task family (avoidance, partially-ordered) or another task preset by name, e.g. "
             "avoidance-depth. (default: avoidance)",
    "num_envs": "parallel environments; each update takes steps_per_update / num_envs steps "
                "in each. (default: the world's, 16)",
    "progress_bar": "hide the progress bar and the parameter counts (default: shown)",
    "tensorboard": "write no TensorBoard logs (default: written to OUT/tb)",
    "pretrained": "LTL module saved by `ltlrl pretrain` (OUT/ltl_module.pt) or shipped:<name>, "
                  "for the -pre methods (default: the shipped module for the world and task "
                  "family where one fits, else required)",
}


def add_field_option(parser: argparse.ArgumentParser, name: str, **overrides: Any) -> None:
    """Add the option of ``TrainConfig`` field ``name``: ``--name-with-dashes``, with the type,
    default, choices and help its field declares (``overrides`` replace any of them)."""
    f = _FIELDS[name]
    doc = field_docs(TrainConfig).get(name, "").replace("``", "`")
    default = overrides.pop("default", f.default)
    if isinstance(default, bool):
        flag = _OFF_SWITCHES.get(name) if default else "--" + name.replace("_", "-")
        if flag is None:
            raise ValueError(f"field {name} defaults to True and has no switch")
        parser.add_argument(flag, dest=name, action="store_false" if default else "store_true",
                            help=_HELP.get(name, doc), **overrides)
        return
    hint = _HINTS[name]
    choices = get_args(hint) if get_origin(hint) is Literal else ()
    options: dict[str, Any] = {"default": None if name in _LATER else default}
    if type(default) in (int, float):
        options["type"] = type(default)
    if name in _CHECKED_CHOICES:
        options["choices"] = choices
    elif choices:
        doc += f" One of {', '.join(choices)}."
    if name in _METAVARS:
        options["metavar"] = _METAVARS[name]
    shown = _LATER.get(name, f"{default:,}" if type(default) is int else default)
    options["help"] = _HELP.get(name, f"{doc} (default: {shown})")
    options.update(overrides)
    parser.add_argument("--" + name.replace("_", "-"), **options)


def add_common_arguments(parser: argparse.ArgumentParser, default_frames: int) -> None:
    """Options shared by ``train`` and ``pretrain``."""
    for name in COMMON_FIELDS:
        add_field_option(parser, name, **({"default": default_frames} if name == "frames" else {}))
    parser.add_argument("--resume", action="store_true",
                        help="continue the run in --out from its last checkpoint")
    parser.add_argument("--ppo", action="append", default=[], metavar="KEY=VALUE",
                        help="override a PPO hyperparameter, e.g. --ppo lr=1e-3 (repeatable); "
                             f"keys: {', '.join(f.name for f in dataclasses.fields(PPOConfig))} "
                             "(default: the paper's preset for env, tasks and method)")
    parser.add_argument("--env-option", action="append", default=[], metavar="KEY=VALUE",
                        help="extra keyword argument for the env (JSON value), repeatable "
                             "(default: none, the world's defaults)")
    parser.add_argument("--model", action="append", default=[], metavar="KEY=VALUE",
                        help="override a model option (JSON value), e.g. --model "
                             "nesting=right (repeatable; docs/models.md lists them; default: "
                             "the authors' architecture for the method)")


def parse_overrides(items: list[str], what: str, types: dict[str, type] | None = None) -> dict:
    """``KEY=VALUE`` strings → dict (values parsed as JSON, else kept as strings)."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UserError(f"{what} expects KEY=VALUE, got {item!r}")
        if types is not None and key not in types:
            raise UserError(f"unknown {what} key {key!r}; valid: {', '.join(types)}")
        try:
            parsed = json.loads(value)
        except json.JSONDecodeError:
            parsed = value
        if types is not None:
            want = types[key]
            if want is float and isinstance(parsed, int) and not isinstance(parsed, bool):
                parsed = float(parsed)
            if not isinstance(parsed, want) or (want is int and isinstance(parsed, bool)):
                raise UserError(f"{what} {key} must be {want.__name__}, got {value!r}")
        out[key] = parsed
    return out


def config_from_args(args: argparse.Namespace, env: str):
    """Build the validated TrainConfig the arguments describe."""
    from ..training import make_config
    types = {f.name: type(f.default) for f in dataclasses.fields(PPOConfig)}
    ppo = parse_overrides(args.ppo, "--ppo", types)
    extra = {"num_envs": args.num_envs} if args.num_envs is not None else {}
    model = parse_overrides(args.model, "--model")
    if model:
        from ..agents.model import ModelConfig
        ModelConfig.from_dict(model)  # names and values checked now, with ModelConfig's message
        extra["model"] = model
    out = args.out or f"runs/{env}-{args.tasks}-{args.method}-s{args.seed}"
    fields = {name: getattr(args, name) for name in COMMON_FIELDS + TRAIN_FIELDS
              if hasattr(args, name) and name not in ("out", "num_envs", "env")}
    return make_config(env, ppo_overrides=ppo, out=out,
                       env_kwargs=parse_overrides(args.env_option, "--env-option"),
                       **fields, **extra)


def budget_line(config: TrainConfig) -> str:
    """What a run is about to do: its frame budget, in updates, and where it goes."""
    updates = -(-config.frames // config.ppo.steps_per_update)
    return (f"training {config.method} on {config.env} ({config.env_tasks or 'its own tasks'}) "
            f"for {config.frames:,} frames ({updates:,} updates of "
            f"{config.ppo.steps_per_update:,} steps; --frames sets the budget) -> {config.out}")


def register(subparsers) -> None:
    """Add ``ltlrl train``."""
    parser = subparsers.add_parser("train", help="train an agent with PPO (paper presets)",
                                   description="Train an agent with PPO, with the paper's "
                                               "hyperparameters for the world, task family "
                                               "and method unless overridden.")
    add_field_option(parser, "env")
    add_common_arguments(parser, default_frames=TrainConfig.frames)
    for name in TRAIN_FIELDS[1:]:
        add_field_option(parser, name)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Train and print where the run went."""
    from ..training import train
    config = config_from_args(args, args.env)
    print(budget_line(config))
    result = train(config, resume=args.resume)
    last = result.log[-1] if result.log else {}
    print(f"trained {result.frames:,} frames in {result.updates} updates -> {result.path} "
          f"(last discounted return {last.get('discounted_return_mean', float('nan')):.3f})")
    return 0
