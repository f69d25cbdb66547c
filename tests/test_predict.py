"""``predict`` on observations exactly as gymnasium returns them, and ``ltlrl.load``."""

import re
import warnings

import gymnasium as gym
import numpy as np
import pytest

import ltlrl
from ltlcore import parse
from ltlrl.agents import build_model
from ltlrl.agents.predict import PolicyWarning
from ltlrl.envs import WORLDS, make_vec
from ltlrl.errors import UserError

BUILT_IN = ("letterworld", "bootcamp", "doors", "zones")
# (method's task observation, recurrent memory): the formula, myopic-vector and no-task inputs
VARIANTS = [("full", False), ("partial", False), ("drop", True)]


def _model(env: gym.Env, task_observation: str, recurrent: bool):
    encoder = {"full": "gnn", "partial": "myopic", "drop": "none"}[task_observation]
    return build_model(env.observation_space, env.action_space, env.propositions,
                       {"encoder": encoder, "recurrent": recurrent})


@pytest.mark.parametrize("name", BUILT_IN)
def test_every_registered_world_takes_predict_on_raw_reset_and_step_output(name: str) -> None:
    assert set(BUILT_IN) <= set(WORLDS)
    env = gym.make(WORLDS[name].env_id)
    model = _model(env, "full", False)
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        action, state = model.predict(obs)
        assert env.action_space.contains(action) and state is None
        obs, *_ = env.step(action)
    vec = make_vec(name, 3, seed=0)
    batch, _ = vec.reset(seed=0)
    for _ in range(3):
        actions, _ = model.predict(batch)
        assert len(actions) == 3 and all(env.action_space.contains(a) for a in actions)
        batch, *_ = vec.step(actions)
    vec.close()


@pytest.mark.parametrize("task_observation,recurrent", VARIANTS)
def test_one_observation_acts_as_its_row_in_a_batch(task_observation: str,
                                                    recurrent: bool) -> None:
    envs = [gym.make("ltlrl/LetterWorld-v0", task_observation=task_observation, map_seed=0)
            for _ in range(2)]
    model = _model(envs[0], task_observation, recurrent)
    singles = [env.reset(seed=s)[0] for s, env in enumerate(envs)]
    vec = make_vec("letterworld", 2, seed=0, native=False, task_observation=task_observation)
    batch, _ = vec.reset(seed=0)
    state = None
    for _ in range(4):
        assert all(np.array_equal(o["obs"], row) for o, row in zip(singles, batch["obs"]))
        actions, state = model.predict(batch, state, deterministic=True)
        one = [model.predict(o, deterministic=True)[0] for o in singles] if not recurrent \
            else list(actions)
        assert list(actions) == one
        assert (state is None) == (not recurrent)
        batch, *_ = vec.step(actions)
        singles = [env.step(int(a))[0] for env, a in zip(envs, actions)]
    vec.close()


def test_a_recurrent_state_from_one_observation_goes_back_in() -> None:
    env = gym.make("ltlrl/LetterWorld-v0", task_observation="drop")
    model = _model(env, "drop", True)
    obs, _ = env.reset(seed=0)
    action, state = model.predict(obs)
    assert state is not None and state.shape == (model.state_size,)
    _, carried = model.predict(obs, state, episode_start=[False])
    _, restarted = model.predict(obs, state, episode_start=[True])
    assert not np.allclose(carried, state)  # the memory moved on from the given state
    np.testing.assert_allclose(restarted, state)  # an episode start zeroes it: as from None


def test_a_task_may_be_given_as_text() -> None:
    env = gym.make("ltlrl/LetterWorld-v0")
    model = _model(env, "full", False)
    obs, _ = env.reset(seed=0)
    text, _ = model.predict({**obs, "task": "F a"}, deterministic=True)
    parsed, _ = model.predict({**obs, "task": parse("F a")}, deterministic=True)
    assert text == parsed


def test_observations_of_another_shape_are_refused_naming_both() -> None:
    env = gym.make("ltlrl/LetterWorld-v0")
    model = _model(env, "full", False)
    obs, _ = env.reset(seed=0)
    with pytest.raises(UserError, match=re.escape("has shape (3, 7, 13); the policy takes "
                                                  "(7, 7, 13)")):
        model.predict({**obs, "obs": obs["obs"][:3]})
    with pytest.raises(UserError, match=re.escape("lacks ['obs']")):
        model.predict({"task": obs["task"]})


def test_load_gives_an_agent_that_warns_once_off_its_training_map() -> None:
    agent = ltlrl.load("shipped:letterworld-avoidance-gnn")
    own = agent.make_env()
    obs, _ = own.reset(seed=5)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PolicyWarning)
        for _ in range(10):
            obs, _, term, trunc, _ = own.step(agent.predict(obs)[0])
            if term or trunc:
                obs, _ = own.reset()
    other = gym.make("ltlrl/LetterWorld-v0", map_seed=12345)
    obs, _ = other.reset(seed=0)
    with pytest.warns(PolicyWarning, match="trained on a single LetterWorld map"):
        agent.predict(obs)
    with warnings.catch_warnings():
        warnings.simplefilter("error", PolicyWarning)
        agent.predict(obs)  # once is enough


def test_the_package_lists_its_api() -> None:
    assert {"train", "evaluate", "load", "make_config", "register_world"} <= set(dir(ltlrl))
