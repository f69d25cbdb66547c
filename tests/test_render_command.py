"""``ltlrl render``: each world's time limit, a default policy that works there, and --agent."""

import re

import pytest

from ltlrl.cli import main
from ltlrl.envs import WORLDS

SUMMARY = re.compile(r"wrote .*: (\d+) frames, (\d+) steps, task '(.*)' (\w+)")


def _render(capsys, *args: str) -> re.Match:
    assert main(["render", *args]) == 0
    found = SUMMARY.match(capsys.readouterr().out)
    assert found is not None
    return found


@pytest.mark.parametrize("name", ["letterworld", "doors", "bootcamp"])
def test_the_default_policy_works_and_the_worlds_time_limit_holds(tmp_path, capsys,
                                                                  name: str) -> None:
    task = {"letterworld": "F(a & F(b & F(c & F(d & F e))))", "doors": "F(blue & F red)",
            "bootcamp": "F(a & F(b & F(c & F(d & F e))))"}[name]
    found = _render(capsys, name, "--task", task, "--out", str(tmp_path / "x.gif"), "--seed", "4")
    assert 1 <= int(found.group(2)) <= WORLDS[name].timeout


def test_steps_stop_an_episode_before_the_time_limit(tmp_path, capsys) -> None:
    found = _render(capsys, "doors", "--task", "F(blue & F red)", "--steps", "3", "--out",
                    str(tmp_path / "x.png"))
    assert int(found.group(2)) <= 3


def test_a_trained_agent_acts_on_its_own_world(tmp_path, capsys) -> None:
    found = _render(capsys, "--agent", "shipped:letterworld-avoidance-gnn", "--task", "F a",
                    "--out", str(tmp_path / "agent.gif"))
    assert found.group(3) == "F a" and found.group(4) == "satisfied"


@pytest.mark.parametrize("args,says", [
    (["doors", "--agent", "shipped:letterworld-avoidance-gnn"], "trained on 'letterworld'"),
    (["--agent", "shipped:letterworld-avoidance-gnn", "--policy", "random"], "--policy is for"),
    (["letterworld", "--policy", "scripted"], "drives ZoneEnv only"),
    ([], "name a world to render"),
])
def test_contradictory_choices_are_refused(tmp_path, capsys, args, says) -> None:
    assert main(["render", *args, "--out", str(tmp_path / "x.gif")]) == 2
    assert says in capsys.readouterr().err
