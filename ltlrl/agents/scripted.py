"""A hand-written ZoneEnv policy: steer to a zone that advances the task, around falsifying ones.

``ltlrl render zones --policy scripted`` films it, and the tests use it to check that ZoneEnv's
tasks can be solved at all; ``random_policy`` is the other choice of that command.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["target_colours", "steer", "scripted_policy", "random_policy"]


def target_colours(formula: Any, propositions: tuple[str, ...]) -> tuple[list[str], set[str]]:
    """Colours worth visiting next (best first) and colours to avoid, by one-step progression."""
    from ltlcore import FALSE, TRUE, progress
    good: list[tuple[int, str]] = []
    bad: set[str] = set()
    for colour in propositions:
        nxt = progress(formula, frozenset((colour,)))
        if nxt is FALSE:
            bad.add(colour)
        elif nxt is TRUE:
            good.append((0, colour))
        elif nxt is not formula:
            good.append((nxt.size, colour))
    good.sort()
    return [c for s, c in good if s == good[0][0]] if good else [], bad


def steer(env: Any, goal: tuple[float, float] | None, avoid: list[tuple[float, float]],
          rng: np.random.Generator) -> np.ndarray:
    """A (force, turn) action that heads for ``goal`` while pushing away from zones in ``avoid``."""
    x, y, heading = env.robot_pose
    if goal is None:
        dx, dy = (
            math.cos(heading) + 0.3 * rng.standard_normal(),
            math.sin(heading) + 0.3 * rng.standard_normal(),
        )
    else:
        dx, dy = goal[0] - x, goal[1] - y
        norm = math.hypot(dx, dy) or 1.0
        dx, dy = dx / norm, dy / norm
    margin = env.zone_radius + env.robot_radius + 0.35
    for ax, ay in avoid:
        ox, oy = x - ax, y - ay
        d = math.hypot(ox, oy) or 1e-6
        if d < margin:
            push = 2.5 * (margin - d) / margin
            dx, dy = dx + push * ox / d, dy + push * oy / d
    lim = env.half_size - 0.3
    dx += 1.5 * max(0.0, -lim - x) - 1.5 * max(0.0, x - lim)  # keep off the walls
    dy += 1.5 * max(0.0, -lim - y) - 1.5 * max(0.0, y - lim)
    error = (math.atan2(dy, dx) - heading + math.pi) % (2 * math.pi) - math.pi
    turn = max(-1.0, min(1.0, 2.0 * error))
    forward = max(-0.2, math.cos(error)) * (0.6 if goal is None else 1.0)
    return np.array([forward, turn], dtype=np.float32)


def scripted_policy(
    env: Any, propositions: tuple[str, ...], seed: int
) -> Callable[[Any], np.ndarray]:
    """Steer to the nearest zone of a colour that advances the task, avoiding falsifying ones."""
    rng = np.random.default_rng(seed)
    bare = env.unwrapped

    def act(progressed: Any) -> np.ndarray:
        wanted, bad = target_colours(progressed, propositions)
        x, y, _ = bare.robot_pose
        goals = [(zx, zy) for zx, zy, c in bare.zones if c in wanted]
        goal = min(goals, key=lambda g: (g[0] - x) ** 2 + (g[1] - y) ** 2) if goals else None
        avoid = [(zx, zy) for zx, zy, c in bare.zones if c in bad]
        return steer(bare, goal, avoid, rng)

    return act


def random_policy(env: Any, seed: int) -> Callable[[Any], np.ndarray]:
    """Uniform random actions from the env's action space, seeded."""
    env.action_space.seed(seed)
    return lambda progressed: env.action_space.sample()
