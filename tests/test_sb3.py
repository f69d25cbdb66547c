"""Stable-Baselines3 interop with the real library: the adapters pass gymnasium's checker and
SB3's PPO learns an LTLBootcamp task family through the project's R-GCN."""

import re
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from ltlcore import parse
from ltlrl.envs import WORLDS, GraphTaskObservation, TokenTaskObservation
from ltlrl.envs.spaces import TaskVocabulary, formula_to_tokens, tokens_to_formula


@pytest.mark.parametrize("adapter", [TokenTaskObservation, GraphTaskObservation])
@pytest.mark.parametrize("name", sorted(WORLDS))
def test_the_task_adapters_pass_gymnasiums_env_checker(adapter, name: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "differs from the unwrapped env": it is a wrapper
        check_env(adapter(gym.make(WORLDS[name].env_id)), skip_render_check=True)


@pytest.mark.parametrize("text", ["a & b & c", "!a U (b & F(c | d))", "a R X[!] b", "true",
                                  "G(a -> F b)", "a <-> b ^ c"])
def test_tokens_decode_to_the_formula_they_encode(text: str) -> None:
    vocab = TaskVocabulary("abcd")
    formula = parse(text)
    assert tokens_to_formula(formula_to_tokens(formula, vocab, 32), vocab) is formula


def test_a_token_sequence_that_is_no_formula_is_refused() -> None:
    vocab = TaskVocabulary("ab")
    until = formula_to_tokens(parse("a U b"), vocab, 8)
    with pytest.raises(ValueError, match="ends inside a formula"):
        tokens_to_formula(until[:2], vocab)


def _bootcamp() -> gym.Env:
    return TokenTaskObservation(gym.make("ltlrl/LTLBootcamp-v0", tasks="zones-avoidance",
                                         propositions="abcd", timeout=20), max_len=32)


def _mean_return(act, make=_bootcamp, episodes: int = 100) -> float:
    env, total = make(), 0.0
    for episode in range(episodes):
        obs, _ = env.reset(seed=10_000 + episode)
        done = False
        while not done:
            obs, reward, term, trunc, _ = env.step(act(env, obs))
            total += float(reward)
            done = term or trunc
    return total / episodes


@pytest.mark.parametrize("encoder", ["gnn", "gru"])
def test_the_features_extractor_runs_the_projects_encoders(encoder: str) -> None:
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from ltlrl.agents.encoders import RGCNEncoder, SequenceEncoder
    from ltlrl.agents.sb3 import policy_kwargs
    env = _bootcamp()
    model = PPO("MultiInputPolicy", env, n_steps=32, batch_size=32, n_epochs=1,
                policy_kwargs=policy_kwargs(env, encoder=encoder), seed=0)
    module = model.policy.features_extractor.ltl_module
    assert isinstance(module, RGCNEncoder if encoder == "gnn" else SequenceEncoder)
    before = [p.detach().clone() for p in module.parameters()]
    model.learn(64)
    assert any(not np.allclose(b, p.detach()) for b, p in zip(before, module.parameters()))


def test_sb3_ppo_learns_a_bootcamp_task_family_beyond_a_random_policy() -> None:
    """The example of docs/models.md, run as written, then scored against random actions."""
    pytest.importorskip("stable_baselines3")
    doc = (Path(__file__).resolve().parent.parent / "docs" / "models.md").read_text()
    code = re.search(r"```python\n(.*?)```", doc.split("## Stable-Baselines3", 1)[1],
                     re.S).group(1)
    scope: dict = {}
    exec(compile(code, "docs/models.md", "exec"), scope)
    model, make = scope["model"], scope["bootcamp"]
    assert make().action_space.contains(int(scope["action"]))
    rng = np.random.default_rng(0)
    random = _mean_return(lambda env, obs: int(rng.integers(env.action_space.n)), make)
    trained = _mean_return(lambda env, obs: int(model.predict(obs, deterministic=True)[0]), make)
    assert trained > random + 0.5, (trained, random)
