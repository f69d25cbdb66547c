"""PPO pieces against hand-computed values: GAE (termination, truncation), losses, update."""

import math

import numpy as np
import pytest
import torch

from ltlrl.agents.ppo import (
    Minibatch,
    Rollout,
    clipped_surrogate,
    compute_gae,
    ppo_loss,
    ppo_update,
    sequence_starts,
    value_loss,
)
from ltlrl.training.config import PPOConfig

V = np.array([[0.5], [0.6], [0.7]])
NO = np.zeros((3, 1), bool)


def col(*xs):
    return np.array(xs, dtype=float)[:, None]


def test_gae_termination_at_end():
    term = NO.copy(); term[2] = True
    adv, ret = compute_gae(col(0, 0, 1), V, term, NO, np.array([0.9]), None, 0.9, 0.8)
    np.testing.assert_allclose(adv[:, 0], [0.21712, 0.246, 0.3], atol=1e-6)
    np.testing.assert_allclose(ret, adv + V, atol=1e-6)


def test_gae_truncation_bootstraps_final_value():
    trunc = NO.copy(); trunc[2] = True
    final = np.zeros((3, 1)); final[2] = 0.4
    adv, _ = compute_gae(col(0, 0, 1), V, NO, trunc, np.array([0.9]), final, 0.9, 0.8)
    np.testing.assert_allclose(adv[:, 0], [0.403744, 0.5052, 0.66], atol=1e-6)


def test_gae_truncation_as_terminal_option():
    trunc = NO.copy(); trunc[2] = True
    final = np.full((3, 1), 0.4)
    adv, _ = compute_gae(col(0, 0, 1), V, NO, trunc, np.array([0.9]), final, 0.9, 0.8,
                         truncation_bootstrap=False)
    np.testing.assert_allclose(adv[:, 0], [0.21712, 0.246, 0.3], atol=1e-6)


def test_gae_episode_end_mid_rollout_cuts_chain_and_bootstraps_last():
    term = NO.copy(); term[0] = True
    adv, _ = compute_gae(col(-1, 0, 0), V, term, NO, np.array([0.9]), None, 0.9, 0.8)
    np.testing.assert_allclose(adv[:, 0], [-1.5, 0.1092, 0.11], atol=1e-6)


def test_gae_requires_final_values_for_truncation():
    trunc = NO.copy(); trunc[1] = True
    with pytest.raises(ValueError, match="final_values"):
        compute_gae(col(0, 0, 0), V, NO, trunc, np.array([0.0]), None, 0.9, 0.8)


def test_gae_envs_independent():
    rewards = np.array([[1.0, 0.0], [0.0, 1.0]]); values = np.zeros((2, 2))
    term = np.array([[True, False], [False, True]])
    adv, _ = compute_gae(rewards, values, term, np.zeros((2, 2), bool), np.array([5.0, 5.0]),
                         None, 0.5, 1.0)
    np.testing.assert_allclose(adv, [[1.0, 0.5], [2.5, 1.0]])


def test_clipped_surrogate_hand_values():
    new = torch.log(torch.tensor([0.5, 0.5, 0.125]))
    old = torch.log(torch.tensor([0.25, 0.25, 0.25]))
    # ratios 2, 2, 0.5; advantages 1, -1, 1 -> min terms 1.2, -2, 0.5
    loss = clipped_surrogate(new, old, torch.tensor([1.0, -1.0, 1.0]), 0.2)
    assert loss.item() == pytest.approx(-(1.2 - 2 + 0.5) / 3)


def test_value_loss_clipped_and_unclipped():
    values = torch.tensor([1.0, 0.0, 0.9]); old = torch.tensor([0.5, 0.5, 0.5])
    returns = torch.tensor([0.0, 1.0, 1.0])
    assert value_loss(values, old, returns, 0.2).item() == pytest.approx((1 + 1 + 0.09) / 3)
    assert value_loss(values, old, returns, None).item() == pytest.approx((1 + 1 + 0.01) / 3)


def test_total_loss_combines_parts():
    batch = Minibatch(
        obs={},
        actions=torch.zeros(2),
        log_probs=torch.log(torch.tensor([0.5, 0.5])),
        values=torch.tensor([0.0, 0.0]),
        advantages=torch.tensor([1.0, 2.0]),
        returns=torch.tensor([1.0, 0.0]),
        episode_start=torch.zeros(2, dtype=torch.bool),
    )
    cfg = PPOConfig(clip=0.2, entropy_coef=0.01, value_coef=0.5, clip_value=False)
    total, parts = ppo_loss(torch.log(torch.tensor([0.5, 0.5])), torch.tensor([1.0, 2.0]),
                            torch.tensor([0.5, 0.0]), batch, cfg)
    assert parts["policy_loss"].item() == pytest.approx(-1.5)
    assert parts["entropy"].item() == pytest.approx(1.5)
    assert parts["value_loss"].item() == pytest.approx((0.25 + 0.0) / 2)
    assert total.item() == pytest.approx(-1.5 - 0.015 + 0.0625)


def test_sequence_starts_layout():
    assert sequence_starts(4, 2, 1).tolist() == [0, 1, 2, 3, 4, 5, 6, 7]
    assert sequence_starts(8, 2, 4).tolist() == [0, 1, 8, 9]
    with pytest.raises(ValueError, match="multiple of recurrence"):
        sequence_starts(6, 2, 4)


def _bandit_rollout(logits, n=64):
    """One-step episodes of a 3-armed bandit where arm 2 pays 1."""
    dist = torch.distributions.Categorical(logits=logits.detach().expand(n, 3))
    actions = dist.sample()
    rewards = (actions == 2).float().numpy()[None, :]
    values = np.zeros((1, n))
    adv, ret = compute_gae(rewards, values, np.ones((1, n), bool), np.zeros((1, n), bool),
                           np.zeros(n), None, 0.9, 0.95)
    return Rollout(obs={"x": np.zeros((n, 1))}, actions=actions, log_probs=dist.log_prob(actions),
                   values=torch.zeros(n), advantages=torch.as_tensor(adv[0]),
                   returns=torch.as_tensor(ret[0]), episode_start=torch.ones(n, dtype=torch.bool),
                   states=None, num_envs=n, num_steps=1)


def test_ppo_update_learns_a_bandit_and_reports_parts():
    torch.manual_seed(0)
    logits = torch.nn.Parameter(torch.zeros(3))
    value = torch.nn.Parameter(torch.zeros(()))
    opt = torch.optim.Adam([logits, value], lr=0.05)

    def evaluate(obs, actions, state, start):
        n = len(obs["x"])
        dist = torch.distributions.Categorical(logits=logits.expand(n, 3))
        return dist.log_prob(actions), dist.entropy(), value.expand(n), None

    rng = np.random.default_rng(0)
    for _ in range(30):
        parts = ppo_update(evaluate, [logits, value], opt, _bandit_rollout(logits), PPOConfig(
            epochs=4, minibatch_size=16), rng)
    assert torch.softmax(logits, 0)[2] > 0.9
    assert set(parts) >= {"policy_loss", "value_loss", "entropy", "grad_norm", "approx_kl"}
    assert all(math.isfinite(v) for v in parts.values())


def test_gradient_clipping_bounds_the_step():
    w = torch.nn.Parameter(torch.zeros(1))
    opt = torch.optim.SGD([w], lr=1.0)
    n = 4
    ro = Rollout(
        obs={"x": np.zeros((n, 1))},
        actions=torch.zeros(n),
        log_probs=torch.zeros(n),
        values=torch.zeros(n),
        advantages=torch.zeros(n),
        returns=torch.full((n,), 100.0),
        episode_start=torch.ones(n, dtype=torch.bool),
        states=None,
        num_envs=n,
        num_steps=1,
    )

    def evaluate(obs, actions, state, start):
        return torch.zeros(n), torch.zeros(n), w.expand(n), None

    parts = ppo_update(
        evaluate,
        [w],
        opt,
        ro,
        PPOConfig(epochs=1, minibatch_size=4, max_grad_norm=0.5, clip_value=False),
        np.random.default_rng(0),
    )
    assert parts["grad_norm"] == pytest.approx(100.0)   # reported before clipping
    assert w.item() == pytest.approx(0.5)                # step limited to the clip norm


def test_recurrent_update_unrolls_from_stored_state_and_resets_at_episode_start():
    steps, n, rec = 4, 2, 2
    calls = []
    states = torch.arange(steps * n, dtype=torch.float32)[:, None] * 10   # state before each row
    start = torch.zeros(steps * n, dtype=torch.bool); start[3] = True      # t=1, env 1
    w = torch.nn.Parameter(torch.zeros(()))

    def evaluate(obs, actions, state, episode_start):
        calls.append((obs["row"].tolist(), state[:, 0].tolist(), episode_start.tolist()))
        k = len(obs["row"])
        new_state = torch.where(episode_start[:, None], torch.zeros_like(state), state) + 1
        return torch.zeros(k) + w, torch.zeros(k), torch.zeros(k) + w, new_state

    ro = Rollout(obs={"row": np.arange(steps * n)}, actions=torch.zeros(steps * n),
                 log_probs=torch.zeros(steps * n), values=torch.zeros(steps * n),
                 advantages=torch.zeros(steps * n), returns=torch.zeros(steps * n),
                 episode_start=start, states=states, num_envs=n, num_steps=steps)
    opt = torch.optim.SGD([w], lr=0.0)
    ppo_update(evaluate, [w], opt, ro, PPOConfig(epochs=1, minibatch_size=8, recurrence=rec),
               np.random.default_rng(0))
    by_rows = {tuple(c[0]): c for c in calls}
    first = [c for c in calls if 0 in c[0]][0]
    # sequences start at t=0 and t=2 of both envs, from the states stored for those rows
    assert sorted(zip(first[0], first[1])) == [(0, 0.0), (1, 10.0), (4, 40.0), (5, 50.0)]
    second = [c for c in calls if 2 in c[0]][0]
    # the next step continues from the carried state (+1); row 3's episode-start flag is passed
    assert sorted(zip(second[0], second[1], second[2])) == [
        (2, 1.0, False), (3, 11.0, True), (6, 41.0, False), (7, 51.0, False)]
    assert len(by_rows) == 2
