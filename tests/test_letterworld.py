"""LetterWorld: map validity, egocentric observation, torus moves, map modes, checker, render."""

import warnings
from collections import deque

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ltlrl.envs  # noqa: F401
from ltlrl.envs.letterworld import LetterWorld, generate_map, uniform_map, valid_maps


def reachable_by_bfs(grid):
    """Independent check: empty squares reachable from (0, 0) via empty squares on the torus."""
    h, w = grid.shape
    seen, todo = {(0, 0)}, deque([(0, 0)])
    while todo:
        r, c = todo.popleft()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = ((r + dr) % h, (c + dc) % w)
            if n not in seen and grid[n] < 0:
                seen.add(n)
                todo.append(n)
    return seen


@pytest.mark.parametrize("seed", range(20))
def test_generated_maps_are_valid(seed):
    grid = generate_map(np.random.default_rng(seed), 7, 12, 2)
    assert grid[0, 0] == -1 and sorted(np.bincount(grid[grid >= 0])) == [2] * 12
    seen = reachable_by_bfs(grid)
    assert seen == {tuple(x) for x in np.argwhere(grid < 0)}
    for r, c in np.argwhere(grid >= 0):
        assert any(
            ((r + dr) % 7, (c + dc) % 7) in seen for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))
        )


@pytest.mark.parametrize("size, letters, copies, start", [
    (2, 1, 1, (0, 0)), (3, 2, 2, (1, 1)), (5, 4, 2, (2, 3)), (7, 12, 2, (6, 2)), (9, 12, 3, (0, 0)),
])
def test_generated_maps_are_valid_for_other_sizes_and_starts(size, letters, copies, start):
    rng = np.random.default_rng(size)
    maps = np.stack([generate_map(rng, size, letters, copies, start) for _ in range(100)])
    assert valid_maps(maps, start).all() and (maps[:, start[0], start[1]] == -1).all()
    assert all(
        sorted(np.bincount(m[m >= 0], minlength=letters)) == [copies] * letters for m in maps
    )


def test_generation_is_seeded_and_varied_and_close_to_uniform():
    maps = np.stack([generate_map(np.random.default_rng(s), 7, 12, 2) for s in range(300)])
    again = np.stack([generate_map(np.random.default_rng(s), 7, 12, 2) for s in range(300)])
    assert np.array_equal(maps, again) and len({m.tobytes() for m in maps}) == 300
    rate = (maps >= 0).reshape(300, -1)[:, 1:].mean(0)  # every square but the start
    assert 0.35 < rate.min() and rate.max() < 0.65  # uniform-valid maps: 0.45..0.59
    uniform = np.stack([uniform_map(np.random.default_rng(s), 7, 12, 2) for s in range(20)])
    assert valid_maps(uniform).all()


def test_impossible_maps_are_a_clear_error():
    with pytest.raises(ValueError, match=r"could not place 8 letters on a 3x3 grid"):
        generate_map(np.random.default_rng(0), 3, 4, 2)
    with pytest.raises(ValueError, match=r"do not fit on a 7x7 grid"):
        generate_map(np.random.default_rng(0), 7, 25, 2)


def test_invalid_map_is_rejected():
    grid = np.full((7, 7), -1)
    grid[0, 1] = grid[1, 0] = grid[0, 6] = grid[6, 0] = 0  # walls the start in
    assert not valid_maps(grid[None])[0]
    with pytest.raises(ValueError, match="invalid map"):
        LetterWorld(letters="a", copies=4).set_map(grid)


def test_egocentric_observation_and_torus_moves():
    env = LetterWorld()
    obs, _ = env.reset(seed=3)
    grid = env.grid
    assert obs.shape == (7, 7, 13) and obs.dtype == np.float32
    assert obs[3, 3, 12] == 1 and obs[..., 12].sum() == 1
    for (r, c) in [(0, 0), (6, 6), (2, 5)]:
        k = grid[r, c]
        view = obs[(r + 3) % 7, (c + 3) % 7]
        assert (view[:12].argmax() == k) if k >= 0 else not view[:12].any()
    obs, *_ = env.step(0)  # up from row 0 wraps to row 6
    assert env.agent == (6, 0)
    env.step(3)
    assert env.agent == (6, 6)
    k = grid[6, 6]
    assert env.events() == (frozenset({env.propositions[k]}) if k >= 0 else frozenset())


def test_fixed_and_random_map_modes():
    fixed = LetterWorld(map_mode="fixed")
    fixed.reset(seed=1)
    m1 = fixed.grid.copy()
    fixed.reset()
    assert np.array_equal(fixed.grid, m1)  # kept across unseeded resets
    fixed.reset(seed=1)
    assert np.array_equal(fixed.grid, m1)  # a map per seed
    fresh = LetterWorld(map_mode="random")
    fresh.reset(seed=1)
    maps = [fresh.grid.copy()] + [
        fresh.reset()[0] is not None and fresh.grid.copy() for _ in range(3)
    ]
    assert not all(np.array_equal(maps[0], m) for m in maps[1:])
    pinned = [LetterWorld(map_seed=9) for _ in range(2)]
    pinned[0].reset(seed=1)
    pinned[1].reset(seed=2)
    assert np.array_equal(pinned[0].grid, pinned[1].grid)


@pytest.mark.parametrize("map_mode", ["fixed", "random"])
def test_check_env(map_mode):
    env = gym.make("ltlrl/LetterWorld-v0", map_mode=map_mode, tasks="avoidance")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_env(env)
        check_env(gym.make("ltlrl/LetterWorld-bare-v0").unwrapped)


def test_configurable_size_letters_timeout():
    env = gym.make("ltlrl/LetterWorld-v0", size=5, letters="abcd", copies=1, timeout=4,
                   tasks="partially-ordered")
    obs, _ = env.reset(seed=0)
    assert obs["obs"].shape == (5, 5, 5) and env.propositions == tuple("abcd")
    env.reset(options={"task": "X X X X X a"})  # decided only after 6 steps
    ends = [env.step(1)[2:4] for _ in range(4)]
    assert ends == [(False, False)] * 3 + [(False, True)]


def test_render_modes():
    env = gym.make("ltlrl/LetterWorld-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert (
        frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[0] > frame.shape[1]
    )  # caption below
    text = gym.make("ltlrl/LetterWorld-v0", render_mode="ansi")
    text.reset(seed=0)
    out = text.render()
    assert "[.]" in out and "task:" in out
    with pytest.raises(ValueError, match="unknown map_mode 'maze'"):
        gym.make("ltlrl/LetterWorld-v0", map_mode="maze")


def test_hand_played_episode_observations_actions_and_reward_timing():
    """As in the authors' LetterEnv: the agent starts at (0, 0); the event of a step is the letter
    under the agent after the move; the reward comes on the step the task is decided."""
    env = gym.make("ltlrl/LetterWorld-v0")
    env.reset(seed=0)
    grid = np.full((7, 7), -1, dtype=np.int8)
    grid[0, 1], grid[1, 0], grid[6, 0] = 0, 1, 2  # a right of the start, b below it, c above it
    env.unwrapped.set_map(grid)
    obs, _ = env.reset(options={"task": "!b U a"})
    assert obs["obs"][3, 3, 12] == 1 and obs["obs"][3, 4, 0] == 1 and obs["obs"][4, 3, 1] == 1
    assert obs["obs"][2, 3, 2] == 1  # c wraps around from the bottom row
    obs, reward, term, trunc, info = env.step(2)  # down: onto b, the task is violated
    assert (reward, term, trunc, info["events"]) == (-1.0, True, False, frozenset({"b"}))
    env.reset(options={"task": "!b U a"})
    obs, reward, term, trunc, info = env.step(1)  # right: onto a
    assert (reward, term, info["events"]) == (1.0, True, frozenset({"a"}))
    env.reset(options={"task": "F d"})  # no d on this map: the episode times out
    ends = [env.step(0 if t % 2 else 2)[2:4] for t in range(76)]
    assert ends[:75] == [(False, False)] * 75 and ends[75] == (False, True)  # 76 moves
