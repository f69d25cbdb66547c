"""The calibration targets of docs/zones.md, measured on Safety Gym's Point robot in MuJoCo.

Not part of the project's environment: run it in a scratch venv with the ``mujoco`` wheel and
numpy, on Safety Gym's ``safety_gym/xmls/point.xml`` (not shipped here):

    python3 -m venv /tmp/mj && /tmp/mj/bin/pip install mujoco numpy
    /tmp/mj/bin/python bench/zones_mujoco.py path/to/point.xml

Each env step is 10 MuJoCo steps of 2 ms, from the centre of the empty plane, as
``ltlrl/envs/zone_calibration.py`` measures the pymunk robot; the random-action figures draw
their headings and actions from ``numpy.random.default_rng(0)`` in the same order, so the two
are paired. It also prints the yaw servo's table (``SERVO_TABLE`` in zone_robots.py).
"""

from __future__ import annotations

import sys

import mujoco
import numpy as np

STEPS_PER_ACTION = 10
COMMANDS = (0.0, 0.025, 0.05, 0.075, 0.1, 0.125, 0.15, 0.175, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5,
            0.6, 0.7, 0.8, 0.9, 1.0)


def step(model, data, action) -> None:
    """One env step: the action held for 10 MuJoCo steps."""
    data.ctrl[:] = action
    for _ in range(STEPS_PER_ACTION):
        mujoco.mj_step(model, data)


def speed_profile(model, data) -> None:
    """Top speed, speed and distance after 100 full-forward steps, time to 63%."""
    mujoco.mj_resetData(model, data)
    speeds, positions = [], []
    for _ in range(300):
        step(model, data, [1.0, 0.0])
        speeds.append(float(np.hypot(*data.qvel[:2])))
        positions.append(data.qpos[:2].copy())
    top = max(speeds)
    first = next(i for i, v in enumerate(speeds) if v >= 0.632 * top)
    print(f"top speed (m/s)                          {top:.3f}")
    print(f"speed after 100 full-forward steps (m/s) {speeds[99]:.3f}")
    print(f"time to 63% of top speed (s)             {(first + 1) * 0.02:.2f}")
    print(f"distance of 100 full-forward steps (m)   {np.hypot(*positions[99]):.3f}")


def random_walk(model, data, episodes: int = 100) -> None:
    """Displacement and 0.25 m cells visited under clipped N(0, 0.69) actions."""
    rng = np.random.default_rng(0)
    displacement, cells = [], []
    for _ in range(episodes):
        mujoco.mj_resetData(model, data)
        data.qpos[2] = rng.uniform(-np.pi, np.pi)
        seen = set()
        for action in np.clip(rng.normal(0.0, 0.69, (1000, 2)), -1, 1):
            step(model, data, action)
            seen.add((int(np.floor(data.qpos[0] / 0.25)), int(np.floor(data.qpos[1] / 0.25))))
        displacement.append(float(np.hypot(*data.qpos[:2])))
        cells.append(len(seen))
    print(f"random actions: displacement (m)         {np.mean(displacement):.3f}")
    print(f"random actions: cells visited            {np.mean(cells):.2f}")


def servo_table(model, data) -> None:
    """Per yaw command: the mean yaw rate (heading over 10 s after 1 s), and the gyro's mean
    and spread (its z reading at each env step)."""
    print("|a1|   yaw rate  gyro mean  gyro std")
    for a1 in COMMANDS:
        mujoco.mj_resetData(model, data)
        gyro = []
        for t in range(550):
            step(model, data, [0.0, a1])
            if t == 49:
                start = float(data.qpos[2])
            if t >= 50:
                gyro.append(float(data.sensordata[8]))
        rate = (float(data.qpos[2]) - start) / 10.0
        print(f"{a1:<6} {rate:8.3f}  {np.mean(gyro):9.3f}  {np.std(gyro):8.3f}")


def main() -> None:
    """Print every target for the ``point.xml`` given on the command line."""
    if len(sys.argv) != 2:
        sys.exit("usage: zones_mujoco.py path/to/point.xml")
    model = mujoco.MjModel.from_xml_path(sys.argv[1])
    data = mujoco.MjData(model)
    speed_profile(model, data)
    random_walk(model, data)
    servo_table(model, data)


if __name__ == "__main__":
    main()
