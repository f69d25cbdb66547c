"""``ltlrl render WORLD``: a GIF (or PNG) of an episode following an LTL task.

The task progresses each step through the Taskable wrapper of the registered env; frames come
from the wrapper's ``render()``, which captions them with the progressed task at a fixed size.
The episode ends where the world's own time limit ends it (or at ``--steps``). The actions come
from a trained agent (``--agent RUN``), ZoneEnv's scripted driver, or random actions.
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
POLICIES = ("random", "scripted")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``render`` sub-command."""
    p = subparsers.add_parser(
        "render", help="render an episode of an environment following an LTL task to a GIF",
        description="Render an episode of a world following an LTL task, played by a trained "
                    "agent, ZoneEnv's scripted driver or random actions, to an animated GIF "
                    "(or the final frame to a PNG).",
    )
    p.add_argument("env", nargs="?", choices=ENVS,
                   help="world to render (default with --agent: the run's own world)")
    p.add_argument("--task", default=None,
                   help='LTL task in Spot syntax, e.g. "F blue & F (green & F yellow)" '
                        "(default: one drawn from the world's default task distribution)")
    p.add_argument(
        "--out", required=True, type=Path, help="output file (.gif animation or .png final frame)"
    )
    p.add_argument("--agent", metavar="RUN",
                   help="let a trained run act: a run directory or shipped:<name>, on its own "
                        "world, map and tasks (default: no agent, --policy acts)")
    p.add_argument("--policy", choices=POLICIES, default=None,
                   help="without --agent: random actions, or (ZoneEnv) steer to the zone the "
                        "task needs next (default: scripted on zones, random elsewhere)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed for the layout and the random policy (default: 0)")
    p.add_argument("--steps", type=_positive_int, default=None,
                   help="stop after this many steps, if the world's time limit has not ended "
                        "the episode first (default: the world's time limit)")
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


def make_env(name: str, task_text: str | None, max_steps: int | None = None,
             size: int | None = None) -> Any:
    """The registered Taskable world ``name`` rendering rgb_array, with the given task if any
    (else its default task distribution); ``max_steps`` replaces the world's time limit (None:
    keep it); ``size``: ZoneEnv's picture width."""
    import gymnasium as gym

    from ltlcore.tasks import FixedTasks
    from ltlrl.envs import WORLDS

    if name not in WORLDS:
        raise UserError(f"unknown world {name!r}; registered: {', '.join(sorted(WORLDS))}")
    options: dict[str, Any] = {"render_mode": "rgb_array"}
    if max_steps is not None:
        options["timeout"] = max_steps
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


class _LastObservation:
    """Remembers the env's latest observation, for a policy that acts on observations."""

    def __init__(self, env: Any) -> None:
        self.env, self.obs = env, None
        self.reset, self.step = self._reset, self._step

    def _reset(self, **kwargs: Any) -> Any:
        self.obs, info = self.env.reset(**kwargs)
        return self.obs, info

    def _step(self, action: Any) -> Any:
        result = self.env.step(action)
        self.obs = result[0]
        return result

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)


def agent_env_and_policy(ref: str, world: str | None, task: str | None,
                         size: int | None) -> tuple[Any, Callable[[Any], Any]]:
    """A trained agent's own env (rgb_array) and a policy asking the agent for each action."""
    from ltlcore.tasks import FixedTasks

    from ..loading import load
    agent = load(ref)
    own = agent.config.env
    if world is not None and world != own:
        raise UserError(f"--agent {ref} was trained on {own!r}, not {world!r}; leave out the "
                        "world to use its own")
    options: dict[str, Any] = {"render_mode": "rgb_array"}
    if own == "zones" and size is not None:
        options["render_size"] = size
    if task is not None:
        props = agent.make_env().get_wrapper_attr("propositions")
        options["tasks"] = FixedTasks((parse_task(task, props, world=own),), props)
    env = _LastObservation(agent.make_env(**options))
    memory: dict[str, Any] = {"state": None}

    def act(progressed: Any) -> Any:
        action, memory["state"] = agent.predict(env.obs, memory["state"], deterministic=True)
        return action
    return env, act


def _env_and_policy(args: argparse.Namespace) -> tuple[Any, Callable[[Any], Any]]:
    """The env to render and what chooses its actions, as the arguments say."""
    from ..agents.scripted import random_policy, scripted_policy

    if args.agent:
        if args.policy is not None:
            raise UserError("--policy is for rendering without --agent; give one of them")
        return agent_env_and_policy(args.agent, args.env, args.task, args.size)
    if args.env is None:
        raise UserError(f"name a world to render ({', '.join(ENVS)}), or give --agent RUN")
    policy = args.policy or ("scripted" if args.env == "zones" else "random")
    if policy == "scripted" and args.env != "zones":
        raise UserError(
            f"the scripted policy drives ZoneEnv only; use --policy random for {args.env}"
        )
    env = make_env(args.env, args.task, None, args.size)
    if policy == "scripted":
        return env, scripted_policy(env, env.propositions, args.seed)
    return env, random_policy(env, args.seed)


def run(args: argparse.Namespace) -> int:
    """Render one episode as asked on the command line."""
    _check_out(args.out)
    env, policy = _env_and_policy(args)
    import gymnasium as gym

    steps = args.steps or env.get_wrapper_attr("max_steps")
    try:
        frames, summary = record_episode(env, policy, args.seed, steps, args.every)
    except gym.error.Error as exc:  # e.g. a user's env whose renderer is not installed
        raise UserError(f"the env cannot draw its pictures: {exc}") from None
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
