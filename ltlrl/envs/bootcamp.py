"""LTLBootcamp (Definition 4.1 of the paper): a single-state MDP whose action is the proposition
made true, used to pretrain the LTL module. It has no observation of its own."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import UserError
from . import render as draw

LETTERS = tuple("abcdefghijkl")


class LTLBootcamp(gym.Env):
    """The bare single-state world: action ``i`` makes proposition ``i`` true (A = P, no no-op).

    ## Description
    LTLBootcamp (Section 5.1.3) has one state; all that matters is the task, so an LTL module
    pretrained here transfers to the other worlds. ``gym.make("ltlrl/LTLBootcamp-v0")`` wraps
    it in a ``TaskableEnv``.

    ## Action space
    ``Discrete(P)``: action ``i`` makes ``propositions[i]`` (alone) true for the step.

    ## Observation space
    ``Box(0, 1, (0,))``: nothing (``has_observation = False``); the Taskable env observes the
    task only.

    ## Rewards
    Always 0 here; the Taskable env adds +1 / -1 when the task is satisfied / falsified.

    ## Starting state
    The single state, with nothing true.

    ## Episode end
    Never by itself; the Taskable env ends it with the task or after 76 steps.

    ## Arguments
    ``propositions`` (default the 12 letters a..l) and ``render_mode`` (``rgb_array``, ``ansi``).

    ## Example
    >>> import gymnasium as gym, ltlrl.envs
    >>> env = gym.make("ltlrl/LTLBootcamp-v0", tasks="F(a & F b)", propositions="abc")
    >>> obs, info = env.reset(seed=0)
    >>> info["task"], env.step(0)[1], env.step(1)[1:3]
    (parse('F(a & F b)'), 0.0, (1.0, True))
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 4}
    event_letters = "one-hot"
    """At most one proposition is true at a time (the automata of its tasks need no more)."""
    has_observation = False

    def __init__(
        self, propositions: Sequence[str] | str = LETTERS, render_mode: str | None = None
    ) -> None:
        props = tuple(propositions)
        if not props or len(set(props)) != len(props):
            raise UserError(f"propositions must be distinct and non-empty, got {props!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UserError(
                f"unknown render_mode {render_mode!r}; allowed: {self.metadata['render_modes']}"
            )
        self.propositions: tuple[str, ...] = props
        self.render_mode = render_mode
        self.observation_space = spaces.Box(0.0, 1.0, (0,), np.float32)
        self.action_space = spaces.Discrete(len(props))
        self._event_sets = tuple(frozenset((p,)) for p in props) + (frozenset(),)
        self.last = len(props)

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        """Back to the single state; nothing is true yet."""
        if options:
            raise UserError(f"unknown reset options {sorted(options)}; LTLBootcamp takes none "
                             "(the Taskable wrapper takes 'task')")
        super().reset(seed=seed)
        self.last = len(self.propositions)
        return np.zeros((0,), np.float32), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Make proposition ``action`` true."""
        n = len(self.propositions)
        if not isinstance(action, (int, np.integer)) and np.ndim(action) != 0:
            raise ValueError(f"action {action!r} is outside the action space Discrete({n})")
        a = int(action)
        if not 0 <= a < n:
            raise ValueError(
                f"action {action!r} is outside the action space Discrete({n}): "
                f"0..{n - 1} make {self.propositions[0]!r}..{self.propositions[-1]!r} true"
            )
        self.last = a
        return np.zeros((0,), np.float32), 0.0, False, False, {}

    def events(self) -> frozenset[str]:
        """The labelling function ``L(s0, p) = {p}``."""
        return self._event_sets[self.last]

    def event_index(self) -> int:
        """Index of the proposition made true last, or ``len(propositions)`` before any step."""
        return self.last

    def render(self) -> np.ndarray | str | None:
        """The propositions in a row, the one made true last highlighted."""
        if self.render_mode == "ansi":
            return " ".join(
                f"[{p}]" if i == self.last else f" {p} " for i, p in enumerate(self.propositions)
            )
        if self.render_mode == "rgb_array":
            cell = 40
            img, d = draw.grid_canvas(1, len(self.propositions), cell)
            for i, p in enumerate(self.propositions):
                if i == self.last:
                    draw.fill_cell(d, 0, i, cell, draw.COLOURS["yellow"])
                draw.letter_cell(d, 0, i, cell, p)
            return draw.to_array(img)
        return None
