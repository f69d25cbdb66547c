"""``ltlrl render zones``: a GIF (or PNG) of ZoneEnv following an LTL task (random or scripted).

The task progresses each step through the Taskable wrapper of the registered env; frames come
from the wrapper's ``render()``, which captions them with the progressed task at a fixed size.
The other registered worlds (``letterworld``, ``doors``, ...) render alike under random actions.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic_write import atomic_output
from ..envs.registry import WORLDS
from ..errors import UserError

ENVS = ("zones", *(name for name in WORLDS if name != "zones"))  # zones first: it has a script


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``render`` sub-command."""
    p = subparsers.add_parser(
        "render", help="render an episode of an environment following an LTL task to a GIF",
        description="Render an episode of ZoneEnv (or another world) following an LTL task to an "
                    "animated GIF (or the final frame to a PNG).",
    )
    p.add_argument("env", choices=ENVS, help="environment to render (scripted policy: zones only)")
    p.add_argument("--task", default=None,
                   help='LTL task in Spot syntax, e.g. "F blue & F (green & F yellow)" '
                        "(default: one drawn from the world's default task distribution)")
    p.add_argument(
        "--out", required=True, type=Path, help="output file (.gif animation or .png final frame)"
    )
    p.add_argument("--policy", choices=("random", "scripted"), default="scripted",
                   help="random actions, or steer to the zone the task needs next (default)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed for the layout and the random policy (default: 0)")
    p.add_argument("--steps", type=_positive_int, default=1000, help="maximum steps (default 1000)")
    p.add_argument(
        "--every", type=_positive_int, default=2, help="keep every K-th frame (default 2)"
    )
    p.add_argument(
        "--fps", type=_positive_int, default=25, help="GIF frames per second (default 25)"
    )
    p.add_argument(
        "--size", type=_positive_int, default=384, help="picture width in pixels (default 384)"
    )
    p.set_defaults(func=run)


def _positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


# ---------------------------------------------------------------------- task and env


def parse_task(text: str, propositions: tuple[str, ...], world: str = "ZoneEnv") -> Any:
    """Parse the task and check that it only mentions the env's propositions."""
    from ltlcore import parse

    formula = parse(text)
    unknown = sorted(formula.atoms - set(propositions))
    if unknown:
        raise UserError(f"task mentions {', '.join(unknown)}, which {world} does not have; "
                         f"its propositions are {', '.join(propositions)}")
    return formula


def make_env(name: str, task_text: str | None, max_steps: int, size: int | None = None) -> Any:
    """The registered Taskable world ``name`` rendering rgb_array, with the given task if any
    (else its default task distribution); ``size``: ZoneEnv's picture width."""
    import gymnasium as gym

    from ltlcore.tasks import FixedTasks
    from ltlrl.envs import WORLDS

    if name not in WORLDS:
        raise UserError(f"unknown world {name!r}; registered: {', '.join(sorted(WORLDS))}")
    options: dict[str, Any] = {"render_mode": "rgb_array", "timeout": max_steps}
    if name == "zones" and size is not None:
        options["render_size"] = size
    env = gym.make(WORLDS[name].env_id, **options)
    if task_text is not None:
        propositions = env.get_wrapper_attr("propositions")
        formula = parse_task(task_text, propositions, world=name)
        env.close()
        env = gym.make(
            WORLDS[name].env_id, tasks=FixedTasks((formula,), propositions), **options
        )
    return env


def make_zone_env(formula: Any, size: int, max_steps: int) -> Any:
    """ZoneEnv (rgb_array, ``size`` pixels wide) following ``formula`` (None: the default tasks)."""
    return make_env("zones", None if formula is None else str(formula), max_steps, size)


# ---------------------------------------------------------------------- episode and output


def record_episode(env: Any, policy: Callable[[Any], np.ndarray], seed: int, steps: int,
                   every: int) -> tuple[list[np.ndarray], dict]:
    """Run one episode, keeping every ``every``-th frame and the last; return frames, summary."""
    _, info = env.reset(seed=seed)
    frames = [env.render()]
    total, t, last_info = 0.0, 0, info
    terminated = truncated = False
    while t < steps and not (terminated or truncated):
        _, reward, terminated, truncated, last_info = env.step(policy(last_info["progressed"]))
        total += float(reward)
        t += 1
        if t % every == 0 or terminated or truncated or t == steps:
            frames.append(env.render())
    summary = {
        "steps": t,
        "return": total,
        "task": str(info["task"]),
        "progressed": str(last_info["progressed"]),
        "satisfied": bool(last_info.get("satisfied", False)),
        "falsified": bool(last_info.get("falsified", False)),
    }
    return frames, summary


def _check_out(out: Path) -> str:
    """The output's suffix, which must be .gif or .png."""
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".png"):
        raise UserError(f"--out must end in .gif or .png, got {out.name!r}")
    return suffix


def write_frames(frames: list[np.ndarray], out: Path, fps: int) -> None:
    """Write an animated GIF (holding the last frame) or, for .png, the last frame; atomically."""
    from PIL import Image
    suffix = _check_out(out)
    with atomic_output(out, suffix) as tmp:
        images = [Image.fromarray(f) for f in frames]
        if suffix == ".png":
            images[-1].save(tmp, format="PNG")
        else:
            frame_ms = max(20, round(1000 / fps))
            durations = [frame_ms] * (len(images) - 1) + [1500]
            images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                           duration=durations, loop=0, optimize=False)


def run(args: argparse.Namespace) -> int:
    """Render one episode as asked on the command line."""
    from ..agents.scripted import random_policy, scripted_policy

    _check_out(args.out)
    if args.policy == "scripted" and args.env != "zones":
        raise UserError(
            f"the scripted policy drives ZoneEnv only; use --policy random for {args.env}"
        )
    env = make_env(args.env, args.task, args.steps, args.size)
    if args.policy == "scripted":
        policy = scripted_policy(env, env.propositions, args.seed)
    else:
        policy = random_policy(env, args.seed)
    frames, summary = record_episode(env, policy, args.seed, args.steps, args.every)
    if not isinstance(frames[0], np.ndarray):
        raise UserError(
            f"{args.env} has no picture (render_mode 'rgb_array' gave {type(frames[0]).__name__})"
        )
    write_frames(frames, args.out, args.fps)
    outcome = ("satisfied" if summary["satisfied"] else "falsified" if summary["falsified"]
               else f"unfinished (now: {summary['progressed']})")
    print(f"wrote {args.out}: {len(frames)} frames, {summary['steps']} steps, "
          f"task {summary['task']!r} {outcome}, return {summary['return']:+.1f}")
    return 0
