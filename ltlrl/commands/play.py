"""``ltlrl play WORLD``: play a Taskable world in the terminal by hand, or watch a trained agent.

``--agent RUN`` lets a run play its own world (``--agent shipped:letterworld-avoidance-gnn`` is
a policy that ships with the package). Keys are read as lines from standard input, so a session
can be scripted by piping input: ``w``/``a``/``s``/``d`` (or up/left/down/right) move in
LetterWorld and the door world; in LTLBootcamp type the proposition to make true (or its
index); in a world of ``ltlrl.register_world`` with discrete actions, type the action's number.
``e`` (``eps`` in LTLBootcamp over a letter ``e``) takes the task automaton's ε-jump where one
is open. ``q`` quits. Hand play runs in the
automaton-tracked env, so an infinite-horizon task (``--formula "G F a & G F b & G !c"``) shows
its accepting visits.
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
        help="play a world by hand in the terminal, or watch a trained agent play",
        description="Play a Taskable world in the terminal by hand (keys read as lines from "
                    "standard input), or watch a trained agent play it (--agent).",
    )
    p.add_argument("world", nargs="?",
                   help=f"which world to play: {', '.join(WORLDS)} or one of "
                        "ltlrl.register_world (default with --agent: the run's own world)")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the map and task draw (default: none, a fresh draw; with "
                        "--agent: the run's seed)")
    p.add_argument("--task", "--formula", dest="task", default=None,
                   help="the task, in ltlcore syntax, finite or infinite (default: drawn)")
    p.add_argument("--tasks", default=None, help="task preset to draw from (default: the world's)")
    p.add_argument("--episodes", type=int, default=1, help="episodes to play (default 1)")
    p.add_argument("--agent", metavar="RUN",
                   help="let a trained run play (a run directory or shipped:<name>; "
                        "default: you play)")
    p.add_argument("--delay", type=float, default=0.3,
                   help="seconds between the agent's moves (default 0.3)")
    p.add_argument("--deterministic", action="store_true", help="the agent's greedy actions")
    p.set_defaults(func=run)


def _make(world: str, tasks: str | None, **kwargs: Any) -> Any:
    """The Taskable env for ``world`` with text rendering (``automaton=True`` for the
    automaton-tracked one)."""
    import gymnasium as gym

    from ltlrl.envs import WORLDS as REGISTRY
    from ltlrl.envs.user import ensure_world

    ensure_world(world)
    if tasks:
        kwargs["tasks"] = tasks
    text = "ansi" if REGISTRY[world].module is None else None  # a user env may have no text
    return gym.make(REGISTRY[world].env_id, render_mode=text, **kwargs)


def _key_help(world: str, propositions: tuple[str, ...], jump: bool = False) -> str:
    """The keys line shown before every move (``jump``: an ε-jump is open)."""
    key = "eps" if "e" in propositions and world == "bootcamp" else "e"
    extra = f", {key} to take the automaton's ε-jump" if jump else ""
    if world not in WORLDS:
        return f"keys: an action's number{extra}, q to quit"
    if world == "bootcamp":
        return (f"keys: one of {' '.join(propositions)} (or 0..{len(propositions) - 1}) "
                f"to make it true{extra}, q to quit")
    return f"keys: w=up a=left s=down d=right{extra}, q to quit"


def _parse_key(world: str, line: str, propositions: tuple[str, ...],
               jump_action: int | None = None) -> int | None:
    """The action for an input line, or None if it is not a valid key (``e`` is the ε-jump,
    action ``jump_action``, in the automaton-tracked env)."""
    key = line.strip().lower() if world != "bootcamp" else line.strip()
    typed_letters = world == "bootcamp" or world not in WORLDS
    if jump_action is not None and (key == "eps" or (key == "e" and not (
            typed_letters and "e" in propositions))):
        return jump_action
    if world not in WORLDS:
        return int(key) if key.isdigit() else None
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
    world_actions = getattr(env.unwrapped.action_space, "n", None)
    jump = world_actions if world_actions is not None and env.action_space.n > world_actions \
        else None

    def choose(_obs: Any) -> Any:
        while True:
            run = getattr(env.unwrapped, "run", None) or _automaton_run(env)
            say(_key_help(world, props, jump is not None and bool(run and run.jump_targets())))
            line = stdin.readline()
            if not line or line.strip().lower() in ("q", "quit"):
                return None
            action = _parse_key(world, line, props, jump)
            if action is not None and env.action_space.contains(action):
                return action
            say(f"unknown key {line.strip()!r}")
    return choose


def _automaton_run(env: Any) -> Any:
    """The automaton-tracked env's current run (None for a co-safe task or another env)."""
    try:
        return env.get_wrapper_attr("run")
    except AttributeError:
        return None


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
    from ltlcore import parse
    from ltlcore.hierarchy import is_cosafe

    from ..evaluation import map_options
    from ..training.factories import acting_env_options

    config = run.config
    kwargs = acting_env_options(config, {**config.env_kwargs, **map_options(run, "train"),
                                         "task_observation": config.spec.task_observation})
    if task and not is_cosafe(parse(task)) and not kwargs.get("automaton"):
        kwargs["automaton"] = True  # an infinite task: scored by its automaton
    return _make(config.env, None if task else config.env_tasks, **kwargs)


def _picture(env: Any, obs: Any) -> str:
    """The env's text rendering, or its observation and task where it renders no text."""
    if env.render_mode == "ansi":
        return str(env.render())
    return f"observation: {obs.get('obs')}\ntask: {env.get_wrapper_attr('progressed')}"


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
            say(_picture(env, obs))
            action = actor(obs)
            if action is None:
                say("bye")
                return total + reward_sum
            obs, reward, terminated, truncated, info = env.step(action)
            reward_sum += float(reward)
            say(_step_line(info, float(reward)))
            ended = terminated or truncated
        outcome = ("task satisfied" if info["satisfied"] else "task falsified" if info["falsified"]
                   else "time out")
        if info.get("automaton_state") is not None:
            outcome += f" after {info['accepting_visits']} accepting visit(s)"
        say(_picture(env, obs))
        say(f"*** {outcome}: episode reward {reward_sum:+g} ***")
        total += reward_sum
    return total


def _step_line(info: dict, reward: float) -> str:
    """What a step did: its events (or the ε-jump), the progressed task, the reward and, for an
    infinite task, the automaton's state and accepting visits."""
    if info.get("epsilon"):
        head = "ε-jump taken"
    elif info.get("epsilon_illegal"):
        head = "no ε-jump is open here"
    else:
        head = f"events: {', '.join(sorted(info['events'])) or 'nothing'}"
    line = f"{head}   task now: {info['progressed']}   reward: {reward:+g}"
    if info.get("automaton_state") is not None:
        mark = "  (accepting)" if info["accepting"] else ""
        line += (f"\n  automaton: {info['automaton_label']}{mark}   accepting visits: "
                 f"{info['accepting_visits']}")
    return line


def play(
    world: str,
    stdin: TextIO,
    stdout: TextIO,
    seed: int | None = None,
    task: str | None = None,
    tasks: str | None = None,
    episodes: int = 1,
) -> float:
    """Play episodes by hand (keys from ``stdin``) in the automaton-tracked env, so that infinite
    tasks are scored too; return the total reward."""
    env = _make(world, tasks, automaton=True)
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
        raise UserError(f"name a world to play ({', '.join(WORLDS)}, or one of "
                        "ltlrl.register_world), or give --agent RUN")
    play(args.world, sys.stdin, sys.stdout, seed=args.seed, task=args.task, tasks=args.tasks,
         episodes=args.episodes)
    return 0
