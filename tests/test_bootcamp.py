"""LTLBootcamp: action i makes proposition i true; no env observation; checker; render."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env


def test_spaces_and_events():
    env = gym.make("ltlrl/LTLBootcamp-v0")
    obs, info = env.reset(seed=0)
    assert set(obs) == {"task"} and env.action_space == gym.spaces.Discrete(12)
    for i, p in enumerate(env.propositions):
        env.reset(options={"task": f"F {p}"})
        _, r, term, _, info = env.step(i)
        assert info["events"] == frozenset({p}) and (r, term) == (1.0, True)


def test_check_env_and_render():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(gym.make("ltlrl/LTLBootcamp-v0"))
    env = gym.make("ltlrl/LTLBootcamp-v0", render_mode="rgb_array", propositions=("x", "y"),
                   tasks="F x")  # a formula as text
    env.reset(seed=0)
    env.step(1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3
    with pytest.raises(ValueError, match=r"outside the action space Discrete\(2\)"):
        env.unwrapped.step(5)


def test_play_by_hand_from_stdin(monkeypatch, capsys):
    import io

    from ltlrl.cli import main

    monkeypatch.setattr("sys.stdin", io.StringIO("x\na\n1\n"))
    assert main(["play", "bootcamp", "--seed", "1", "--task", "F(a & F b)"]) == 0
    out = capsys.readouterr().out
    assert "unknown key 'x'" in out and "keys: one of a b c" in out
    assert "task now: F b" in out.replace("(", "").replace(")", "")
    assert "task satisfied: episode reward +1" in out
    monkeypatch.setattr("sys.stdin", io.StringIO(""))
    assert main(["play", "bootcamp", "--task", "F zz"]) == 2
    assert "['zz']" in capsys.readouterr().err
