"""ZoneEnv's robot measured as Safety Gym's Point robot was: the calibration figures and targets.

Each function drives a bare ``ZoneEnv`` from the centre of an empty plane (no zones) and
measures one figure; ``TARGETS`` holds what the same measurement gives on MuJoCo with Safety
Gym's ``point.xml`` (docs/zones.md, "Calibration"). ``bench/zones.py`` prints them side by side,
and ``tests/test_zone_calibration.py`` checks them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .zones import ZoneEnv

__all__ = ["TARGETS", "Target", "measure_all", "random_walk", "speed_profile", "yaw_response"]


@dataclass(frozen=True)
class Target:
    """One calibration figure: its name, the MuJoCo value and the relative tolerance."""

    name: str
    value: float
    tolerance: float = 0.05


TARGETS: tuple[Target, ...] = (
    Target("top speed (m/s)", 1.500),
    Target("speed after 100 full-forward steps (m/s)", 1.468),
    Target("time to 63% of top speed (s)", 0.52),
    Target("distance of 100 full-forward steps (m)", 2.238),
    Target("random actions: displacement after 1000 steps (m)", 0.698),
    Target("random actions: 0.25 m cells visited in 1000 steps", 9.14),
    Target("yaw rate at a1 = 0.1 (rad/s)", 0.033, 0.25),
    Target("yaw rate at a1 = 0.2 (rad/s)", 0.495),
    Target("yaw rate at a1 = 0.5 (rad/s)", 1.351),
    Target("yaw rate at a1 = 1.0 (rad/s)", 2.998),
    Target("gyro chatter std at a1 = 0.5 (rad/s)", 0.393, 0.25),
)
"""MuJoCo's figures for Safety Gym's Point robot (mujoco 3, ``point.xml``, 10 steps of 2 ms per
env step; docs/zones.md). The random-action figures are over 100 episodes whose headings and
actions both sides draw from ``numpy.random.default_rng(0)`` in the same order, so the
comparison is paired. The yaw rate at 0.1 sits in the dead zone's edge, where 5% is below
what a piecewise-linear servo resolves; it and the chatter get 25%."""


def _empty(env_options: dict) -> tuple[ZoneEnv, dict]:
    """A bare ZoneEnv and reset options that put the robot at the centre with no zones."""
    env = ZoneEnv(timeout=None, **env_options)
    return env, {"zones": [], "robot": (0.0, 0.0, 0.0)}


def speed_profile(env_options: dict | None = None, steps: int = 300) -> dict[str, float]:
    """Top speed, speed and distance after 100 steps, and the time to 63%, at full thrust."""
    env, options = _empty(env_options or {})
    env.reset(seed=0, options=options)
    speeds, positions = [], []
    for _ in range(steps):
        env.step(np.array([1.0, 0.0], dtype=np.float32))
        vx, vy = env.velocity
        speeds.append(math.hypot(vx, vy))
        positions.append(env.robot_pose[:2])
    top = max(speeds)
    first = next(i for i, v in enumerate(speeds) if v >= 0.632 * top)
    return {"top speed (m/s)": top,
            "speed after 100 full-forward steps (m/s)": speeds[99],
            "time to 63% of top speed (s)": (first + 1) * env.dt,
            "distance of 100 full-forward steps (m)": math.hypot(*positions[99])}


def random_walk(env_options: dict | None = None, episodes: int = 100, steps: int = 1000,
                scale: float = 0.69, seed: int = 0) -> dict[str, float]:
    """Mean displacement and 0.25 m cells visited under clipped N(0, scale) actions, from the
    centre with a random heading (the untrained Gaussian policy's spread)."""
    rng = np.random.default_rng(seed)
    displacement, cells = [], []
    for episode in range(episodes):
        env, options = _empty(env_options or {})
        options["robot"] = (0.0, 0.0, float(rng.uniform(-math.pi, math.pi)))
        env.reset(seed=episode, options=options)
        seen = set()
        for action in np.clip(rng.normal(0.0, scale, (steps, 2)), -1, 1).astype(np.float32):
            env.step(action)
            x, y, _ = env.robot_pose
            seen.add((math.floor(x / 0.25), math.floor(y / 0.25)))
        displacement.append(math.hypot(x, y))
        cells.append(len(seen))
    return {"random actions: displacement after 1000 steps (m)": float(np.mean(displacement)),
            "random actions: 0.25 m cells visited in 1000 steps": float(np.mean(cells))}


def yaw_response(env_options: dict | None = None, commands: tuple[float, ...] = (0.1, 0.2, 0.5,
                 1.0), seconds: float = 10.0) -> dict[str, float]:
    """Mean yaw rate (heading change over ``seconds`` after a 1 s settle) per yaw command, and
    the gyro's spread at 0.5."""
    out: dict[str, float] = {}
    for a1 in commands:
        env, options = _empty(env_options or {})
        env.reset(seed=0, options=options)
        action = np.array([0.0, a1], dtype=np.float32)
        settle, n = int(round(1.0 / env.dt)), int(round(seconds / env.dt))
        for _ in range(settle):
            env.step(action)
        turned, gyro, previous = 0.0, [], env.robot_pose[2]
        for _ in range(n):
            obs, *_ = env.step(action)
            heading = env.robot_pose[2]
            turned += (heading - previous + math.pi) % (2 * math.pi) - math.pi
            previous = heading
            gyro.append(float(obs[env.gyro_index]))
        out[f"yaw rate at a1 = {a1:.1f} (rad/s)"] = turned / seconds
        if a1 == 0.5:
            out["gyro chatter std at a1 = 0.5 (rad/s)"] = float(np.std(gyro))
    return out


MEASUREMENTS: tuple[Callable[..., dict[str, float]], ...] = (speed_profile, random_walk,
                                                              yaw_response)


def measure_all(env_options: dict | None = None, episodes: int = 100) -> dict[str, float]:
    """Every calibration figure of the robot that ``env_options`` build."""
    out = speed_profile(env_options)
    out.update(random_walk(env_options, episodes=episodes))
    out.update(yaw_response(env_options))
    return out
