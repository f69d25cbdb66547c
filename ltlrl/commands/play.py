"""``ltlrl play letterworld|bootcamp|doors``: play a Taskable env by hand in the terminal.

Keys are read as lines from standard input (so a session can be scripted or tested by piping
input): ``w``/``a``/``s``/``d`` (or up/left/down/right) move in the grid worlds; in LTLBootcamp
type the proposition to make true (or its index). ``q`` quits.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, TextIO

PLAYABLE = ("letterworld", "bootcamp", "doors")  # the worlds with discrete moves
MOVE_KEYS = {"w": 0, "up": 0, "d": 1, "right": 1, "s": 2, "down": 2, "a": 3, "left": 3}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``play`` sub-command."""
    p = subparsers.add_parser(
        "play",
        help="play a Taskable env by hand (keys read from stdin lines)",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("world", choices=PLAYABLE, help="which world to play")
    p.add_argument("--seed", type=int, default=None, help="seed of the map and task draw")
    p.add_argument("--task", default=None, help="the task, in ltlcore syntax (default: drawn)")
    p.add_argument("--tasks", default=None, help="task preset to draw from (default: the world's)")
    p.add_argument("--episodes", type=int, default=1, help="episodes to play (default 1)")
    p.set_defaults(func=run)


def _make(world: str, tasks: str | None) -> Any:
    """The Taskable env for ``world`` with text rendering."""
    import gymnasium as gym

    from ltlrl.envs import WORLDS

    kwargs: dict[str, Any] = {"render_mode": "ansi"}
    if tasks:
        kwargs["tasks"] = tasks
    return gym.make(WORLDS[world].env_id, **kwargs)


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


def play(
    world: str,
    stdin: TextIO,
    stdout: TextIO,
    seed: int | None = None,
    task: str | None = None,
    tasks: str | None = None,
    episodes: int = 1,
) -> float:
    """Run interactive episodes; return the total reward."""
    env = _make(world, tasks)
    props = env.propositions
    total = 0.0
    say = lambda *a: print(*a, file=stdout, flush=True)  # noqa: E731
    for episode in range(episodes):
        options = {"task": task} if task else None
        _, info = env.reset(seed=None if seed is None else seed + episode, options=options)
        say(f"=== episode {episode + 1}: task {info['task']} ===")
        ended, reward_sum = False, 0.0
        while not ended:
            say(env.render())
            say(_key_help(world, props))
            line = stdin.readline()
            if not line or line.strip().lower() in ("q", "quit"):
                say("bye")
                env.close()
                return total + reward_sum
            action = _parse_key(world, line, props)
            if action is None:
                say(f"unknown key {line.strip()!r}")
                continue
            _, reward, terminated, truncated, info = env.step(action)
            reward_sum += float(reward)
            events = ", ".join(sorted(info["events"])) or "nothing"
            say(f"events: {events}   task now: {info['progressed']}   reward: {reward:+g}")
            ended = terminated or truncated
        outcome = ("task satisfied" if info["satisfied"] else "task falsified" if info["falsified"]
                   else "time out")
        say(env.render())
        say(f"*** {outcome}: episode reward {reward_sum:+g} ***")
        total += reward_sum
    env.close()
    return total


def run(args: argparse.Namespace) -> int:
    """Entry point of ``ltlrl play``."""
    play(args.world, sys.stdin, sys.stdout, seed=args.seed, task=args.task, tasks=args.tasks,
         episodes=args.episodes)
    return 0
