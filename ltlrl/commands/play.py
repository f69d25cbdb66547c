"""``ltlrl play letterworld|bootcamp|doors``: play a Taskable env in the terminal, by hand or
by watching a trained agent (``--agent RUN``; ``--agent shipped:letterworld-avoidance-gnn`` is
a policy that ships with the package).

Keys are read as lines from standard input (so a session can be scripted or tested by piping
input): ``w``/``a``/``s``/``d`` (or up/left/down/right) move in the grid worlds; in LTLBootcamp
type the proposition to make true (or its index). ``q`` quits.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

from ..errors import UserError

# Chooses the next action for the observation, or None to quit.
Actor = Callable[[Any], "int | Any | None"]

WORLDS = ("letterworld", "bootcamp", "doors")
MOVE_KEYS = {"w": 0, "up": 0, "d": 1, "right": 1, "s": 2, "down": 2, "a": 3, "left": 3}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``play`` sub-command."""
    p = subparsers.add_parser(
        "play",
        help="play a Taskable env by hand (keys read from stdin lines)",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("world", nargs="?", choices=WORLDS,
                   help="which world to play (with --agent: the run's own world)")
    p.add_argument("--seed", type=int, default=None, help="seed of the map and task draw")
    p.add_argument("--task", default=None, help="the task, in ltlcore syntax (default: drawn)")
    p.add_argument("--tasks", default=None, help="task preset to draw from (default: the world's)")
    p.add_argument("--episodes", type=int, default=1, help="episodes to play (default 1)")
    p.add_argument("--agent", metavar="RUN",
                   help="let a trained run play (a run directory or shipped:<name>)")
    p.add_argument("--delay", type=float, default=0.3,
                   help="seconds between the agent's moves (default 0.3)")
    p.add_argument("--deterministic", action="store_true", help="the agent's greedy actions")
    p.set_defaults(func=run)


def _make(world: str, tasks: str | None, **kwargs: Any) -> Any:
    """The Taskable env for ``world`` with text rendering."""
    import gymnasium as gym

    from ltlrl.envs import WORLDS as REGISTRY

    if tasks:
        kwargs["tasks"] = tasks
    return gym.make(REGISTRY[world].env_id, render_mode="ansi", **kwargs)


def _key_help(world: str, propositions: tuple[str, ...]) -> str:
    """The keys line shown before every move."""
    if world == "bootcamp":
        return (f"keys: one of {' '.join(propositions)} (or 0..{len(propositions) - 1}) "
                "to make it true, q to quit")
    return "keys: w=up a=left s=down d=right, q to quit"


def _parse_key(world: str, line: str, propositions: tuple[str, ...]) -> int | None:
    """The action for an input line, or None if it is not a valid key."""
    key = line.strip().lower() if world != "bootcamp" else line.strip()
    if world == "bootcamp":
        if key in propositions:
            return propositions.index(key)
        if key.isdigit() and int(key) < len(propositions):
            return int(key)
        return None
    return MOVE_KEYS.get(key)


def keyboard(world: str, env: Any, stdin: TextIO, say: Callable[..., None]) -> Actor:
    """An actor that reads one key per line from ``stdin`` (None on ``q`` or end of input)."""
    props = env.get_wrapper_attr("propositions")

    def choose(_obs: Any) -> Any:
        while True:
            say(_key_help(world, props))
            line = stdin.readline()
            if not line or line.strip().lower() in ("q", "quit"):
                return None
            action = _parse_key(world, line, props)
            if action is not None:
                return action
            say(f"unknown key {line.strip()!r}")
    return choose


def agent_actor(run: Any, delay: float = 0.0, deterministic: bool = False) -> Actor:
    """An actor that asks ``run``'s model for each move (its memory reset every episode)."""
    import numpy as np
    import torch

    from ..video import _batched

    model, memory = run.model, {"state": None, "start": True}

    def choose(obs: Any) -> Any:
        if memory["start"]:
            memory["state"] = model.initial_state(1)
        time.sleep(delay)
        with torch.no_grad():
            res = model.act(_batched(obs), memory["state"], np.array([memory["start"]]),
                            deterministic=deterministic)
        memory["state"], memory["start"] = res.state, False
        return model.clip_actions(res.actions)[0]

    def new_episode() -> None:
        memory["start"] = True
    choose.new_episode = new_episode  # type: ignore[attr-defined]
    return choose


def agent_env(run: Any, task: str | None) -> Any:
    """The run's own world with text rendering: its env options and task distribution, on its
    training map (LetterWorld), with the task observation its method sees."""
    from ..evaluation import map_options
    from ..training.factories import acting_env_options

    config = run.config
    kwargs = acting_env_options(config, {**config.env_kwargs, **map_options(run, "train"),
                                         "task_observation": config.spec.task_observation})
    return _make(config.env, None if task else config.env_tasks, **kwargs)


def play_episodes(env: Any, actor: Actor, stdout: TextIO, seed: int | None = None,
                  task: str | None = None, episodes: int = 1) -> float:
    """Run episodes of ``env`` with ``actor`` choosing the moves; return the total reward."""
    total = 0.0
    say = lambda *a: print(*a, file=stdout, flush=True)  # noqa: E731
    for episode in range(episodes):
        options = {"task": task} if task else None
        obs, info = env.reset(seed=None if seed is None else seed + episode, options=options)
        getattr(actor, "new_episode", lambda: None)()
        say(f"=== episode {episode + 1}: task {info['task']} ===")
        ended, reward_sum = False, 0.0
        while not ended:
            say(env.render())
            action = actor(obs)
            if action is None:
                say("bye")
                return total + reward_sum
            obs, reward, terminated, truncated, info = env.step(action)
            reward_sum += float(reward)
            events = ", ".join(sorted(info["events"])) or "nothing"
            say(f"events: {events}   task now: {info['progressed']}   reward: {reward:+g}")
            ended = terminated or truncated
        outcome = ("task satisfied" if info["satisfied"] else "task falsified" if info["falsified"]
                   else "time out")
        say(env.render())
        say(f"*** {outcome}: episode reward {reward_sum:+g} ***")
        total += reward_sum
    return total


def play(
    world: str,
    stdin: TextIO,
    stdout: TextIO,
    seed: int | None = None,
    task: str | None = None,
    tasks: str | None = None,
    episodes: int = 1,
) -> float:
    """Play episodes by hand (keys from ``stdin``); return the total reward."""
    env = _make(world, tasks)
    say = lambda *a: print(*a, file=stdout, flush=True)  # noqa: E731
    try:
        return play_episodes(env, keyboard(world, env, stdin, say), stdout, seed, task, episodes)
    finally:
        env.close()


def watch(run: Any, stdout: TextIO, seed: int | None = None, task: str | None = None,
          episodes: int = 1, delay: float = 0.0, deterministic: bool = False) -> float:
    """Let ``run``'s agent play episodes on its own world; return the total reward."""
    env = agent_env(run, task)
    try:
        return play_episodes(env, agent_actor(run, delay, deterministic), stdout,
                             run.config.seed if seed is None else seed, task, episodes)
    finally:
        env.close()


def run(args: argparse.Namespace) -> int:
    """Entry point of ``ltlrl play``."""
    if args.agent:
        from ..training.checkpoint import load_run

        loaded = load_run(args.agent)
        if args.world and args.world != loaded.config.env:
            raise UserError(f"--agent {args.agent} was trained on {loaded.config.env!r}, "
                            f"not {args.world!r}; leave out the world to use its own")
        watch(loaded, sys.stdout, seed=args.seed, task=args.task, episodes=args.episodes,
              delay=args.delay, deterministic=args.deterministic)
        return 0
    if not args.world:
        raise UserError("name a world to play (letterworld, bootcamp, doors), or give --agent RUN")
    play(args.world, sys.stdin, sys.stdout, seed=args.seed, task=args.task, tasks=args.tasks,
         episodes=args.episodes)
    return 0
