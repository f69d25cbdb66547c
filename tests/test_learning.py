"""Real learning, kept short: trained agents beat a random policy by a clear margin."""

import numpy as np
import pytest

from ltlcore import And, Atom, Eventually, Not, Until
from ltlcore.tasks import FixedTasks
from ltlrl.envs import make_vec
from ltlrl.training import make_config, train


def random_discounted_return(env_id, gamma, episodes=300, seed=7, **kwargs):
    """Mean discounted return of uniformly random actions (the baseline to beat)."""
    envs = make_vec(env_id, 16, seed=seed, **kwargs)
    rng = np.random.default_rng(seed)
    envs.reset(seed=seed)
    ret, t, done_returns = np.zeros(16), np.zeros(16), []
    while len(done_returns) < episodes:
        _, r, term, trunc, _ = envs.step(rng.integers(envs.single_action_space.n, size=16))
        ret += r * gamma ** t
        t += 1
        for i in np.flatnonzero(term | trunc):
            done_returns.append(ret[i]); ret[i] = 0; t[i] = 0
    envs.close()
    return float(np.mean(done_returns))


def final_discounted_return(run, last=2):
    return float(np.mean([r["discounted_return_mean"] for r in run.log[-last:]]))


def test_gnn_learns_bootcamp_avoidance(tmp_path):
    # Table 5 (a) preset, 12 updates of 8192 frames (~30-60 s on 2 shared cores)
    cfg = make_config("bootcamp", "avoidance", "gnn", frames=12 * 8192, seed=1,
                      out=str(tmp_path / "boot"), progress_bar=False, tensorboard=False,
                      checkpoint_every=100)
    random_ret = random_discounted_return("bootcamp", 0.9, tasks="avoidance",
                                          task_observation="full")
    run = train(cfg)
    trained = final_discounted_return(run)
    assert trained > random_ret + 0.2, (trained, random_ret)


@pytest.mark.slow
def test_gnn_learns_letterworld_fixed_tasks(tmp_path):
    a, b, c, d, e, f, g = (Atom(x) for x in "abcdefg")
    tasks = FixedTasks((Eventually(a), Eventually(b), Eventually(And(a, Eventually(c))),
                        Eventually(And(d, Eventually(e))), Until(Not(f), g)),
                       propositions=tuple("abcdefghijkl"))

    def envs(config, seed):
        return make_vec("letterworld", config.num_envs, seed=seed, tasks=tasks,
                        task_observation="full")

    cfg = make_config("letterworld", "avoidance", "gnn", frames=60 * 2048, seed=1,
                      out=str(tmp_path / "lw"), progress_bar=False, tensorboard=False,
                      checkpoint_every=1000)
    random_ret = random_discounted_return("letterworld", 0.94, tasks=tasks, task_observation="full")
    run = train(cfg, env_factory=envs)
    trained = final_discounted_return(run, last=3)
    assert trained > random_ret + 0.2, (trained, random_ret)
