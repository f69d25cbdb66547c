"""Native batched envs match N single envs seeded alike; Sync/Async vector envs; make_vec errors."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AsyncVectorEnv, AutoresetMode

import ltlrl.envs as envs
from ltlcore.formula import TRUE
from ltlrl.errors import UserError


def run_pair(env_id, n, steps, n_actions, **kw):
    native = envs.make_vec(env_id, n, seed=7, **kw)
    sync = envs.make_vec(env_id, n, seed=7, native=False, **kw)
    assert native.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    o1, i1 = native.reset()
    o2, i2 = sync.reset()
    rng = np.random.default_rng(0)
    ended = 0
    for t in range(steps):
        if "obs" in o1:
            assert np.array_equal(o1["obs"], o2["obs"]), t
        if isinstance(o1["task"], np.ndarray):
            assert np.array_equal(o1["task"], o2["task"]), t
        else:
            assert o1["task"] == tuple(o2["task"]), t
        acts = rng.integers(0, n_actions, n)
        o1, r1, te1, tr1, i1 = native.step(acts)
        o2, r2, te2, tr2, i2 = sync.step(acts)
        assert np.array_equal(r1, r2) and np.array_equal(te1, te2) and np.array_equal(tr1, tr2), t
        assert np.array_equal(i1["satisfied"], i2["satisfied"]), t
        for key in ("task", "progressed", "events"):
            assert list(i1[key]) == list(i2[key]), (t, key)
        done = te1 | tr1
        ended += done.sum()
        for k in np.flatnonzero(done):
            assert i1["final_info"]["progressed"][k] is i2["final_info"]["progressed"][k]
            assert i1["final_info"]["satisfied"][k] == (i1["final_info"]["progressed"][k] is TRUE)
            assert np.array_equal(
                i1["final_obs"][k]["obs"] if "obs" in o1 else 0,
                i2["final_obs"][k]["obs"] if "obs" in o1 else 0,
            )
    assert ended > 0
    return native


def test_letterworld_native_equals_single_envs():
    env = run_pair("letterworld", 4, 300, 4)
    assert env.observation_space["obs"].shape == (4, 7, 7, 13)


def test_letterworld_fixed_maps_are_one_map_per_run():
    venv = envs.make_vec("letterworld", 16, seed=5)
    venv.reset()
    maps = venv.maps()
    single = gym.make("ltlrl/LetterWorld-v0")
    single.reset(seed=5)  # the map sub-env 0 draws from the run's seed is shared by all
    assert all(np.array_equal(m, single.unwrapped.grid) for m in maps)
    rng = np.random.default_rng(0)
    for _ in range(200):  # autoresets keep the map
        venv.step(rng.integers(0, 4, 16))
    assert all(np.array_equal(m, maps[0]) for m in venv.maps())
    venv.reset(seed=6)
    assert not np.array_equal(venv.maps()[0], maps[0])
    assert len({m.tobytes() for m in venv.maps()}) == 1


def test_letterworld_fresh_maps_avoid_the_excluded_ones():
    from ltlrl.envs.letterworld import generate_map
    # a 3x3 torus with two letters has few valid maps, so exclusion is exercised often
    excluded = [generate_map(np.random.default_rng(k), 3, 2, 1) for k in range(4)]
    venv = envs.make_vec("letterworld", 4, seed=0, size=3, letters="ab", copies=1,
                         map_mode="fresh", exclude_maps=excluded, tasks="F a")
    venv.reset()
    seen = list(venv.maps())
    for _ in range(60):
        venv.step(np.zeros(4, dtype=np.int64))
        seen.extend(venv.maps())
    assert not any(np.array_equal(m, e) for m in seen for e in excluded)
    with pytest.raises(ValueError, match="exclude_maps needs map_mode 'fresh' or 'random'"):
        envs.make_vec("letterworld", 2, exclude_maps=excluded[:1])


def test_letterworld_random_maps_and_partial_tasks():
    run_pair("letterworld", 3, 120, 4, map_mode="random", task_observation="partial")


def test_bootcamp_native_equals_single_envs():
    run_pair("bootcamp", 5, 200, 12, tasks="partially-ordered")


def test_async_vector_env_runs():
    venv = AsyncVectorEnv(
        [lambda: gym.make("ltlrl/Doors-v0") for _ in range(2)],
        shared_memory=False,
        autoreset_mode=AutoresetMode.SAME_STEP,
    )
    try:
        obs, _ = venv.reset(seed=3)
        assert obs["obs"].shape == (2, 5, 11, 7) and len(obs["task"]) == 2
        for _ in range(5):
            obs, *_ = venv.step(np.array([0, 1]))
    finally:
        venv.close()


def test_make_vec_bad_input():
    with pytest.raises(ValueError, match=r"unknown env id 'mars'.*letterworld"):
        envs.make_vec("mars", 2)
    venv = envs.make_vec("letterworld", 2, seed=0)
    venv.reset()
    with pytest.raises(
        ValueError, match=r"action\(s\) \[9\] outside the action space Discrete\(4\)"
    ):
        venv.step(np.array([0, 9]))
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['speed'\]"):
        envs.make_vec("letterworld", 2, speed=3)


@pytest.mark.parametrize("option, message", [
    ({"size": 1}, "size must be an integer >= 2, got 1"),
    ({"size": 2.5}, "size must be an integer >= 2, got 2.5"),
    ({"copies": 0}, "copies must be an integer >= 1, got 0"),
    ({"letters": "aab"}, "letters must be distinct and non-empty"),
])
def test_batched_and_single_letterworld_reject_the_same_bad_shapes(option, message):
    for native in (True, False):
        with pytest.raises(UserError, match=message):
            envs.make_vec("letterworld", 2, seed=0, native=native, **option).reset()


def test_a_task_seed_gives_every_sub_env_the_same_task_sequence():
    for native in (True, False):
        venv = envs.make_vec("letterworld", 4, seed=11, task_seed=11, native=native)
        obs, _ = venv.reset()
        assert len(set(obs["task"])) == 1
        rng = np.random.default_rng(0)
        started: list[list] = [[t] for t in obs["task"]]
        for _ in range(300):
            obs, _, term, trunc, infos = venv.step(rng.integers(0, 4, 4))
            for i in np.flatnonzero(term | trunc):
                started[i].append(infos["task"][i])
        k = min(len(s) for s in started)
        assert k >= 3 and all(s[:k] == started[0][:k] for s in started)
    independent = envs.make_vec("letterworld", 4, seed=11)
    assert len(set(independent.reset()[0]["task"])) > 1


def test_pinned_map_plays_every_episode_on_that_map_and_is_checked():
    venv = envs.make_vec("letterworld", 3, seed=4)
    venv.reset()
    grid = venv.maps()[0]
    pinned = envs.make_vec("letterworld", 3, seed=99, pinned_map=grid, map_mode="fixed")
    pinned.reset()
    assert all(np.array_equal(m, grid) for m in pinned.maps())
    pinned.reset(seed=5)
    assert all(np.array_equal(m, grid) for m in pinned.maps())
    with pytest.raises(ValueError, match="map_seed or pinned_map, not both"):
        envs.make_vec("letterworld", 2, pinned_map=grid, map_seed=3)
    walled = np.full((7, 7), -1, dtype=np.int8)
    walled[0, 1] = walled[1, 0] = walled[0, 6] = walled[6, 0] = 0  # the start is walled in
    with pytest.raises(ValueError, match="invalid map"):
        envs.make_vec("letterworld", 2, pinned_map=walled)


@pytest.mark.parametrize("name, cls", [("letterworld", "LetterWorldVectorEnv"),
                                       ("bootcamp", "BootcampVectorEnv")])
def test_gym_make_vec_gives_the_native_vector_env(name, cls):
    """Each world's registered vector_entry_point is its numpy env, with the registry's defaults."""
    world = envs.WORLDS[name]
    vec = gym.make_vec(world.env_id, 3, seed=5)
    assert type(vec).__name__ == cls and vec.num_envs == 3 and vec.max_steps == world.timeout
    ours = envs.make_vec(name, 3, seed=5)
    o1, _ = vec.reset()
    o2, _ = ours.reset()
    assert o1["task"] == o2["task"]
    with pytest.raises(UserError, match="unknown option"):
        gym.make_vec(world.env_id, 2, colour=1)


def test_worlds_without_a_native_class_vectorise_with_sync():
    assert envs.WORLDS["zones"].vector_class is None and envs.WORLDS["doors"].vector_class is None
    assert type(envs.make_vec("doors", 2, seed=0)).__name__ == "TaskSyncVectorEnv"
