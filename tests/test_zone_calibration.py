"""The point robot moves as Safety Gym's Point robot does on MuJoCo; the simple robot does not."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from ltlrl.envs.sequence import SEQUENCE_OPTIONS
from ltlrl.envs.zone_calibration import TARGETS, measure_all
from ltlrl.envs.zones import ZoneEnv
from ltlrl.training.config import TrainConfig


@pytest.fixture(scope="module")
def figures() -> dict[str, dict[str, float]]:
    """Every calibration figure of both robots (100 random-action episodes, as the targets)."""
    return {robot: measure_all({"robot": robot}) for robot in ("point", "simple")}


@pytest.mark.parametrize("target", TARGETS, ids=lambda t: t.name)
def test_the_point_robot_meets_each_calibration_target(figures, target):
    assert figures["point"][target.name] == pytest.approx(target.value, rel=target.tolerance)


# the simple robot misses every target but the velocity time constant (0.50 s against 0.52 s)
MISSED_BY_SIMPLE = [t for t in TARGETS if not t.name.startswith("time to 63%")]


@pytest.mark.parametrize("target", MISSED_BY_SIMPLE, ids=lambda t: t.name)
def test_the_simple_robot_misses_the_calibration_targets(figures, target):
    assert figures["simple"][target.name] != pytest.approx(target.value, rel=target.tolerance)


def test_thrust_saturates_at_five_hundredths():
    def speed(a0: float) -> float:
        env = ZoneEnv(timeout=None)
        env.reset(seed=0, options={"zones": [], "robot": (0.0, 0.0, 0.0)})
        for _ in range(100):  # 2 s: the robot stops short of the wall 2.3 m away
            env.step(np.array([a0, 0.0], dtype=np.float32))
        return math.hypot(*env.velocity)
    full = speed(1.0)
    assert full == pytest.approx(1.48, rel=0.02) and speed(0.05) == pytest.approx(full)
    assert speed(0.02) == pytest.approx(0.4 * speed(1.0), rel=0.02)  # proportional below


def test_the_gyro_reads_the_servo_chatter_in_the_dead_zone():
    env = ZoneEnv(timeout=None)
    env.reset(seed=0, options={"zones": [], "robot": (0.0, 0.0, 0.0)})
    readings = [env.step(np.array([0.0, -0.05], dtype=np.float32))[0][env.gyro_index]
                for _ in range(100)]
    assert env.robot_pose[2] == pytest.approx(0.0, abs=1e-9)  # the heading stands still
    assert np.allclose(readings, -0.476, atol=1e-5)  # but the gyro reads MuJoCo's offset


def test_walls_stop_the_robot_at_the_point_robots_arena_with_friction():
    env = ZoneEnv(timeout=None)
    env.reset(seed=0, options={"zones": [], "robot": (0.0, 0.0, 0.3)})
    for _ in range(400):
        env.step(np.array([1.0, 0.0], dtype=np.float32))
    x, y, _ = env.robot_pose
    assert x == pytest.approx(2.3, abs=0.01)  # walls' inner faces at ±2.4, radius 0.1
    slid_with_friction = y
    env = ZoneEnv(timeout=None, wall_friction=0.0)
    env.reset(seed=0, options={"zones": [], "robot": (0.0, 0.0, 0.3)})
    for _ in range(400):
        env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert env.robot_pose[1] > slid_with_friction + 0.1  # friction slows the slide along it


@pytest.mark.parametrize("seed", range(5))
def test_placement_puts_the_robot_in_2_1_and_zones_in_1_95(seed):
    env = ZoneEnv()
    env.reset(seed=seed)
    x, y, _ = env.robot_pose
    assert max(abs(x), abs(y)) <= 2.1
    assert all(max(abs(zx), abs(zy)) <= 1.95 for zx, zy, _ in env.zones)


ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("config", sorted((ROOT / "results").glob("*/zones-*/config.json")),
                         ids=lambda p: f"{p.parent.parent.name}/{p.parent.name}")
def test_committed_zone_runs_keep_the_robot_they_were_trained_with(config):
    cfg = TrainConfig.from_dict(json.loads(config.read_text()))
    world = {k: v for k, v in cfg.env_kwargs.items()   # a seq run's curriculum is not the world's
             if k not in SEQUENCE_OPTIONS or k == "timeout"}
    robot = world.get("robot") or ("simple" if cfg.config_version < 6 else "point")
    env = ZoneEnv(**world)
    assert env.params.robot == robot
    p = env.params
    sensors = 5 if p.sensors == "planar" else 9 + (3 if p.magnetometer else 0)
    assert env.observation_space.shape == (4 * 16 + sensors,)
    assert robot == "point" or sensors == 5  # the simple robot only ever had planar sensors


def test_the_local_figure_5_trials_stay_done_under_the_experiment_file(capsys):
    from ltlrl.cli import main
    main(["sweep", str(ROOT / "experiments" / "fig5.toml"), "--scale", "local", "--status",
          "--root", str(ROOT)])
    out = capsys.readouterr().out
    done = {line.split()[0] for line in out.splitlines() if " done " in f"{line} "}
    assert {"zones-avoidance-gnn-s1", "zones-avoidance-gnn-s2", "zones-avoidance-gnn-pre-s1",
            "zones-avoidance-myopic-s1"} <= done
