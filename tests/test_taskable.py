"""The Taskable MDP wrapper: rewards, termination, infos, observation modes, bad input."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import ltlrl.envs  # noqa: F401  (registers the ids)
from ltlcore.formula import FALSE, TRUE, Always, And, Atom, Eventually, Not, Until
from ltlcore.tasks import FixedTasks
from ltlrl.envs import LTLBootcamp, TaskableEnv, events_labeller

a, b, c = Atom("a"), Atom("b"), Atom("c")


def bootcamp(task, mode="full", max_steps=10, props="abc"):
    return TaskableEnv(LTLBootcamp(tuple(props)), events_labeller, FixedTasks([task], tuple(props)),
                       task_observation=mode, max_steps=max_steps)


def test_satisfaction_gives_plus_one_and_terminates():
    env = bootcamp(Eventually(And(a, Eventually(b))))
    obs, info = env.reset(seed=0)
    assert info["events"] == frozenset() and info["task"] is info["progressed"] is obs["task"]
    obs, r, term, trunc, info = env.step(0)
    assert (r, term, trunc) == (0.0, False, False) and obs["task"] is Eventually(b)
    assert info["events"] == frozenset({"a"}) and "satisfied" not in info
    obs, r, term, trunc, info = env.step(1)
    assert (r, term, trunc) == (1.0, True, False) and obs["task"] is TRUE
    assert info["satisfied"] is True and info["falsified"] is False
    assert info["task"] is Eventually(And(a, Eventually(b)))


def test_observed_formula_is_simplified_from_reset_on_but_info_keeps_the_task():
    task = And(Eventually(b), Eventually(a), Eventually(Eventually(b)))
    for mode, expected in (("full", And(Eventually(a), Eventually(b))), ("none", task)):
        env = bootcamp(task, mode)
        obs, info = env.reset(seed=0)
        assert obs["task"] is expected and info["task"] is task
    vec = ltlrl.envs.make_vec("bootcamp", 2, seed=0, tasks=FixedTasks([task], tuple("abc")),
                              propositions=tuple("abc"))
    obs, info = vec.reset(seed=0)
    assert obs["task"] == (And(Eventually(a), Eventually(b)),) * 2


def test_falsification_gives_minus_one():
    env = bootcamp(Until(Not(c), a))
    env.reset(seed=0)
    _, r, term, _, info = env.step(2)
    assert (r, term) == (-1.0, True) and info["falsified"] and not info["satisfied"]
    assert info["progressed"] is FALSE


def test_timeout_truncates():
    env = bootcamp(Always(Not(c)), max_steps=3)
    env.reset(seed=0)
    for _ in range(3):
        _, r, term, trunc, info = env.step(0)
    assert (r, term, trunc) == (0.0, False, True)
    assert info["satisfied"] is False and info["falsified"] is False


def test_observation_modes():
    task = Eventually(And(a, Eventually(b)))
    none = bootcamp(task, "none")
    none.reset(seed=0)
    assert none.step(0)[0]["task"] is task  # never progressed
    drop = gym.make("ltlrl/Doors-v0", task_observation="drop")
    assert set(drop.reset(seed=0)[0]) == {"obs"} and "task" not in drop.observation_space.spaces
    partial = bootcamp(task, "partial")
    obs, _ = partial.reset(seed=0)
    assert isinstance(partial.observation_space["task"], spaces.Box)
    assert obs["task"].tolist() == [1.0, 0.0, 0.0]
    assert partial.step(0)[0]["task"].tolist() == [0.0, 1.0, 0.0]


def test_reset_task_option_formula_and_string():
    env = bootcamp(Eventually(a))
    _, info = env.reset(seed=0, options={"task": Eventually(c)})
    assert info["task"] is Eventually(c)
    _, info = env.reset(options={"task": "F(b & F c)"})
    assert info["task"] is Eventually(And(b, Eventually(c)))


def test_task_draws_are_seeded():
    env = gym.make("ltlrl/LTLBootcamp-v0")
    first = [env.reset(seed=s)[1]["task"] for s in range(5)]
    again = [env.reset(seed=s)[1]["task"] for s in range(5)]
    assert first == again and len(set(first)) > 1


def test_base_reward_is_added_and_custom_env_wrapping():
    class Coin(gym.Env):
        observation_space = spaces.Discrete(2)
        action_space = spaces.Discrete(2)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            self.side = 0
            return 0, {}

        def step(self, action):
            self.side = int(action)
            return self.side, 0.5, False, False, {"base": True}

    env = TaskableEnv(Coin(), lambda e, act: {"heads"} if e.unwrapped.side else set(),
                      FixedTasks([Eventually(Atom("heads"))]), propositions=("heads",))
    env.reset(seed=1)
    obs, r, term, _, info = env.step(0)
    assert (r, term, obs["obs"], info["base"]) == (0.5, False, 0, True)
    assert env.step(1)[1:3] == (1.5, True)


def test_bad_input_messages():
    env = bootcamp(Eventually(a))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action 7 is outside the action space Discrete\(3\)"):
        env.step(7)
    with pytest.raises(ValueError, match=r"\['z'\].*allowed: \['a', 'b', 'c'\]"):
        env.reset(options={"task": Eventually(Atom("z"))})
    with pytest.raises(ValueError, match=r"sampler uses propositions \['z'\]"):
        TaskableEnv(LTLBootcamp(("a",)), events_labeller, FixedTasks([Eventually(Atom("z"))]))
    with pytest.raises(ValueError, match=r"unknown reset options \['colour'\]"):
        env.reset(options={"colour": 1})
    with pytest.raises(ValueError, match=r"unknown task_observation 'myopic'.*'partial'"):
        bootcamp(Eventually(a), "myopic")
    bad = TaskableEnv(LTLBootcamp(("a", "b")), lambda e, act: {"q"}, FixedTasks([Eventually(a)]))
    bad.reset(seed=0)
    with pytest.raises(
        ValueError, match=r"labelling function returned unknown propositions \['q'\]"
    ):
        bad.step(0)
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['colour'\].*allowed"):
        gym.make("ltlrl/LetterWorld-v0", colour="red")
    with pytest.raises(gym.error.Error, match="NoSuchWorld"):
        gym.make("ltlrl/NoSuchWorld-v0")
    with pytest.raises(ValueError, match=r"unknown task preset 'nope'"):
        gym.make("ltlrl/LetterWorld-v0", tasks="nope")


def test_render_caption_shows_task():
    env = TaskableEnv(LTLBootcamp(("a", "b"), render_mode="ansi"), events_labeller,
                      FixedTasks([Eventually(a)]))
    env.reset(seed=0)
    assert "task: F a" in env.render().replace("(", "").replace(")", "")


def test_zone_env_is_registered_and_batches():
    import warnings

    from gymnasium.utils.env_checker import check_env

    env = gym.make("ltlrl/ZoneEnv-v0")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(env)
    venv = ltlrl.envs.make_vec("zones", 2, seed=0)
    obs, _ = venv.reset()
    assert len(obs["task"]) == 2 and obs["obs"].shape[0] == 2


def test_every_registered_env_passes_check_env():
    """gymnasium's checker, warnings as errors (except that gym.make returns the wrapper itself)."""
    import warnings

    from gymnasium.utils.env_checker import check_env

    modes = ("full", "none", "partial", "drop")
    for short, env_id in ltlrl.envs.ENV_IDS.items():
        for mode in modes[:3] if short == "bootcamp" else modes:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                warnings.filterwarnings("ignore", message=".*different from the unwrapped version")
                check_env(gym.make(env_id, task_observation=mode))
    for env_id in ltlrl.envs.BARE_IDS.values():
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(gym.make(env_id).unwrapped)


def test_bootcamp_without_task_has_nothing_to_observe():
    with pytest.raises(ValueError, match=r"no observation of its own.*'drop'.*allowed here"):
        gym.make("ltlrl/LTLBootcamp-v0", task_observation="drop")
    with pytest.raises(ValueError, match=r"no observation of its own.*'drop'"):
        ltlrl.envs.make_vec("bootcamp", 2, task_observation="drop")


def test_tasks_given_as_text_lists_presets_or_samplers():
    from ltlcore.tasks import Avoidance, PartiallyOrdered
    from ltlrl.envs.taskable import resolve_sampler

    props = tuple("abc")
    assert isinstance(resolve_sampler("avoidance", tuple("abcdefghijkl")), Avoidance)
    assert isinstance(resolve_sampler("Eventually_1_2_1_1", props), PartiallyOrdered)
    one = resolve_sampler("F (a & F b)", props)
    assert one.formulas == (Eventually(And(a, Eventually(b))),) and one.propositions == props
    two = resolve_sampler([Eventually(a), "G !c"], props)
    assert set(two.formulas) == {Eventually(a), Always(Not(c))}
    sampler = FixedTasks([Eventually(b)])
    assert resolve_sampler(sampler, props) is sampler
    with pytest.raises(ValueError, match=r"unknown task preset 'F \(a'.*does not parse"):
        resolve_sampler("F (a", props)
    with pytest.raises(ValueError, match=r"unknown task preset 'F z'.*\['z'\].*cannot produce"):
        resolve_sampler("F z", props)
    with pytest.raises(ValueError, match=r"tasks must be a preset name.*got \[\]"):
        resolve_sampler([], props)
    env = gym.make("ltlrl/LTLBootcamp-v0", tasks=["F a", "F b"])
    assert {env.reset(seed=s)[1]["task"] for s in range(20)} == {Eventually(a), Eventually(b)}


@pytest.mark.parametrize("short", ["letterworld", "doors", "bootcamp", "zones"])
def test_render_through_the_wrapper_gives_fixed_size_captioned_frames(short):
    from ltlrl.envs.taskable import task_caption

    extra = {"render_size": 64} if short == "zones" else {}
    env = gym.make(ltlrl.envs.ENV_IDS[short], render_mode="rgb_array", **extra)
    p = env.propositions[0]
    long_task = " & ".join(f"F({q} & F {p})" for q in env.propositions[1:] * 4)
    shapes = set()
    for task in (f"F {p}", long_task):
        env.reset(seed=0, options={"task": task})
        shapes.add(env.render().shape)
        env.step(env.action_space.sample())
        frame = env.render()
        shapes.add(frame.shape)
    assert len(shapes) == 1 and frame.dtype == np.uint8
    bare = env.unwrapped
    if short == "zones":  # ZoneEnv draws the caption itself
        assert bare.caption == task_caption(env.task, env.progressed)
    else:
        assert frame.shape[0] > bare.render().shape[0]  # the caption band


def test_environments_doc_example_runs():
    """The "wrap your own gymnasium env" example of docs/environments.md, executed as written."""
    import re
    from pathlib import Path

    doc = (Path(__file__).resolve().parent.parent / "docs" / "environments.md").read_text()
    section = doc.split("## Wrapping your own gymnasium env", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) < 20
    scope: dict = {}
    exec(compile(code, "docs/environments.md", "exec"), scope)
    env, obs, info = scope["env"], scope["obs"], scope["info"]
    assert isinstance(env, TaskableEnv) and set(obs) == {"obs", "task"} and obs["obs"].shape == (4,)
    assert info["task"] in scope["tasks"].formulas and env.propositions == ("left", "right")


def test_box_actions_are_checked_against_the_space_with_or_without_the_fast_path():
    """In-bounds float32 arrays of the Box's shape pass without Box.contains; anything else
    (out of bounds, NaN, another shape or dtype) gets the same clear error as before."""

    class Pad(gym.Env):
        observation_space = spaces.Box(0, 1, (1,), np.float32)
        action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

        def reset(self, *, seed=None, options=None):
            return np.zeros(1, np.float32), {}

        def step(self, action):
            return np.zeros(1, np.float32), 0.0, False, False, {}

    env = TaskableEnv(Pad(), lambda e, act: set(), FixedTasks([Eventually(Atom("p"))]),
                      propositions=("p",))
    env.reset(seed=0)
    env.step(np.array([1.0, -1.0], np.float32))
    for bad in (np.array([1.5, 0.0], np.float32), np.array([np.nan, 0.0], np.float32),
                np.zeros(3, np.float32), np.array([0.2, 0.3])):   # float64: Box.contains says no
        with pytest.raises(ValueError, match="outside the action space Box"):
            env.step(bad)


def no_events(env, action):
    return set()


def test_an_env_pickled_before_the_box_fast_path_still_steps():
    """Checkpoints pickle their envs: one written before ``_box_bounds`` existed resumes."""
    import pickle

    from ltlrl.envs.zones import ZoneEnv

    env = TaskableEnv(ZoneEnv(), no_events, FixedTasks([Eventually(Atom("p"))]),
                      propositions=("p",))
    bounds = env._box_bounds
    env.reset(seed=0)
    del env._box_bounds                  # as an env pickled before it existed
    old = pickle.loads(pickle.dumps(env))
    old.step(np.zeros(2, np.float32))
    assert old._box_bounds == bounds
