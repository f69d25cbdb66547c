"""The actor-critic: env modules, heads, recurrent baselines, Myopic, save/load."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import torch

from ltlcore.formula import FALSE, TRUE, And, Atom, Eventually, Not, Until
from ltlrl.agents.encoders import ProgressVectorEncoder, RGCNEncoder, SequenceEncoder
from ltlrl.agents.env_modules import ConvEnvModule, MLPEnvModule, NoEnvModule
from ltlrl.agents.model import ActorCritic, ModelConfig, build_model, unique_rows
from ltlrl.agents.transfer import load_model, save_model
from ltlrl.envs.spaces import FormulaSpace

LETTERS = tuple("abcdefghijkl")
a, b, c, d = (Atom(x) for x in "abcd")
TASKS = (Until(Not(a), And(b, Until(Not(c), d))), Eventually(And(a, Eventually(b))), TRUE, FALSE,
         Eventually(c), Eventually(c))


def formula_space() -> gym.Space:
    """The task space of a Taskable env over the twelve letters."""
    return FormulaSpace(LETTERS)


def letter_spaces(task: str = "full") -> tuple[gym.spaces.Dict, gym.Space]:
    obs = {"obs": gym.spaces.Box(0, 1, (7, 7, 13), np.float32)}
    if task == "full":
        obs["task"] = formula_space()
    elif task == "partial":
        obs["task"] = gym.spaces.Box(-1, 1, (12,), np.float32)
    return gym.spaces.Dict(obs), gym.spaces.Discrete(4)


def letter_obs(n: int = len(TASKS), seed: int = 0, task: str = "full") -> dict:
    rng = np.random.default_rng(seed)
    out: dict = {"obs": (rng.random((n, 7, 7, 13)) < 0.2).astype(np.float32)}
    if task == "full":
        out["task"] = tuple(TASKS[i % len(TASKS)] for i in range(n))
    elif task == "partial":
        out["task"] = rng.integers(-1, 2, (n, 12)).astype(np.float32)
    return out


@pytest.mark.parametrize("encoder,cls", [("gnn", RGCNEncoder), ("gru", SequenceEncoder),
                                         ("lstm", SequenceEncoder)])
def test_letterworld_model_shapes(encoder: str, cls: type) -> None:
    model = build_model(*letter_spaces(), LETTERS, ModelConfig(encoder=encoder))
    assert isinstance(model.env_module, ConvEnvModule) and model.env_module.output_dim == 1024
    assert isinstance(model.ltl_module, cls) and model.heads_kind == "mlp"
    assert [m.out_features for m in model.actor if isinstance(m, torch.nn.Linear)] == [64, 64, 64]
    assert [m.out_features for m in model.critic if isinstance(m, torch.nn.Linear)] == [64, 64]
    assert any(isinstance(m, torch.nn.Tanh) for m in model.critic)
    print(f"\n{encoder}: {model.parameter_counts()}")
    obs = letter_obs()
    res = model.act(obs)
    n = len(TASKS)
    assert res.actions.shape == (n,) and res.actions.dtype == np.int64
    assert set(res.actions) <= set(range(4))
    assert res.log_probs.shape == res.values.shape == (n,) and res.state is None
    ev = model.evaluate_actions(obs, res.actions)
    assert ev.log_probs.requires_grad and ev.entropy.shape == (n,)
    assert np.allclose(ev.log_probs.detach().numpy(), res.log_probs, atol=1e-5)
    assert np.allclose(ev.values.detach().numpy(), res.values, atol=1e-5)
    ev.log_probs.sum().backward()
    assert any(p.grad is not None and p.grad.abs().sum() > 0
               for p in model.ltl_module.parameters())


def test_zone_model_is_gaussian_with_mlp_env_module() -> None:
    space = gym.spaces.Dict({"obs": gym.spaces.Box(-np.inf, np.inf, (40,), np.float32),
                             "task": formula_space()})
    actions = gym.spaces.Box(-1, 1, (2,), np.float32)
    model = build_model(space, actions, LETTERS)
    assert isinstance(model.env_module, MLPEnvModule) and model.env_module.output_dim == 64
    obs = {"obs": np.random.default_rng(0).normal(size=(4, 40)).astype(np.float32),
           "task": TASKS[:4]}
    res = model.act(obs)
    assert res.actions.shape == (4, 2) and res.log_probs.shape == (4,)
    clipped = model.clip_actions(res.actions * 100)
    assert clipped.min() >= -1 and clipped.max() <= 1
    det = model.act(obs, deterministic=True)
    assert np.allclose(det.actions, model.act(obs, deterministic=True).actions)
    ev = model.evaluate_actions(obs, res.actions)
    assert np.allclose(ev.log_probs.detach().numpy(), res.log_probs, atol=1e-4)


def zone_like_inputs() -> tuple[gym.Space, gym.Space, dict]:
    """A ZoneEnv-like observation space (a flat vector and a task), 2-d actions and a batch."""
    space = gym.spaces.Dict({"obs": gym.spaces.Box(-np.inf, np.inf, (40,), np.float32),
                             "task": formula_space()})
    obs = {"obs": np.random.default_rng(1).normal(size=(64, 40)).astype(np.float32),
           "task": (TASKS * 64)[:64]}
    return space, gym.spaces.Box(-1, 1, (2,), np.float32), obs


def test_zone_gaussian_heads_follow_the_authors_or_stay_plain() -> None:
    space, actions, obs = zone_like_inputs()
    for head in ("authors", "independent"):
        model = build_model(space, actions, LETTERS, ModelConfig(gaussian_head=head))
        with torch.no_grad():  # large head weights drive the squashing to its bounds
            model.mean_head.weight.mul_(50)
            model.std_head.weight.mul_(50)
        acts = torch.zeros(64, 2)
        ev = model.evaluate_actions(obs, acts)
        dist, _, _ = model(obs)
        mean, std = dist.base_dist.loc, dist.base_dist.scale
        per_dim = dist.base_dist.entropy()
        assert torch.allclose(ev.log_probs, dist.base_dist.log_prob(acts).sum(-1))
        if head == "authors":  # 2 tanh(Linear), softplus(tanh(Linear)) + 1e-3, mean entropy
            assert mean.abs().max() <= 2 and mean.abs().max() > 1.9
            low, high = (torch.nn.functional.softplus(torch.tensor(v)) + 1e-3 for v in (-1., 1.))
            assert std.min() >= low - 1e-6 and std.max() <= high + 1e-6
            assert torch.allclose(ev.entropy, per_dim.mean(-1))
        else:
            assert mean.abs().max() > 2 and std.max() > 2
            assert torch.allclose(ev.entropy, per_dim.sum(-1))
    with pytest.raises(ValueError, match="gaussian_head must be one of"):
        ModelConfig(gaussian_head="squished")


def test_the_logstd_head_has_one_learned_std_per_dimension_without_a_ceiling() -> None:
    space, actions, obs = zone_like_inputs()
    model = build_model(space, actions, LETTERS, ModelConfig(gaussian_head="logstd"))
    assert not hasattr(model, "std_head")
    dist, _, _ = model(obs)
    std = dist.base_dist.scale
    assert torch.allclose(std, torch.full_like(std, 0.6941), atol=1e-4)  # the authors' start
    with torch.no_grad():
        model.log_std.fill_(1.0)  # e: past the authors' ceiling of 1.314
    dist, _, _ = model(obs)
    assert torch.allclose(dist.base_dist.scale, torch.full_like(std, math.e))
    ev = model.evaluate_actions(obs, torch.zeros(64, 2))
    assert torch.allclose(ev.entropy, dist.base_dist.entropy().mean(-1))  # as the authors'
    ev.entropy.mean().backward()
    assert model.log_std.grad is not None and model.log_std.grad.abs().min() > 0


def test_the_squashed_head_acts_by_tanh_and_its_entropy_is_the_squashed_action_s() -> None:
    space, actions, obs = zone_like_inputs()
    torch.manual_seed(0)
    model = build_model(space, actions, LETTERS, ModelConfig(gaussian_head="squashed"))
    res = model.act(obs)
    env_actions = model.clip_actions(res.actions)
    assert env_actions.dtype == np.float32
    assert np.allclose(env_actions, np.tanh(res.actions), atol=1e-6)   # the Box is [-1, 1]
    dist, _, _ = model(obs)
    u = torch.as_tensor(res.actions)
    reference = torch.distributions.TransformedDistribution(
        dist.base_dist, [torch.distributions.TanhTransform()])
    torch.testing.assert_close(dist.log_prob(u), reference.log_prob(torch.tanh(u)).sum(-1),
                               rtol=1e-4, atol=1e-4)
    entropies = []
    for log_std in (-1.0, 0.0, 1.0, 3.0):         # a clipped Gaussian's would grow with it
        with torch.no_grad():
            model.log_std.fill_(log_std)
        torch.manual_seed(1)
        dist, _, _ = model(obs)
        with torch.no_grad():
            draws = torch.stack([dist.entropy() for _ in range(2000)]).mean(0)
            if log_std <= 0:   # wider, one draw varies too much for a tight comparison
                # E[-log p(tanh u)] per dimension, by Monte Carlo over the head's own density
                exact = -dist.log_prob(dist.base_dist.sample((20000,))).mean(0) / 2
                torch.testing.assert_close(draws, exact, rtol=0, atol=0.05)
        entropies.append(float(draws.mean()))
    assert entropies[1] > entropies[0] and entropies[1] > entropies[3]   # peaks at a finite std
    assert max(entropies) < math.log(2.0) + 0.01      # at most the uniform's on (-1, 1)
    ev = model.evaluate_actions(obs, u)
    ev.entropy.mean().backward()
    assert model.log_std.grad is not None and model.log_std.grad.abs().min() > 0


def test_bootcamp_model_has_linear_heads_and_no_env_module() -> None:
    space = gym.spaces.Dict({"task": formula_space()})
    model = build_model(space, gym.spaces.Discrete(12), LETTERS)
    assert isinstance(model.env_module, NoEnvModule) and model.heads_kind == "linear"
    assert model.logits.in_features == 32 and len(model.actor) == 0 and len(model.critic) == 0
    res = model.act({"task": TASKS})
    assert res.actions.shape == (len(TASKS),)
    empty = gym.spaces.Dict(
        {"obs": gym.spaces.Box(0, 1, (0,), np.float32), "task": formula_space()}
    )
    model = build_model(empty, gym.spaces.Discrete(12), LETTERS)
    assert isinstance(model.env_module, NoEnvModule) and model.heads_kind == "linear"
    assert model.act({"obs": np.zeros((2, 0), np.float32), "task": TASKS[:2]}).actions.shape == (2,)


def test_myopic_consumes_progress_vector() -> None:
    model = build_model(*letter_spaces("partial"), LETTERS, ModelConfig(encoder="myopic"))
    assert isinstance(model.ltl_module, ProgressVectorEncoder)
    obs = letter_obs(5, task="partial")
    res = model.act(obs)
    assert res.actions.shape == (5,)
    other = dict(obs, task=-obs["task"])
    d1, _, _ = model(obs)
    d2, _, _ = model(other)
    assert not torch.allclose(d1.logits, d2.logits)  # the vector is actually used
    with pytest.raises(ValueError, match="task_observation='partial'"):
        build_model(*letter_spaces("full"), LETTERS, ModelConfig(encoder="myopic"))
    with pytest.raises(ValueError, match="use encoder='myopic'"):
        build_model(*letter_spaces("partial"), LETTERS, ModelConfig(encoder="gnn"))


@pytest.mark.parametrize("memory", ["lstm", "gru"])
def test_no_ltl_recurrent_state_and_reset(memory: str) -> None:
    cfg = ModelConfig(encoder="none", recurrent=True, memory=memory)
    model = build_model(*letter_spaces("drop"), LETTERS, cfg)
    assert model.ltl_module is None and model.recurrent
    n = 3
    state = model.initial_state(n)
    assert state.shape == (n, model.state_size) and not state.any()
    obs = letter_obs(n, task="drop")
    res = model.act(obs, state, np.ones(n, dtype=bool))
    assert res.state.shape == state.shape and res.state.abs().sum() > 0
    busy = model.act(obs, res.state, np.zeros(n, dtype=bool))
    reset = model.act(obs, res.state, np.array([True, False, True]), deterministic=True)
    fresh = model.act(obs, state, np.zeros(n, dtype=bool), deterministic=True)
    assert torch.allclose(reset.state[[0, 2]], fresh.state[[0, 2]])
    assert torch.allclose(reset.state[1], busy.state[1])
    assert not torch.allclose(reset.state[1], fresh.state[1])
    # the memory is differentiable through steps (the trainer's truncated BPTT)
    st = model.initial_state(n)
    for _ in range(3):
        dist, value, st = model(obs, st, np.zeros(n, dtype=bool))
    value.sum().backward()
    assert all(p.grad is not None for p in model.memory.parameters())


def test_gru_baseline_is_recurrent_over_original_formula() -> None:
    cfg = ModelConfig(encoder="gru", recurrent=True)
    model = build_model(*letter_spaces(), LETTERS, cfg)
    obs = letter_obs()
    ev = model.evaluate_actions(obs, np.zeros(len(TASKS), dtype=np.int64),
                                model.initial_state(len(TASKS)), np.ones(len(TASKS)))
    width = model.env_module.output_dim  # the authors' LSTMCell was as wide as its input
    assert cfg.memory_size is None and model.memory_width == width
    assert ev.state.shape == (len(TASKS), 2 * width)
    with pytest.raises(ValueError, match=rf"state must have shape \(6, {2 * width}\)"):
        model.act(obs, torch.zeros(6, 3))
    narrow = build_model(*letter_spaces(), LETTERS, ModelConfig(encoder="gru", recurrent=True,
                                                                 memory_size=128))
    assert narrow.state_size == 256


def test_random_proposition_encoding_shared_with_observation() -> None:
    cfg = ModelConfig(proposition_encoding="random", random_dim=3)
    model = build_model(*letter_spaces(), LETTERS, cfg)
    assert model.env_module.net[0].in_channels == 3 + 1  # d projected letter dims + agent
    assert model.ltl_module.vocab.feature_dim == 16 + 3
    # unseen letters: a model over other propositions takes the same weights
    unseen = tuple("mnopqrstuvwx")
    model2 = build_model(*letter_spaces(), unseen, cfg)
    model2.load_state_dict(model.state_dict())
    obs = letter_obs(2)
    obs["task"] = (Eventually(Atom("m")), Until(Not(Atom("n")), Atom("o")))
    assert model2.act(obs).actions.shape == (2,)
    doors = gym.spaces.Dict({"obs": gym.spaces.Box(0, 1, (5, 5, 4), np.float32),
                             "task": formula_space()})
    with pytest.raises(ValueError, match="12 proposition channels \\+ 1 agent channel, got 4"):
        build_model(doors, gym.spaces.Discrete(4), LETTERS, cfg)


def test_rollout_uses_cache_and_training_does_not() -> None:
    model = build_model(*letter_spaces(), LETTERS)
    obs = letter_obs()
    model.act(obs)
    assert len(model.ltl_module._cache) == len(set(TASKS))
    model.clear_cache()
    assert not model.ltl_module._cache
    model.evaluate_actions(obs, np.zeros(len(TASKS), dtype=np.int64))
    assert not model.ltl_module._cache


@pytest.mark.parametrize("padding", ["rollout", "minibatch"])
def test_padded_last_updates_pad_minibatches_to_the_rollout_s_longest_formula(padding) -> None:
    torch.manual_seed(0)
    model = build_model(*letter_spaces(), LETTERS,
                        ModelConfig(encoder="gru", rnn_padding=padding))
    enc = model.ltl_module
    long_task = Until(Not(a), And(b, Until(Not(c), And(d, Until(Not(a), b)))))
    rollout = {"task": (*TASKS, long_task)}
    minibatch = letter_obs(n=4)                     # the rollout's short formulas only
    longest = len(enc.token_ids(long_task))
    shortest_pad = max(len(enc.token_ids(f)) for f in minibatch["task"])
    assert longest > shortest_pad
    model.start_update(rollout)
    got = model.ltl_module(list(minibatch["task"]))
    ids = [enc.token_ids(f) for f in minibatch["task"]]
    want = enc._encode_padded(ids, longest if padding == "rollout" else shortest_pad)
    assert torch.equal(got, want)
    model.clear_cache()                             # acting pads to the step's own formulas
    assert enc.pad_floor == 0
    with torch.no_grad():
        torch.testing.assert_close(enc.embed_formulas(list(minibatch["task"])),
                                   enc._encode_padded(ids, shortest_pad), rtol=0, atol=1e-6)


def test_unique_rows_groups_equal_rows_only() -> None:
    x = torch.tensor([[1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    first, inverse = unique_rows(x)
    assert len(first) == 2 and torch.equal(x[first][inverse], x)
    assert unique_rows(torch.eye(5)) is None  # no repeats: nothing to group
    assert unique_rows(torch.full((4, 2), float("nan"))) is None  # NaN rows never compare equal


@pytest.mark.parametrize("encoder,task", [("gnn", "full"), ("myopic", "partial"),
                                          ("none", "none")])
def test_repeated_observations_give_the_same_outputs_and_gradients(monkeypatch, encoder: str,
                                                                   task: str) -> None:
    """Grouping repeated images (env module and the heads' first layers once per distinct
    image) changes only the order of float sums: outputs and every gradient agree, with a
    formula, a progress vector or no task beside the image."""
    torch.manual_seed(0)
    model = build_model(*letter_spaces(task), LETTERS, ModelConfig(encoder=encoder))
    obs = letter_obs(n=48, task=task)
    obs["obs"] = obs["obs"][np.arange(48) % 5]  # 5 distinct images, as on a fixed map
    actions = np.arange(48) % 4
    calls: list[int] = []
    model.env_module.register_forward_hook(lambda m, inp, out: calls.append(len(inp[0])))

    def loss_and_grads():
        model.zero_grad()
        res = model.evaluate_actions(obs, actions)
        (res.log_probs.sum() + res.values.sum()).backward()
        return res, [p.grad.clone() for p in model.parameters()]

    grouped, grads = loss_and_grads()
    import ltlrl.agents.model as model_module
    monkeypatch.setattr(model_module, "unique_rows", lambda x: None)
    plain, plain_grads = loss_and_grads()
    assert calls == [5, 48]
    torch.testing.assert_close(grouped.log_probs, plain.log_probs, rtol=0, atol=1e-6)
    torch.testing.assert_close(grouped.values, plain.values, rtol=0, atol=1e-6)
    assert len(grads) == len(plain_grads)
    for g, h in zip(grads, plain_grads):
        torch.testing.assert_close(g, h, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("memory", ["lstm", "gru"])
def test_memory_cells_over_repeated_observations_match_torch_s_cells(monkeypatch,
                                                                   memory: str) -> None:
    """The memory's input part once per distinct image equals ``nn.LSTMCell``/``nn.GRUCell``
    over every row: states, outputs and every gradient, over three BPTT steps."""
    torch.manual_seed(0)
    cfg = ModelConfig(encoder="gru", recurrent=True, memory=memory, memory_size=24)
    model = build_model(*letter_spaces(), LETTERS, cfg)
    obs = letter_obs(n=48)
    obs["obs"] = obs["obs"][np.arange(48) % 5]
    actions = np.arange(48) % 4
    starts = np.arange(48) % 7 == 0

    def unroll():
        model.zero_grad()
        state, loss, outs = model.initial_state(48), 0.0, []
        for step in range(3):
            res = model.evaluate_actions(obs, actions, state, starts if step else None)
            state = res.state
            loss = loss + res.log_probs.sum() + res.values.sum()
            outs.append(res.state)
        loss.backward()
        return outs, [p.grad.clone() for p in model.parameters() if p.grad is not None]

    grouped, grads = unroll()
    import ltlrl.agents.model as model_module
    monkeypatch.setattr(model_module, "unique_rows", lambda x: None)
    plain, plain_grads = unroll()
    for a, b in zip(grouped, plain):
        torch.testing.assert_close(a, b, rtol=0, atol=1e-6)
    assert len(grads) == len(plain_grads) and model.memory.weight_ih.grad is not None
    for g, h in zip(grads, plain_grads):
        torch.testing.assert_close(g, h, rtol=1e-5, atol=1e-5)


def test_rollouts_remember_env_features_while_the_weights_stay_the_same() -> None:
    torch.manual_seed(0)
    model = build_model(*letter_spaces(), LETTERS)
    obs = letter_obs(n=16)
    obs["obs"] = obs["obs"][np.arange(16) % 3]
    calls: list[int] = []
    model.env_module.register_forward_hook(lambda m, inp, out: calls.append(len(inp[0])))
    x = torch.as_tensor(obs["obs"])
    with torch.no_grad():
        direct = model.env_module(x)
        calls.clear()
        first = model._env_features(x)
        again = model._env_features(x[[2, 0]])
    assert calls == [3]                      # 3 distinct images computed once, then looked up
    torch.testing.assert_close(first, direct, rtol=0, atol=1e-6)
    assert torch.equal(again, first[[2, 0]])
    optimizer = torch.optim.SGD(model.parameters(), lr=0.1)
    model.zero_grad()
    model.evaluate_actions(obs, np.zeros(16, dtype=np.int64)).log_probs.sum().backward()
    optimizer.step()                         # new weights: nothing stale is returned
    calls.clear()
    with torch.no_grad():
        after = model._env_features(x)
        torch.testing.assert_close(after, model.env_module(x), rtol=0, atol=1e-6)
    assert calls[0] == 3 and not torch.allclose(after, first)
    other = build_model(*letter_spaces(), LETTERS)
    model.load_state_dict(other.state_dict())
    with torch.no_grad():
        torch.testing.assert_close(model._env_features(x), other.env_module(x), rtol=0,
                                   atol=1e-6)


def test_a_cache_that_never_hits_is_given_up_and_one_that_hits_is_kept() -> None:
    """Continuous observations (ZoneEnv) never repeat: after ENV_CACHE_PROBE lookups without a
    hit, features are computed directly (the same values), and nothing more is stored."""
    from ltlrl.agents.model import ENV_CACHE_PROBE
    torch.manual_seed(0)
    model = build_model(*letter_spaces(), LETTERS)
    shape = letter_obs(n=16)["obs"].shape
    rng = np.random.default_rng(0)
    with torch.no_grad():
        for _ in range(ENV_CACHE_PROBE // 16):
            x = torch.as_tensor(rng.random(shape, dtype=np.float32))
            model._env_features(x)
        stored = len(model._env_cache)
        assert stored == ENV_CACHE_PROBE
        x = torch.as_tensor(rng.random(shape, dtype=np.float32))
        assert torch.equal(model._env_features(x), model.env_module(x))
        assert len(model._env_cache) == stored          # given up: nothing more stored
    repeating = build_model(*letter_spaces(), LETTERS)
    same = torch.as_tensor(letter_obs(n=16)["obs"])
    with torch.no_grad():
        for _ in range(ENV_CACHE_PROBE // 16 + 1):
            repeating._env_features(same)
    assert repeating._env_cache.hits > 0 and len(repeating._env_cache) <= 16    # still remembering


def test_save_load_gives_identical_actions(tmp_path) -> None:
    for cfg in (ModelConfig(), ModelConfig(encoder="lstm", recurrent=True, memory="gru")):
        torch.manual_seed(0)
        model = build_model(*letter_spaces(), LETTERS, cfg)
        path = save_model(model, tmp_path / "m.pt")
        loaded = load_model(path, *letter_spaces())
        obs, n = letter_obs(), len(TASKS)
        s0, s1 = model.initial_state(n), loaded.initial_state(n)
        torch.manual_seed(5)
        r0 = model.act(obs, s0)
        torch.manual_seed(5)
        r1 = loaded.act(obs, s1)
        assert np.array_equal(r0.actions, r1.actions)
        assert np.allclose(r0.log_probs, r1.log_probs) and np.allclose(r0.values, r1.values)
        d0, d1 = model(obs, s0)[0], loaded(obs, s1)[0]
        assert torch.allclose(d0.logits, d1.logits)
    assert [p.name for p in tmp_path.iterdir()] == ["m.pt"]  # no temp files left behind


def test_bad_configuration_is_explained() -> None:
    with pytest.raises(ValueError, match=r"encoder must be one of .*'gnn'.* got 'transformer'"):
        ModelConfig(encoder="transformer")
    with pytest.raises(ValueError, match="gnn_steps must be a positive int"):
        ModelConfig(gnn_steps=0)
    with pytest.raises(ValueError, match="needs a 'task' entry"):
        build_model(*letter_spaces("drop"), LETTERS, ModelConfig(encoder="gnn"))
    with pytest.raises(ValueError, match="no env observation"):
        build_model(gym.spaces.Dict({"task": formula_space()}), gym.spaces.Discrete(2), LETTERS,
                    ModelConfig(recurrent=True))
    with pytest.raises(ValueError, match="Discrete or a 1-d Box"):
        build_model(*letter_spaces()[:1], gym.spaces.MultiBinary(3), LETTERS)
    with pytest.raises(ValueError, match="gymnasium Dict"):
        ActorCritic(gym.spaces.Box(0, 1, (3,)), gym.spaces.Discrete(2), LETTERS)
    with pytest.raises(ValueError, match="unknown ModelConfig fields"):
        ModelConfig.from_dict({"encoder": "gnn", "layers": 3})


@pytest.mark.parametrize("encoder", ["gnn", "gru", "myopic"])
def test_every_linear_layer_gets_unit_norm_rows_and_zero_bias(encoder: str) -> None:
    torch.manual_seed(0)
    task = "partial" if encoder == "myopic" else "full"
    model = build_model(*letter_spaces(task), LETTERS, ModelConfig(encoder=encoder))
    linears = [m for m in model.modules() if isinstance(m, torch.nn.Linear)]
    # actor (3 + logits), critic (2 + value head), and the LTL module's own layers
    assert len(linears) == 7 + {"gnn": 2, "gru": 1, "myopic": 2}[encoder]
    for layer in linears:
        assert torch.allclose(layer.weight.norm(dim=1), torch.ones(layer.out_features), atol=1e-6)
        assert layer.bias is None or torch.equal(layer.bias, torch.zeros_like(layer.bias))
    conv = model.env_module.net[0]
    assert not torch.allclose(conv.weight.flatten(1).norm(dim=1), torch.ones(conv.out_channels))
    plain = build_model(*letter_spaces(task), LETTERS, ModelConfig(encoder=encoder, init="torch"))
    assert not torch.allclose(plain.logits.weight.norm(dim=1), torch.ones(4))


def test_myopic_encoder_is_a_tanh_mlp_over_the_progress_vector() -> None:
    enc = ProgressVectorEncoder(12)
    vec = torch.tensor([[1.0] + [0.0] * 10 + [-1.0]])
    first, second = enc.net[0], enc.net[2]
    expected = torch.tanh(second(torch.tanh(first(vec))))
    assert enc.output_dim == 32 and torch.allclose(enc(vec), expected)
    assert torch.equal(ProgressVectorEncoder(12, hidden=())(vec), vec)


def test_the_automaton_graph_encodes_the_ldba_label_beside_the_task() -> None:
    from ltlrl.errors import UserError
    space = gym.spaces.Dict({"obs": gym.spaces.Box(0, 1, (7, 7, 13), np.float32),
                             "task": formula_space(), "automaton": formula_space()})
    plain = build_model(space, gym.spaces.Discrete(5), LETTERS, ModelConfig())
    model = build_model(space, gym.spaces.Discrete(5), LETTERS,
                        ModelConfig(automaton_graph=True))
    assert model.actor[0].in_features == plain.actor[0].in_features + model.ltl_module.output_dim
    obs = {"obs": np.zeros((2, 7, 7, 13), np.float32), "task": (TASKS[1], TASKS[1]),
           "automaton": (TASKS[1], TASKS[0])}
    with torch.no_grad():
        dist, value, _ = model(obs)
    assert not torch.allclose(dist.logits[0], dist.logits[1])  # the same task, other states
    without = gym.spaces.Dict({"obs": space["obs"], "task": formula_space()})
    with pytest.raises(UserError, match="observe_state"):
        build_model(without, gym.spaces.Discrete(5), LETTERS, ModelConfig(automaton_graph=True))
