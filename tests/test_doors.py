"""The locking-door world: doors lock on entry; an optimal policy always wins, a myopic one half."""

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import ltlrl.envs  # noqa: F401

UP, RIGHT, DOWN, LEFT = range(4)


def walk(env, moves):
    out = None
    for m in moves:
        out = env.step(m)
        if out[2] or out[3]:
            break
    return out


def room_plan(side):
    """From the start: up into the corridor, through the door on ``side``, blue, then the colour."""
    step = LEFT if side == "left" else RIGHT
    return [UP, step, step, UP, step, step, DOWN, DOWN]


def test_optimal_policy_solves_both_tasks():
    env = gym.make("ltlrl/Doors-v0")
    wins = 0
    for seed in range(20):
        _, info = env.reset(seed=seed)
        target = sorted(info["task"].atoms - {"blue"})[0]
        world = env.unwrapped
        side = "left" if world.colours[world.slots[0]] == target else "right"
        *_, term, trunc, info = walk(env, room_plan(side))
        wins += info["satisfied"]
    assert wins == 20


def test_myopic_policy_wins_about_half():
    env = gym.make("ltlrl/Doors-v0")
    wins = sum(
        walk(env, room_plan("left"))[4].get("satisfied", False)
        for s in range(200)
        if env.reset(seed=s)
    )
    assert 60 < wins < 140


def test_door_locks_behind_the_agent():
    env = gym.make("ltlrl/Doors-v0", render_mode="ansi")
    env.reset(seed=0)
    walk(env, [UP, LEFT, LEFT])  # through the door into the left room
    world = env.unwrapped
    assert world.locked == {world.doors[0]}
    pos = world.pos
    env.step(RIGHT)
    assert world.pos == pos  # the locked door is a wall now
    assert "L" in env.render()


def test_check_env_and_render():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(gym.make("ltlrl/Doors-v0"))
    env = gym.make("ltlrl/Doors-v0", render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    assert obs["obs"].shape == (5, 11, 7)
    assert env.render().dtype == np.uint8


def test_play_doors_and_letterworld_from_stdin(monkeypatch, capsys):
    import io

    from ltlrl.cli import main

    monkeypatch.setattr("sys.stdin", io.StringIO("w\na\na\nw\na\na\ns\ns\n"))
    main(["play", "doors", "--seed", "0", "--task", "F(blue & F green)"])
    out = capsys.readouterr().out
    assert "keys: w=up a=left s=down d=right" in out and "events: blue" in out
    assert "episode reward" in out or "bye" in out
    monkeypatch.setattr("sys.stdin", io.StringIO("d\nq\n"))
    main(["play", "letterworld", "--seed", "0"])
    out = capsys.readouterr().out
    assert "[.]" in out and "task now:" in out and out.rstrip().endswith("bye")
