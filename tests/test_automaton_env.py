"""The automaton-tracked Taskable env: accepting-visit rewards, ε-jumps, the co-safe rule kept."""

from __future__ import annotations

import random
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import ltlrl  # noqa: F401 - registers the ids
from ltlcore import evaluate, parse, to_ldba
from ltlrl.envs.automaton import AutomatonTaskableEnv
from ltlrl.envs.bootcamp import LTLBootcamp
from ltlrl.envs.taskable import TaskableEnv, events_labeller
from ltlrl.errors import UserError

INFINITE_TASK = {"ltlrl/LetterWorld-v0": "G F a & G !b", "ltlrl/LTLBootcamp-v0": "F G a",
                 "ltlrl/Doors-v0": "G F blue", "ltlrl/ZoneEnv-v0": "G F blue & G F green"}


def bootcamp(task: str, **automaton) -> AutomatonTaskableEnv:
    """LTLBootcamp over a-d (action i makes letter i true) with ``task``, 400 steps."""
    return AutomatonTaskableEnv(LTLBootcamp("abcd"), events_labeller, task, max_steps=400,
                                automaton=automaton or True)


@pytest.mark.parametrize("env_id", sorted(INFINITE_TASK))
def test_check_env_passes_on_every_registered_world_in_automaton_mode(env_id):
    env = gym.make(env_id, automaton={"observe_state": True}, tasks=INFINITE_TASK[env_id],
                   disable_env_checker=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version")
        check_env(env, skip_render_check=True)
    world = env.unwrapped.action_space
    assert env.action_space.shape == (world.shape[0] + 1,) if env_id.endswith("ZoneEnv-v0") \
        else env.action_space.n == world.n + 1


def replay(formula, letters, steps):
    """Accepting visits of a recorded episode, replayed on the LDBA through ltlcore alone:
    each step is ("letter", events) or ("jump", target)."""
    ldba = to_ldba(formula, letters=letters)
    q, visits = ldba.initial, 0
    for kind, value in steps:
        if kind == "jump":
            assert value in ldba.epsilon(q)
            q = value
        else:
            q, accepting = ldba.transition(q, value)
            visits += accepting
    return visits, ldba.is_sink(q)


@pytest.mark.parametrize("task", ["G F a & G F b", "G F (a & (!b U c))", "F G a", "G (a -> F b)",
                                  "G F a & G !d", "F G !(a | b) & G F c"])
@pytest.mark.parametrize("seed", range(3))
def test_accepting_visits_equal_a_replay_of_the_letters_and_jumps(task, seed):
    env = bootcamp(task, epsilon_actions=2)
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    record, rewards = [], 0.0
    for _ in range(300):
        action = int(rng.integers(env.action_space.n))
        _, reward, terminated, truncated, info = env.step(action)
        rewards += reward
        if info["epsilon"]:
            record.append(("jump", info["automaton_state"]))
        elif not info.get("epsilon_illegal"):
            record.append(("letter", info["events"]))
        if terminated or truncated:
            break
    visits, lost = replay(parse(task), "one-hot", record)
    assert info["accepting_visits"] == visits
    assert rewards == visits - (1 if lost else 0) and terminated == lost


def lasso_verdict(task: str, prefix: str, loop: str) -> bool:
    """Whether some ε-choice makes the wrapper keep scoring on ``prefix · loop^ω`` (letters a-d
    as bootcamp actions 0-3). At lap boundaries the automaton's states are eventually periodic
    within |Q| laps, so a jump within the first |Q| + 1 laps covers every run, and a run that
    keeps scoring scores between laps 2|Q| + 2 and 4|Q| + 4."""
    probe = bootcamp(task)
    probe.reset(seed=0)
    assert probe.run is not None
    n = len(probe.run.ldba)
    laps = 4 * n + 4
    word = [ord(c) - ord("a") for c in prefix + loop * laps]
    boundary = [len(prefix) + (j + 1) * len(loop) - 1 for j in range(laps)]
    horizon = len(prefix) + (n + 1) * len(loop)
    for jump in [None] + [(k, c) for k in range(horizon + 1) for c in range(4)]:
        env = bootcamp(task, epsilon_actions=4)
        env.reset(seed=0)
        at_lap, lost = {}, False
        for i, action in enumerate(word):
            if jump is not None and i == jump[0]:
                _, _, lost, _, info = env.step(4 + jump[1])
                if info.get("epsilon_illegal") or lost:
                    break
            _, _, lost, _, info = env.step(action)
            if lost:
                break
            if i in boundary:
                at_lap[boundary.index(i)] = info["accepting_visits"]
        if not lost and len(at_lap) == laps and at_lap[laps - 1] > at_lap[laps // 2 - 1]:
            return True
    return False


@pytest.mark.parametrize("task", ["G F a & G F b", "G F (a & (!b U c))", "F G a", "G (a -> F b)",
                                  "G !d & G F c", "F G (a | b)"])
def test_on_lasso_episodes_the_verdict_agrees_with_evaluate(task):
    f = parse(task)
    rng = random.Random(task)
    for _ in range(6):
        prefix = "".join(rng.choice("abcd") for _ in range(rng.randint(0, 3)))
        loop = "".join(rng.choice("abcd") for _ in range(rng.randint(1, 3)))
        expected = evaluate(f, [{c} for c in prefix], [{c} for c in loop])
        assert lasso_verdict(task, prefix, loop) == expected, (task, prefix, loop)


def test_an_epsilon_action_is_illegal_where_the_automaton_has_no_jump():
    env = bootcamp("G F a & G F b", strict_epsilon=True)  # deterministic: no ε-jump at all
    _, info = env.reset(seed=0)
    assert info["epsilon_jumps"] == 0 and list(info["action_mask"]) == [1, 1, 1, 1, 0]
    with pytest.raises(ValueError, match="illegal here"):
        env.step(4)
    lenient = bootcamp("G F a & G F b")
    lenient.reset(seed=0)
    _, reward, terminated, truncated, info = lenient.step(4)
    assert info["epsilon_illegal"] and reward == 0 and not terminated and lenient._steps == 1
    co_safe = bootcamp("F a")
    _, info = co_safe.reset(seed=0)
    assert info["automaton_state"] is None and list(info["action_mask"]) == [1, 1, 1, 1, 0]


def test_an_epsilon_jump_does_not_step_the_world_and_its_mask_opens_where_it_can():
    env = bootcamp("F G a")
    env.reset(seed=0)
    _, _, _, _, info = env.step(0)  # a: the jump into "G a" opens
    assert info["epsilon_jumps"] == 1 and info["action_mask"][4] == 1
    last = env.unwrapped.last
    _, reward, terminated, _, info = env.step(4)
    assert info["epsilon"] and env.unwrapped.last == last and reward == 0 and not terminated
    rewards = [env.step(0)[1] for _ in range(5)]
    assert rewards == [1.0] * 5 and env.run.visits == 5
    _, reward, terminated, _, info = env.step(1)  # b breaks G a: the run is lost
    assert reward == -1.0 and terminated and info["falsified"] and not info["satisfied"]


def test_eager_epsilon_takes_the_first_open_jump_itself_after_reset_and_world_steps():
    lazy, eager = bootcamp("G (a -> F b) & G F a"), bootcamp("G (a -> F b) & G F a",
                                                            eager_epsilon=True)
    _, info = lazy.reset(seed=0)
    assert info["epsilon_jumps"] == 1              # the initial part waits for the jump
    _, info = eager.reset(seed=0)
    assert info["epsilon_jumps"] == 0 and eager.run.state != eager.run.ldba.initial
    for env in (lazy, eager):
        for action in (0, 1) * 3:                  # a, b, a, b, a, b: three laps
            env.step(action)
    assert lazy.run.visits == 0 and eager.run.visits == 3
    late = bootcamp("F G a", eager_epsilon=True)   # the jump opens after a world step
    _, info = late.reset(seed=0)
    assert late.run.state == late.run.ldba.initial
    _, _, _, _, info = late.step(0)
    assert info["epsilon_jumps"] == 0 and late.run.state != late.run.ldba.initial


def test_co_safe_tasks_earn_exactly_what_the_taskable_env_gives():
    for task in ("F (a & F b)", "!c U (a & F d)", "F a & F b & F c"):
        plain = TaskableEnv(LTLBootcamp("abcd"), events_labeller, task, max_steps=50)
        tracked = bootcamp(task)
        for seed in range(3):
            rng = np.random.default_rng(seed)
            plain.reset(seed=seed)
            tracked.reset(seed=seed)
            for action in rng.integers(4, size=50):
                a = plain.step(int(action))
                b = tracked.step(int(action))
                assert a[1:4] == b[1:4] and a[4]["progressed"] == b[4]["progressed"]
                if a[2] or a[3]:
                    assert (a[4]["satisfied"], a[4]["falsified"]) == \
                        (b[4]["satisfied"], b[4]["falsified"])
                    break


def test_eventual_discounting_discounts_each_accepting_visit_once():
    env = bootcamp("G F a", eventual_discount=0.5)
    env.reset(seed=0)
    rewards = [env.step(a)[1] for a in (0, 1, 0, 0)]
    assert rewards == [1.0, 0.0, 0.5, 0.25]


def test_zone_env_jumps_on_its_extra_action_component():
    env = gym.make("ltlrl/ZoneEnv-v0", automaton=True, tasks="F G blue")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.0, 0.0, 1.0], np.float32))
    assert not info["epsilon"] and info["epsilon_illegal"]  # not in blue yet: no jump open
    _, _, _, _, info = env.step(np.array([1.0, 0.0, -1.0], np.float32))
    assert not info["epsilon"]


def test_the_observation_can_carry_the_automaton_state_s_label():
    env = bootcamp("F G a", observe_state=True)
    obs, _ = env.reset(seed=0)
    assert obs["automaton"] == parse("F G a") and obs["task"] == parse("F G a")
    env.step(0)
    obs, *_ = env.step(4)
    assert obs["automaton"] == parse("G a") and obs["task"] == parse("F G a")


@pytest.mark.parametrize("options, word", [({"letters": "some"}, "letters"),
                                           ({"epsilon_actions": 0}, "epsilon_actions"),
                                           ({"eventual_discount": 1.5}, "eventual_discount"),
                                           ({"jumps": 2}, "unknown automaton option")])
def test_bad_automaton_options_are_clear_errors(options, word):
    with pytest.raises(UserError, match=word):
        bootcamp("G F a", **options)


def test_every_epsilon_choice_index_reaches_a_listed_jump():
    env = bootcamp("G F (a & F b)", epsilon_actions=2)
    env.reset(seed=0)
    env.step(0)  # a: from "GF(a & F b) | F b & GF(a & F b)" two jumps open
    targets = env.run.jump_targets()
    assert len(targets) == 2
    for choice, target in enumerate(targets):
        env.reset(seed=0)
        env.step(0)
        _, _, _, _, info = env.step(4 + choice)
        assert info["automaton_state"] == target
    assert all(type(q) is int for q in targets)  # states are plain ints, as info reports them


def test_a_person_plays_an_infinite_task_and_sees_the_accepting_visits():
    import io

    from ltlrl.commands.play import play
    keys = io.StringIO("a\neps\na\na\nb\n")
    out = io.StringIO()
    total = play("bootcamp", keys, out, seed=0, task="F G a")
    text = out.getvalue()
    assert "eps to take the automaton's ε-jump" in text and "ε-jump taken" in text
    assert "accepting visits: 2" in text and total == 2 - 1  # two visits, then b breaks G a
    assert "task falsified after 2 accepting visit(s)" in text
