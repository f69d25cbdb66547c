"""``ltlrl train``: PPO training with the paper's presets (a thin layer over ``ltlrl.training``)."""

from __future__ import annotations

import argparse
import dataclasses
import json

from ..errors import UserError
from ..training.config import ENVS, METHODS, TASK_FAMILIES, TASK_STREAMS, PPOConfig


def add_common_arguments(parser: argparse.ArgumentParser, default_frames: int) -> None:
    """Options shared by ``train`` and ``pretrain``."""
    parser.add_argument("--tasks", default="avoidance",
                        help=f"task family ({', '.join(TASK_FAMILIES)}) or another "
                             "ltlcore.tasks preset name (default: avoidance)")
    parser.add_argument("--method", default="gnn", help=f"one of {', '.join(METHODS)} (default: gnn)")
    parser.add_argument("--frames", type=int, default=default_frames,
                        help=f"environment frames to train for (default: {default_frames:,})")
    parser.add_argument("--seed", type=int, default=1, help="random seed (default: 1)")
    parser.add_argument("--out", default=None, help="run directory (default: runs/<env>-<tasks>-<method>-s<seed>)")
    parser.add_argument("--num-envs", type=int, default=None,
                        help="parallel environments (default: 16, as torch-ac's procs)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (default: 1)")
    parser.add_argument("--device", default="cpu", help="torch device (default: cpu)")
    parser.add_argument("--checkpoint-every", type=int, default=10, help="updates between checkpoints")
    parser.add_argument("--resume", action="store_true",
                        help="continue the run in --out from its last checkpoint")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.add_argument("--no-tensorboard", action="store_true", help="skip TensorBoard logs")
    parser.add_argument("--ppo", action="append", default=[], metavar="KEY=VALUE",
                        help="override a PPO hyperparameter, e.g. --ppo lr=1e-3 (repeatable); "
                             f"keys: {', '.join(f.name for f in dataclasses.fields(PPOConfig))}")
    parser.add_argument("--env-option", action="append", default=[], metavar="KEY=VALUE",
                        help="extra keyword argument for the env (JSON value), repeatable")
    parser.add_argument("--model", action="append", default=[], metavar="KEY=VALUE",
                        help="override a ModelConfig field (JSON value), e.g. --model "
                             "nesting=right (repeatable; docs/models.md lists the fields)")
    parser.add_argument("--task-streams", choices=TASK_STREAMS, default="shared",
                        help="shared (default, as the authors' runs): every parallel env draws the "
                             "same task sequence; independent: one task stream per env")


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
    return make_config(
        env, args.tasks, args.method, ppo_overrides=ppo, frames=args.frames, seed=args.seed,
        out=out, pretrained=getattr(args, "pretrained", None),
        freeze_ltl=getattr(args, "freeze_ltl", False), device=args.device, threads=args.threads,
        checkpoint_every=args.checkpoint_every, progress_bar=not args.no_progress,
        tensorboard=not args.no_tensorboard, task_streams=args.task_streams,
        env_kwargs=parse_overrides(args.env_option, "--env-option"), **extra)


def register(subparsers) -> None:
    """Add ``ltlrl train``."""
    parser = subparsers.add_parser("train", help="train an agent with PPO (paper presets)",
                                   description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="letterworld", help=f"one of {', '.join(ENVS)}")
    add_common_arguments(parser, default_frames=20_000_000)
    parser.add_argument("--pretrained", default=None, metavar="PATH",
                        help="LTL module saved by `ltlrl pretrain` (ltl_module.pt)")
    parser.add_argument("--freeze-ltl", action="store_true", help="keep the pretrained LTL module fixed")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Train and print where the run went."""
    from ..training import train
    config = config_from_args(args, args.env)
    result = train(config, resume=args.resume)
    last = result.log[-1] if result.log else {}
    print(f"trained {result.frames:,} frames in {result.updates} updates -> {result.path} "
          f"(last discounted return {last.get('discounted_return_mean', float('nan')):.3f})")
    return 0
