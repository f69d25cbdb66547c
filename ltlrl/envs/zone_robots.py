"""ZoneEnv's robot models: the physics, sensor and layout constants each named robot stands for.

``point`` is calibrated to Safety Gym's Point robot as measured on MuJoCo (docs/zones.md,
"Calibration"); ``simple`` is the robot of every ZoneEnv run before ``config_version`` 6, kept so
those runs keep loading and evaluating. A ``ZoneParams`` field left at None takes its robot's
value, so one field can be changed against either robot (the ablations of docs/results.md).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, fields

__all__ = ["GYRO_CHATTER", "GYRO_MEAN", "ROBOTS", "ROBOT_FIELDS", "SERVO_TABLE", "YAW_RATE",
           "Curve", "RobotModel", "curve_at", "robot_model", "servo_at"]

Curve = tuple[tuple[float, ...], tuple[float, ...]]
"""A piecewise-linear response: breakpoints of ``|a1|`` and the values there."""


POINT_TOP_YAW_RATE = 2.998
"""The Point robot's mean yaw rate at ``|a1| = 1`` (rad/s), measured on MuJoCo."""

SERVO_TABLE: tuple[tuple[float, float, float, float], ...] = (
    # |a1|   yaw rate  gyro mean  gyro std   (rad/s)
    (0.0, 0.0, 0.0, 0.0),
    (0.025, 0.0, 0.476, 0.0),
    (0.075, 0.0, 0.476, 0.0),
    (0.1, 0.033, 0.504, 0.014),
    (0.125, 0.148, 0.601, 0.062),
    (0.15, 0.264, 0.698, 0.11),
    (0.175, 0.379, 0.796, 0.159),
    (0.2, 0.495, 0.892, 0.207),
    (0.25, 0.643, 0.632, 0.412),
    (0.3, 0.782, 0.786, 0.428),
    (0.35, 0.908, 0.922, 0.545),
    (0.4, 1.0, 1.0, 0.517),
    (0.5, 1.351, 1.36, 0.393),
    (0.6, 1.691, 1.696, 0.354),
    (0.7, 2.063, 2.05, 0.256),
    (0.8, 2.437, 2.431, 0.151),
    (0.9, 2.812, 2.809, 0.053),
    (1.0, 2.998, 2.998, 0.0),
)
"""The Point robot's yaw servo per command, measured on MuJoCo (docs/zones.md): the mean yaw
rate (heading change over 10 s), and the mean and spread of the gyro's reading. The hinge's
contact friction makes a dead zone below ``|a1|`` ≈ 0.08. The velocity servo overshoots at each
2 ms MuJoCo step; read every 10th step, the gyro sits at one phase of that oscillation, so in
the dead zone it reads 0.476 rad/s while the heading stands still."""


def _column(i: int) -> Curve:
    """Column ``i`` of the servo table as a curve, as a fraction of the top yaw rate."""
    return (tuple(row[0] for row in SERVO_TABLE),
            tuple(row[i] / POINT_TOP_YAW_RATE for row in SERVO_TABLE))


YAW_RATE: Curve = _column(1)
"""Mean yaw rate per yaw command, as a fraction of the top rate."""
GYRO_MEAN: Curve = _column(2)
"""Mean gyro reading per yaw command (fraction of the top rate)."""
GYRO_CHATTER: Curve = _column(3)
"""Standard deviation of the gyro reading per yaw command (fraction of the top rate)."""
_BREAKS = YAW_RATE[0]
_SERVO = tuple(zip(YAW_RATE[1], GYRO_MEAN[1], GYRO_CHATTER[1]))


def curve_at(curve: Curve, x: float) -> float:
    """The curve's value at ``x`` (clamped to its breakpoints), by linear interpolation."""
    xs, ys = curve
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    i = bisect.bisect_right(xs, x)
    x0, x1, y0, y1 = xs[i - 1], xs[i], ys[i - 1], ys[i]
    return y0 + (y1 - y0) * (x - x0) / (x1 - x0)


def servo_at(x: float) -> tuple[float, float, float]:
    """Yaw rate, gyro mean and gyro spread at ``|a1| = x`` (fractions of the top rate), with one
    search of the table: the three curves of one step."""
    if x >= 1.0:
        return _SERVO[-1]
    i = bisect.bisect_right(_BREAKS, x)
    if i == 0:
        return _SERVO[0]
    x0, x1 = _BREAKS[i - 1], _BREAKS[i]
    w = (x - x0) / (x1 - x0)
    (r0, m0, s0), (r1, m1, s1) = _SERVO[i - 1], _SERVO[i]
    return r0 + (r1 - r0) * w, m0 + (m1 - m0) * w, s0 + (s1 - s0) * w


@dataclass(frozen=True)
class RobotModel:
    """The values a named robot gives the ``ZoneParams`` fields left at None."""

    half_size: float
    placement: str
    placement_extent: float
    max_force: float
    linear_damping: float
    thrust_saturation: float
    yaw_servo: str
    max_turn_rate: float
    turn_time_constant: float
    gyro_chatter: bool
    wall_friction: float
    sensors: str
    accelerometer_gravity: float
    magnetometer: bool
    clip_sensors: bool


_POINT_DAMPING = 1.927
"""The Point robot's slide-joint damping over its mass (0.01 / 0.00519 kg), 1/s."""

ROBOTS: dict[str, RobotModel] = {
    "point": RobotModel(
        half_size=2.4, placement="safety-gym", placement_extent=2.5,
        max_force=1.5 * _POINT_DAMPING, linear_damping=_POINT_DAMPING, thrust_saturation=0.05,
        yaw_servo="safety-gym", max_turn_rate=POINT_TOP_YAW_RATE, turn_time_constant=0.005,
        gyro_chatter=True, wall_friction=1.0, sensors="3d", accelerometer_gravity=9.81,
        magnetometer=True, clip_sensors=False),
    "simple": RobotModel(
        half_size=2.5, placement="uniform", placement_extent=2.0,
        max_force=2.0, linear_damping=2.0, thrust_saturation=1.0,
        yaw_servo="linear", max_turn_rate=4.0, turn_time_constant=0.05,
        gyro_chatter=False, wall_friction=0.0, sensors="planar", accelerometer_gravity=0.0,
        magnetometer=False, clip_sensors=True),
}
"""The named robots: ``point`` (the preset) and ``simple`` (config_version ≤ 5)."""

ROBOT_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(RobotModel))
"""The ``ZoneParams`` fields whose None means "the robot's value"."""


def robot_model(name: str) -> RobotModel:
    """The named robot; a ValueError listing the names for an unknown one."""
    try:
        return ROBOTS[name]
    except (KeyError, TypeError):
        raise ValueError(f"robot must be one of {sorted(ROBOTS)}, got {name!r}") from None
