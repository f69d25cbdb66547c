"""Acting on any formula with a sequence policy: plan a reach-avoid sequence, then follow it.

``SequencePlanner`` reads the automaton-tracked env's observation (``automaton={"observe_run":
true}``: the task its LDBA is of and the run's state; for a co-safe task, which runs no
automaton, the progressed formula in ``obs["task"]``), enumerates the state's reach-avoid
sequences (``ltlcore.reach_avoid``), and keeps the one the critic values highest until the
state changes. ``PlanningPolicy`` is the ``seq`` run's policy: on sequence observations
(training) it is the network; on formula observations (evaluation, ``ltlrl play``) it plans,
takes the ε-jump itself where the plan's next step is one (action ``n + i``: the ``i``-th open
jump, ordered as ``AutomatonRun.jump_targets``; on a Box world, such as ZoneEnv, the action's
extra last component, > 0 for the first jump, the only one a Box offers), and lets the network
act otherwise.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from ltlcore.automata.ldba import LDBA
from ltlcore.automata.reach_avoid import (
    ReachAvoid,
    TooManySequences,
    greedy_reach_avoid,
    reach_avoid,
)

from ..envs.automaton import AutomatonRun, task_automaton
from ..envs.sequence import SequenceLayout
from .policy import ActResult, EvalResult

__all__ = ["Plan", "SequencePlanner", "PlanningPolicy", "candidate_sequences"]

LETTERS = "one-hot"  # the sequence observations' letters (and so the planner's automata)
ENUMERATION_CAP = 200  # sequences enumerated per state before the greedy fallback
Critic = Callable[[Any, np.ndarray], np.ndarray]  # (one env observation, sequences) -> values


@dataclass(frozen=True)
class Plan:
    """The sequence chosen for one automaton state: its encoding and, where its next step is
    an ε-step, the env action that takes that jump."""

    key: tuple
    sequence: ReachAvoid | None
    encoded: np.ndarray
    epsilon_action: int | None = None


@functools.lru_cache(maxsize=4096)
def candidate_sequences(ldba: LDBA, state: int, limit: int) -> tuple[ReachAvoid, ...]:
    """The state's reach-avoid sequences, shortest first, at most ``limit``; past
    ``ENUMERATION_CAP`` sequences, the one greedy sequence of ``greedy_reach_avoid``."""
    try:
        found = reach_avoid(ldba, state, max_sequences=ENUMERATION_CAP)
    except TooManySequences:  # a product of many sub-tasks: follow the nearest acceptance
        greedy = greedy_reach_avoid(ldba, state)
        found = [] if greedy is None else [greedy]
    return tuple(found[:limit])


def without_epsilon(seq: ReachAvoid) -> ReachAvoid:
    """The sequence without its ε-steps: for a co-safe task the env judges by progression, so
    the planner's own automaton's jumps need no action (as the training env passes them)."""
    return ReachAvoid(tuple(s for s in seq.prefix if not s.epsilon),
                      tuple(s for s in seq.loop if not s.epsilon))


class SequencePlanner:
    """Per env of a batch, the plan for its current automaton state (re-planned on change).
    Jump ``i`` is the env action ``epsilon_base + i`` for ``i < epsilon_actions`` (None: no
    jump can be taken)."""

    def __init__(self, layout: SequenceLayout, epsilon_base: int | None,
                 epsilon_actions: int, candidates: int = 16) -> None:
        self.layout, self.epsilon_base = layout, epsilon_base
        self.epsilon_actions, self.candidates = epsilon_actions, candidates
        self.plans: list[Plan | None] = []
        self.replans = 0

    def plan(self, obs: Mapping[str, Any], starts: np.ndarray, critic: Critic) -> list[Plan]:
        """The plans for a batch of formula observations; ``starts[i]``: a new episode."""
        n = len(obs["task"])
        if len(self.plans) != n:
            self.plans = [None] * n
        for i in range(n):
            key = self._key(obs, i)
            old = self.plans[i]
            if old is None or old.key != key or bool(starts[i]):
                self.plans[i] = self._choose(key, _row(obs, i), critic)
                self.replans += 1
        return [p for p in self.plans if p is not None]

    @staticmethod
    def _key(obs: Mapping[str, Any], i: int) -> tuple:
        """What the plan depends on: the LDBA's task and state, or the progressed formula."""
        if "automaton_state" not in obs:
            raise ValueError("planning needs the automaton-tracked env's run in the observation "
                             "(automaton={'observe_run': True}); got keys " + str(sorted(obs)))
        state = int(np.asarray(obs["automaton_state"])[i])
        if state >= 0:
            return (obs["automaton_task"][i], state)
        return (obs["task"][i], -1)

    def _choose(self, key: tuple, row: Any, critic: Critic) -> Plan:
        """The candidate the critic values highest (an empty sequence when there is none)."""
        formula, state = key
        infinite = state >= 0
        ldba = task_automaton(formula, LETTERS)
        q = state if infinite else ldba.initial
        options = list(candidate_sequences(ldba, q, self.candidates))
        if infinite:
            options = [s for s in options if self._jump_action(ldba, q, s) is not False]
        else:  # no automaton runs in the env: the jumps are the planner's own, free
            options = [without_epsilon(s) for s in options]
        if not options:
            return Plan(key, None, self.layout.encode((), None, ()))
        atoms = ldba.atoms
        encoded = [self.layout.encode_sequence(s, atoms) for s in options]
        best = int(np.argmax(critic(row, np.stack(encoded)))) if len(options) > 1 else 0
        jump = self._jump_action(ldba, q, options[best]) if infinite else None
        return Plan(key, options[best], encoded[best], None if jump is None else int(jump))

    def _jump_action(self, ldba: LDBA, q: int, seq: ReachAvoid) -> int | None | bool:
        """The env action for the sequence's first step if it is an ε-jump (None: it is not;
        False: the env cannot take it, no such action)."""
        first = seq.steps[0] if seq.steps else None
        if first is None or not first.epsilon:
            return None
        run = AutomatonRun(ldba)
        run.state = q
        i = run.jump_targets().index(first.target)
        if self.epsilon_base is None or i >= self.epsilon_actions:
            return False
        return self.epsilon_base + i


def _row(obs: Mapping[str, Any], i: int) -> Any:
    """Env ``i``'s world observation (None for a world without one)."""
    x = obs.get("obs")
    return None if x is None else np.asarray(x)[i]


class PlanningPolicy(nn.Module):
    """The ``seq`` agent: its actor-critic ``net`` on sequence observations, and planning on
    formula ones (implements ``ltlrl.agents.policy.Policy``)."""

    def __init__(self, net: Any, layout: SequenceLayout, epsilon_actions: int = 4,
                 candidates: int = 16) -> None:
        super().__init__()
        self.net = net
        space = net.action_space
        self.world_actions = int(space.n) if hasattr(space, "n") else None
        if self.world_actions is None:  # a Box: one more component, > 0 takes jump 0
            self.planner = SequencePlanner(layout, 0, 1, candidates)
        else:
            self.planner = SequencePlanner(layout, self.world_actions, epsilon_actions,
                                           candidates)

    # --- acting ---------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: Mapping[str, Any], state: torch.Tensor | None = None,
            done_mask: Any = None, deterministic: bool = False) -> ActResult:
        """The network's actions on sequence observations; else plan first (see module)."""
        if "sequence" in obs:
            return self.net.act(obs, state, done_mask, deterministic)
        n = len(obs["task"])
        starts = np.ones(n, bool) if done_mask is None else np.asarray(done_mask, bool)
        plans = self.planner.plan(obs, starts, self.values)
        seq_obs = {"sequence": np.stack([p.encoded for p in plans])}
        if "obs" in obs:
            seq_obs["obs"] = obs["obs"]
        res = self.net.act(seq_obs, state, done_mask, deterministic)
        actions = np.array(res.actions, copy=True)
        log_probs = np.array(res.log_probs, copy=True)
        jumps = np.array([p.epsilon_action is not None for p in plans])
        log_probs[jumps] = 0.0
        if self.world_actions is None:
            actions = np.concatenate([actions, np.where(jumps, 1.0, -1.0)[:, None]], axis=1)
        else:
            for i, p in enumerate(plans):
                if p.epsilon_action is not None:
                    actions[i] = p.epsilon_action
        return ActResult(actions, log_probs, res.values, res.state)

    def values(self, row: Any, sequences: np.ndarray) -> np.ndarray:
        """The critic's value of one env observation under each candidate sequence."""
        obs: dict[str, Any] = {"sequence": sequences}
        if row is not None:
            obs["obs"] = np.repeat(row[None], len(sequences), axis=0)
        _, value, _ = self.net(obs)
        return value.cpu().numpy()

    # --- the rest of the Policy protocol: the network's ------------------------------------
    def initial_state(self, batch: int) -> torch.Tensor | None:
        return self.net.initial_state(batch)

    def clip_actions(self, actions: np.ndarray) -> np.ndarray:
        """The network's clipping; a Box's appended ε component passes as it is."""
        space = self.net.action_space
        if self.world_actions is None and actions.shape[-1] == space.shape[-1] + 1:
            return np.concatenate([self.net.clip_actions(actions[..., :-1]),
                                   actions[..., -1:]], axis=-1)
        return self.net.clip_actions(actions)

    def evaluate_actions(self, obs: Mapping[str, Any], actions: Any,
                         state: torch.Tensor | None = None, done_mask: Any = None) -> EvalResult:
        return self.net.evaluate_actions(obs, actions, state, done_mask)

    def start_update(self, obs: Mapping[str, Any]) -> None:
        self.net.start_update(obs)

    def clear_cache(self) -> None:
        self.net.clear_cache()

    def parameter_counts(self) -> dict[str, int]:
        return self.net.parameter_counts()

    def forward(self, obs: Mapping[str, Any], state: torch.Tensor | None = None,
                done_mask: Any = None) -> Any:
        """The network's ``(dist, value, state)`` on sequence observations."""
        return self.net(obs, state, done_mask)
