"""The Taskable reward rule, written once for the single env and the batched ones.

After each step the task is progressed through the step's events. A task progressed to
``true`` is satisfied: reward +1, the episode terminates. One progressed to ``false`` is
falsified: reward -1, it terminates. Otherwise the reward is 0 (plus the world's own), and
the episode is truncated once it has lasted ``max_steps`` steps. The episode's last info
says which of the two ended it, under ``OUTCOME_KEYS``.

A task that is not co-safe (``G F a``, ``F G a``, ``G !c``) never progresses to true, so the
automaton-tracked env (``ltlrl.envs.automaton``) rewards it by its LDBA instead: +1 for each
accepting transition (with eventual discounting, the k-th earns ``gamma**k``, Voloshin et al.
2023), -1 and the end of the episode when the run enters the rejecting sink. Co-safe tasks keep
the rule above in that env too.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ltlcore.formula import FALSE, TRUE, Formula

__all__ = ["SATISFIED_REWARD", "FALSIFIED_REWARD", "ACCEPTING_REWARD", "OUTCOME_KEYS",
           "task_reward", "task_over", "timed_out", "outcome", "batch_outcome", "accepting_reward"]

SATISFIED_REWARD = 1.0
FALSIFIED_REWARD = -1.0
ACCEPTING_REWARD = 1.0
#: the info keys of an ended episode: whether the task was satisfied, falsified
OUTCOME_KEYS = ("satisfied", "falsified")


def task_reward(progressed: Formula) -> float:
    """The task's part of the step's reward: +1 satisfied, -1 falsified, else 0."""
    if progressed is TRUE:
        return SATISFIED_REWARD
    if progressed is FALSE:
        return FALSIFIED_REWARD
    return 0.0


def task_over(progressed: Formula) -> bool:
    """Whether the task ends the episode (it is satisfied or falsified)."""
    return progressed is TRUE or progressed is FALSE


def timed_out(steps: int | np.ndarray, max_steps: int | None) -> bool | np.ndarray:
    """Whether ``steps`` steps reach the time-out (never when ``max_steps`` is None)."""
    return max_steps is not None and steps >= max_steps


def outcome(progressed: Formula) -> dict[str, bool]:
    """The ``OUTCOME_KEYS`` of an ended episode's info."""
    return dict(zip(OUTCOME_KEYS, (progressed is TRUE, progressed is FALSE)))


def batch_outcome(progressed: Sequence[Formula]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rewards (float64), satisfied and falsified (bool) of N progressed tasks, by this rule."""
    n = len(progressed)
    satisfied = np.fromiter((f is TRUE for f in progressed), bool, n)
    falsified = np.fromiter((f is FALSE for f in progressed), bool, n)
    rewards = np.fromiter(map(task_reward, progressed), np.float64, n)
    return rewards, satisfied, falsified


def accepting_reward(accepting: bool, lost: bool, visits_before: int,
                     eventual_discount: float | None = None) -> float:
    """An infinite task's part of the step's reward: -1 on entering the rejecting sink, +1 for
    an accepting transition (``eventual_discount ** visits_before`` with eventual discounting),
    else 0."""
    if lost:
        return FALSIFIED_REWARD
    if not accepting:
        return 0.0
    if eventual_discount is None:
        return ACCEPTING_REWARD
    return ACCEPTING_REWARD * eventual_discount ** visits_before
