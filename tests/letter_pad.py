"""A one-step world for the sequence tests: action i makes proposition i true."""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

PROPS = ("a", "b", "c", "d", "e")


def letters(*names):
    """A letter set of one-hot letters ('' is the empty letter)."""
    return frozenset(frozenset((n,)) if n else frozenset() for n in names)


class LetterPad(gym.Env):
    """A world whose action i makes proposition i true (action len(PROPS): none)."""

    propositions = PROPS
    event_letters = "one-hot"

    def __init__(self):
        self.observation_space = spaces.Box(0, 1, (2,), np.float32)
        self.action_space = spaces.Discrete(len(PROPS) + 1)
        self._event = frozenset()

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._event = frozenset()
        return np.zeros(2, np.float32), {}

    def step(self, action):
        self._event = frozenset((PROPS[action],)) if action < len(PROPS) else frozenset()
        return np.zeros(2, np.float32), 0.0, False, False, {}

    def events(self):
        return self._event
