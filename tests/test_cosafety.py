"""The one-time warning for tasks that progression may never reward (not co-safe)."""

from __future__ import annotations

import random
import warnings

import pytest

import ltlrl.envs  # noqa: F401  (registers the ids)
from ltlcore import parse
from ltlcore.tasks import FixedTasks, preset
from ltlrl.envs import LTLBootcamp, TaskableEnv, cosafety, events_labeller
from ltlrl.envs.vector import make_vec
from ltlrl.errors import TaskWarning


@pytest.fixture(autouse=True)
def _fresh_memory(monkeypatch):
    """Each test sees the first occurrence of its tasks."""
    monkeypatch.setattr(cosafety, "_WARNED", set())


def _taskable(tasks):
    return TaskableEnv(LTLBootcamp("abc"), events_labeller, tasks, max_steps=5)


def _task_warnings(record):
    return [w for w in record if issubclass(w.category, TaskWarning)]


def test_a_fixed_task_that_is_not_cosafe_warns_once_naming_it():
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        env = _taskable("G F a")
        for seed in range(3):
            env.reset(seed=seed)
        _taskable("G F a")
    found = _task_warnings(record)
    assert len(found) == 1
    text = str(found[0].message)
    assert "task GF a is not co-safe" in text and "recurrence" in text
    assert "may never earn the +1 reward" in text


@pytest.mark.parametrize("task", ["F a & F b", "a U b", "F(a & X F c)", "!a U (b & F c)"])
def test_cosafe_tasks_do_not_warn(task):
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        env = _taskable(task)
        env.reset(seed=0)
    assert not _task_warnings(record)


def test_a_safety_part_that_never_ends_warns():
    """``G !a & F b`` stays ``G !a`` after b: progression never reaches true."""
    with pytest.warns(TaskWarning, match="obligation"):
        _taskable("G !a & F b")


def test_a_syntactically_unsafe_task_that_simplifies_to_cosafe_does_not_warn():
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        _taskable("F a | G F (b & !b)")
    assert not _task_warnings(record)


class _Sampler:
    """A custom sampler: mostly co-safe tasks, sometimes one that is not."""

    propositions = ("a", "b", "c")

    def sample(self, rng: random.Random):
        return parse("G(a -> F b)") if rng.random() < 0.5 else parse("F c")


def test_a_custom_sampler_warns_once_per_unsafe_task_drawn():
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        env = _taskable(_Sampler())
        for seed in range(20):
            env.reset(seed=seed)
    found = _task_warnings(record)
    assert len(found) == 1 and "recurrence" in str(found[0].message)


def test_the_reset_task_option_is_checked():
    with pytest.warns(TaskWarning, match="F G a|FG a"):
        _taskable("F a").reset(seed=0, options={"task": "F G a"})


def test_batched_envs_warn_and_the_paper_samplers_never_do():
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        envs = make_vec("ltlrl/LetterWorld-v0", 4, seed=0, tasks="avoidance")
        envs.reset(seed=0)
        for _ in range(200):
            envs.step(envs.action_space.sample())
        envs.close()
    assert not _task_warnings(record)
    with pytest.warns(TaskWarning, match="GF a"):
        make_vec("ltlrl/LetterWorld-v0", 2, seed=0, tasks=FixedTasks(["G F a", "F b"]))


def test_preset_tasks_are_all_cosafe():
    rng = random.Random(0)
    for name in ("avoidance", "partially-ordered"):
        sampler = preset(name)
        assert all(cosafety.rewardable(sampler.sample(rng)) for _ in range(200))


def test_evaluate_formula_scores_an_infinite_task_by_its_automaton_without_warning(tmp_path,
                                                                                  capsys):
    import json

    from ltlrl.cli import main
    from ltlrl.training import make_config, train

    out = tmp_path / "run"
    train(make_config("letterworld", "avoidance", "gnn", frames=64, num_envs=4, out=str(out),
                      ppo_overrides={"steps_per_update": 64, "epochs": 1, "minibatch_size": 32},
                      progress_bar=False, tensorboard=False))
    capsys.readouterr()
    assert main(["evaluate", str(out), "--episodes", "2", "--formula", "G F a", "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""  # the automaton-tracked env rewards it: nothing to warn about
    assert "accepting_visits" in json.loads(captured.out)
