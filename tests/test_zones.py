"""ZoneEnv (pymunk world), its pictures, and the ``ltlrl render zones`` command."""

from __future__ import annotations

import dataclasses
import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from ltlcore import TRUE, Always, And, Atom, Eventually, Not, Until
from ltlrl.envs.render import colour_rgb
from ltlrl.envs.zones import DEFAULT_COLOURS, ZoneEnv, ZoneParams, labeller
from ltlrl.errors import UserError

BLUE, GREEN, YELLOW, MAGENTA = (Atom(c) for c in DEFAULT_COLOURS)
N_SENSORS = 12  # the point robot: accelerometer, velocimeter, gyro, magnetometer, 3 axes each
N_OBS = 4 * 16 + N_SENSORS


def rollout(env: ZoneEnv, seed: int, steps: int) -> list[np.ndarray]:
    """Observations of a seeded episode under seeded random actions."""
    obs, _ = env.reset(seed=seed)
    actions = np.random.default_rng(seed).uniform(-1, 1, (steps, 2)).astype(np.float32)
    out = [obs]
    for a in actions:
        obs, *_ = env.step(a)
        out.append(obs)
    return out


# ---------------------------------------------------------------------- spaces and checker


TEST_ID = "ltlrl-tests/ZoneEnvBare-v0"
if TEST_ID not in gym.registry:  # a spec lets check_env also try the other render modes
    gym.register(TEST_ID, entry_point=ZoneEnv)


@pytest.mark.parametrize("mode", [None, "rgb_array", "ansi"])
def test_passes_gymnasium_check_env(mode):
    env = gym.make(TEST_ID, render_mode=mode, render_size=96, disable_env_checker=True).unwrapped
    assert isinstance(env, ZoneEnv) and env.spec is not None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # check_env reports problems as warnings
        check_env(env, skip_render_check=False)


def test_spaces_and_propositions():
    env = ZoneEnv()
    assert env.propositions == ("blue", "green", "yellow", "magenta")
    assert env.observation_space.shape == (N_OBS,) and env.observation_space.dtype == np.float32
    assert env.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and obs.shape == (N_OBS,) and info == {}
    assert np.all(obs[:64] >= 0) and np.all(obs[:64] <= 1) and obs[:64].max() > 0
    heading = env.robot_pose[2]  # at rest at reset: only gravity and the magnetic field read
    expected = [0, 0, 9.81, 0, 0, 0, 0, 0, 0, -0.5 * math.sin(heading), -0.5 * math.cos(heading), 0]
    assert obs[64:] == pytest.approx(expected, abs=1e-6)
    simple = ZoneEnv(robot="simple")
    obs, _ = simple.reset(seed=3)
    assert obs.shape == (4 * 16 + 5,) and np.all(obs[64:] == 0)


def test_configurable_colours_zone_count_and_bins():
    env = ZoneEnv(colours=("red", "cyan", "orange"), zones_per_colour=3, lidar_bins=8)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3 * 8 + N_SENSORS,)
    assert sorted(c for *_, c in env.zones) == sorted(["red", "cyan", "orange"] * 3)


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"colours": ()}, "colours"),
        ({"colours": ("a", "a")}, "distinct"),
        ({"colours": "blue"}, "string"),
        ({"zones_per_colour": 0}, "zones_per_colour"),
        ({"zone_radius": -1.0}, "zone_radius"),
        ({"render_mode": "human"}, "render_mode"),
        ({"timeout": 0}, "timeout"),
        ({"placement_extent": 3.0}, "placement_extent"),
        ({"substeps": 0}, "substeps"),
    ],
)
def test_bad_configuration_is_a_clear_error(kwargs, word):
    with pytest.raises(ValueError, match=word):
        ZoneEnv(**kwargs)


# the keyword defaults of ZoneEnv before ZoneParams (commit 17e6d4c), copied from its signature
OLD_DEFAULTS = {
    "colours": DEFAULT_COLOURS, "zones_per_colour": 2, "zone_radius": 0.25, "zone_keepout": 0.55,
    "robot_keepout": 0.4, "robot_radius": 0.1, "half_size": 2.5, "placement_extent": 2.0,
    "lidar_bins": 16, "lidar_max_dist": None, "lidar_exp_gain": 1.0, "lidar_alias": True,
    "robot_mass": 1.0, "max_force": 2.0, "linear_damping": 2.0, "max_turn_rate": 4.0,
    "turn_time_constant": 0.05, "substeps": 2, "substep_dt": 0.01, "timeout": 1000,
    "render_size": 384,
}


def test_the_simple_robot_has_the_old_keyword_defaults():
    simple = dataclasses.asdict(ZoneParams(robot="simple"))
    assert {k: v for k, v in simple.items() if k in OLD_DEFAULTS} == OLD_DEFAULTS
    env = ZoneEnv(robot="simple")
    assert env.params == ZoneParams(robot="simple") and env.propositions == DEFAULT_COLOURS
    assert all(getattr(env, k) == v for k, v in OLD_DEFAULTS.items() if k != "colours")


def test_the_default_robot_is_the_calibrated_point_robot():
    p = ZoneParams()
    assert p.robot == "point" and p.sensors == "3d" and p.placement == "safety-gym"
    assert p.half_size == 2.4 and p.thrust_saturation == 0.05 and p.wall_friction == 1.0
    assert ZoneParams(max_force=3.0).max_force == 3.0  # a field set by hand wins over the robot's


def test_naming_another_robot_resets_the_fields_the_base_took_from_its_robot():
    base = ZoneParams(lidar_bins=8, max_force=3.0)
    simple = ZoneParams.from_options({"robot": "simple"}, base)
    assert simple.lidar_bins == 8 and simple.max_force == 3.0  # set by hand: kept
    assert simple.half_size == 2.5 and simple.sensors == "planar" and simple.wall_friction == 0.0
    assert ZoneParams.from_options({"robot": "point"}, simple) == dataclasses.replace(
        base, lidar_bins=8)
    with pytest.raises(UserError, match="robot must be one of.*'point'.*'wheeled'"):
        ZoneParams(robot="wheeled")
    with pytest.raises(UserError, match="sensors must be one of"):
        ZoneParams(sensors="2d")


@pytest.mark.parametrize(
    "field, value",
    [("zone_radius", -1.0), ("half_size", math.inf), ("lidar_bins", 0), ("substeps", 1.5),
     ("timeout", 0), ("render_size", "big"), ("colours", ("a", "a")), ("lidar_max_dist", 0.0)],
)
def test_a_bad_zone_param_is_an_error_naming_the_field_and_value(field, value):
    with pytest.raises(UserError, match=rf"{field}.*{re.escape(repr(value))}"):
        ZoneParams(**{field: value})
    with pytest.raises(UserError, match=field):  # the keyword option goes through ZoneParams
        ZoneEnv(**{field: value})


def test_zone_params_store_checked_values():
    p = ZoneParams(colours=["red", "cyan"], zone_radius=1, render_size=200.0, lidar_alias=0)
    assert p.colours == ("red", "cyan") and p.zone_radius == 1.0
    assert type(p.zone_radius) is float and type(p.render_size) is int and p.lidar_alias is False
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.zone_radius = 2.0
    assert p == ZoneParams(colours=("red", "cyan"), zone_radius=1.0, render_size=200,
                           lidar_alias=False)


def test_unknown_zone_option_lists_the_allowed_ones():
    import ltlrl.envs  # noqa: F401 - registers the ids
    with pytest.raises(UserError, match=r"\['zone_radiu'\] for ZoneEnv; allowed: .*'lidar_bins'"):
        ZoneEnv(zone_radiu=0.3)
    with pytest.raises(UserError, match=r"for ltlrl/ZoneEnv-v0; allowed: .*'task_observation'"):
        gym.make("ltlrl/ZoneEnv-v0", zone_radiu=0.3)
    with pytest.raises(UserError, match="params must be a ZoneParams"):
        ZoneEnv(params={"zone_radius": 0.3})


def test_keyword_options_replace_fields_of_params():
    env = ZoneEnv(ZoneParams(lidar_bins=8, zone_radius=0.3), lidar_bins=4)
    assert env.params == ZoneParams(lidar_bins=4, zone_radius=0.3)
    assert env.observation_space.shape == (4 * 4 + N_SENSORS,) and env.zone_radius == 0.3


@pytest.mark.parametrize("env_id", ["ltlrl/ZoneEnv-bare-v0", "ltlrl/ZoneEnv-v0"])
def test_gym_make_with_keywords_equals_zone_params(env_id):
    import ltlrl.envs  # noqa: F401 - registers the ids
    options = {"lidar_bins": 8, "zone_radius": 0.3, "max_force": 3.0}
    by_keyword = gym.make(env_id, **options)
    by_params = gym.make(env_id, params=ZoneParams(**options))
    assert by_keyword.unwrapped.params == by_params.unwrapped.params == ZoneParams(**options)
    if env_id.endswith("bare-v0"):
        direct = ZoneEnv(params=ZoneParams(**options))
        assert all(np.array_equal(x, y) for x, y in zip(rollout(direct, 3, 50),
                                                         rollout(by_keyword.unwrapped, 3, 50)))
    first = [env.reset(seed=3)[0] for env in (by_keyword, by_params)]
    if isinstance(first[0], dict):
        assert first[0]["task"] == first[1]["task"]
        first = [obs["obs"] for obs in first]
    assert first[0].shape == (4 * 8 + N_SENSORS,) and np.array_equal(first[0], first[1])


def test_infeasible_layout_is_a_clear_error():
    env = ZoneEnv(zones_per_colour=20)
    with pytest.raises(ValueError, match="could not place"):
        env.reset(seed=0)


def test_bad_actions_and_use_before_reset():
    env = ZoneEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    env.reset(seed=0)
    with pytest.raises(ValueError, match="2 components"):
        env.step([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        env.step([math.nan, 0.0])


# ---------------------------------------------------------------------- layout and determinism


@pytest.mark.parametrize("seed", range(20))
def test_layout_is_random_non_overlapping_and_inside(seed):
    env = ZoneEnv()
    env.reset(seed=seed)
    zones = env.zones
    assert len(zones) == 8 and sorted(c for *_, c in zones) == sorted(DEFAULT_COLOURS * 2)
    for i, (x, y, _) in enumerate(zones):
        assert abs(x) <= 2.0 and abs(y) <= 2.0
        for x2, y2, _ in zones[i + 1:]:
            assert math.hypot(x - x2, y - y2) >= 2 * 0.55
    rx, ry, heading = env.robot_pose
    assert all(math.hypot(rx - x, ry - y) >= 0.55 + 0.4 for x, y, _ in zones)
    assert -math.pi <= heading <= math.pi


def test_same_seed_same_observations_other_seed_differs():
    a = rollout(ZoneEnv(), seed=7, steps=300)
    b = rollout(ZoneEnv(), seed=7, steps=300)
    c = rollout(ZoneEnv(), seed=8, steps=300)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], c[0])


def test_reset_without_seed_continues_the_stream_reproducibly():
    def layouts(env):
        env.reset(seed=11)
        seen = [env.zones]
        for _ in range(3):
            env.reset()
            seen.append(env.zones)
        return seen
    first, second = layouts(ZoneEnv()), layouts(ZoneEnv())
    assert first == second and len(set(first)) == 4


# ---------------------------------------------------------------------- events and sensors


def test_events_are_the_colour_of_the_zone_under_the_robot():
    env = ZoneEnv()
    zones = [(1.0, 1.0, "green"), (-1.0, -1.0, "blue")]
    env.reset(seed=0, options={"zones": zones, "robot": (1.1, 1.0, 0.0)})
    assert env.events() == frozenset({"green"}) and labeller(env, None) == {"green"}
    env.reset(seed=0, options={"zones": zones, "robot": (1.0 + 0.26, 1.0, 0.0)})
    assert env.events() == frozenset()
    env.reset(seed=0, options={"zones": zones, "robot": (-1.0, -1.2, 0.0)})
    assert env.events() == frozenset({"blue"})


def test_driving_into_a_zone_raises_its_event():
    env = ZoneEnv()
    env.reset(seed=0, options={"zones": [(1.0, 0.0, "yellow")], "robot": (0.0, 0.0, 0.0)})
    seen = set()
    for _ in range(200):
        env.step([1.0, 0.0])
        seen |= env.events()
    assert seen == {"yellow"}


def test_lidar_bins_are_relative_to_heading_with_exponential_decay():
    env = ZoneEnv(lidar_alias=False)
    obs, _ = env.reset(seed=0, options={"zones": [(1.5, 0.0, "green")], "robot": (0.0, 0.0, 0.0)})
    green = obs[16:32]
    # straight ahead: the boundary between bin 15 and bin 0 (angle 0 falls in bin 0)
    assert green[0] == pytest.approx(math.exp(-1.5), rel=1e-6) and np.count_nonzero(green) == 1
    assert np.count_nonzero(obs[:16]) == 0 and np.count_nonzero(obs[32:64]) == 0
    obs, _ = env.reset(seed=0, options={"zones": [(0.0, 1.0, "green")], "robot": (0.0, 0.0, 0.1)})
    # zone at +90° in the world, heading 0.1 rad: relative angle ~84°, bin 3 of 16 (22.5° each)
    assert int(np.argmax(obs[16:32])) == 3 and obs[16 + 3] == pytest.approx(
        math.exp(-1.0), rel=1e-6
    )


def test_lidar_nearer_zone_gives_larger_value_and_aliasing_spreads():
    env = ZoneEnv()
    near, _ = env.reset(seed=0, options={"zones": [(0.8, 0.3, "blue")], "robot": (0.0, 0.0, 0.0)})
    far, _ = env.reset(seed=0, options={"zones": [(1.6, 0.6, "blue")], "robot": (0.0, 0.0, 0.0)})
    assert near[:16].max() > far[:16].max() > 0
    assert np.count_nonzero(near[:16]) == 3  # main bin plus both neighbours
    linear = ZoneEnv(lidar_max_dist=1.0)
    obs, _ = linear.reset(seed=0, options={"zones": [(1.6, 0.6, "blue")], "robot": (0.0, 0.0, 0.0)})
    assert np.count_nonzero(obs[:16]) == 0  # beyond lidar_max_dist


@pytest.mark.parametrize("robot", ["point", "simple"])
def test_forward_action_accelerates_along_heading_and_sensors_report_it(robot):
    env = ZoneEnv(robot=robot)
    env.reset(seed=0, options={"zones": [], "robot": (0.0, 0.0, math.pi / 2)})
    gyro = env.gyro_index
    sensors = 64  # accelerometer forward, left; (gravity;) velocimeter forward, left
    v_fwd = sensors + (3 if robot == "point" else 2)
    obs, *_ = env.step([1.0, 0.0])
    assert obs[sensors] > 0 and abs(obs[sensors + 1]) < 1e-4  # forward acceleration, no sideways
    for _ in range(100):
        obs, *_ = env.step([1.0, 0.0])
    x, y, heading = env.robot_pose
    assert y > 0.8 and abs(x) < 1e-6 and heading == pytest.approx(math.pi / 2)
    assert obs[v_fwd] == pytest.approx(
        env.max_force / env.robot_mass / env.linear_damping, rel=0.05
    )  # terminal speed
    obs, *_ = env.step([0.0, 1.0])
    assert obs[gyro] > 0  # gyro: turning left
    for _ in range(20):
        env.step([0.0, -1.0])
    assert env.robot_pose[2] < math.pi / 2


def test_walls_keep_the_robot_inside():
    env = ZoneEnv()
    env.reset(seed=0, options={"zones": [], "robot": (0.0, 0.0, 0.3)})
    for _ in range(600):
        env.step([1.0, 0.0])
    x, y, _ = env.robot_pose
    limit = env.half_size - env.robot_radius + 0.005
    assert abs(x) <= limit and abs(y) <= limit and x > 2.3


def test_timeout_truncates_and_default_is_1000():
    assert ZoneEnv().timeout == 1000
    env = ZoneEnv(timeout=5)
    env.reset(seed=0)
    flags = [env.step([0.0, 0.0])[3] for _ in range(5)]
    assert flags == [False] * 4 + [True]
    env = ZoneEnv(timeout=None)
    env.reset(seed=0)
    assert not any(env.step([0.0, 0.0])[3] for _ in range(1200))


# ---------------------------------------------------------------------- pictures


def test_rgb_picture_shows_zones_robot_and_caption():
    env = ZoneEnv(render_mode="rgb_array", render_size=200)
    env.reset(
        seed=0,
        options={"zones": [(1.0, 1.0, "blue"), (-1.0, 1.0, "yellow")], "robot": (0.0, -1.0, 0.0)},
    )
    plain = env.render()
    env.set_caption("F blue & F yellow")
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape[1] == 200 and frame.shape[2] == 3
    scale = 200 / 5.0
    assert tuple(frame[int((2.5 - 1.0) * scale), int((2.5 + 1.0) * scale)]) == colour_rgb("blue", 0)
    assert tuple(frame[int((2.5 - 1.0) * scale), int((2.5 - 1.0) * scale)]) == colour_rgb(
        "yellow", 2
    )
    robot = frame[
        int(3.5 * scale) - 2 : int(3.5 * scale) + 3, int(2.5 * scale) - 2 : int(2.5 * scale) + 3
    ]
    assert (robot[..., 0] > 150).any() and (robot[..., 2] < 100).any()
    assert frame.shape[0] > plain.shape[0] and frame[200:].min() < 100  # caption text drawn
    env.set_caption("G (" * 60 + "blue" + ")" * 60)
    assert env.render().shape == frame.shape  # long captions are cut: constant frame size


def test_ansi_map_shows_zones_robot_and_caption():
    env = ZoneEnv(render_mode="ansi")
    env.reset(seed=0, options={"zones": [(1.0, 1.0, "magenta")], "robot": (-1.0, 0.0, math.pi)})
    env.set_caption("F magenta")
    text = env.render()
    assert "m" in text and "<" in text and "task: F magenta" in text and "m=magenta" in text
    assert text.splitlines()[0] == "#" * 43


def test_render_without_mode_returns_none():
    env = ZoneEnv()
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert env.render() is None


# ---------------------------------------------------------------------- vectorisation and wrapping


@pytest.mark.parametrize("vector_cls", [gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv])
def test_runs_under_gymnasium_vector_reproducibly(vector_cls):
    def run():
        envs = vector_cls([lambda: ZoneEnv(timeout=30) for _ in range(2)])
        try:
            obs, _ = envs.reset(seed=[1, 2])
            envs.action_space.seed(5)
            seen = [obs]
            for _ in range(40):
                obs, reward, terminated, truncated, _ = envs.step(envs.action_space.sample())
                seen.append(obs)
            return np.stack(seen)
        finally:
            envs.close()
    first = run()
    assert first.shape == (41, 2, N_OBS) and first.dtype == np.float32
    assert not np.array_equal(first[0, 0], first[0, 1])
    assert np.array_equal(first, run())


def test_taskable_wrapper_progresses_zone_events():
    from ltlcore.tasks import FixedTasks
    from ltlrl.envs.taskable import TaskableEnv
    task = And(Eventually(BLUE), Always(Not(YELLOW)))
    env = TaskableEnv(ZoneEnv(), labeller, FixedTasks([task], DEFAULT_COLOURS), max_steps=300)
    env.reset(seed=0, options={"zones": [(1.0, 0.0, "blue")], "robot": (0.0, 0.0, 0.0)})
    for _ in range(300):
        _, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0], np.float32))
        if terminated or truncated:
            break
    assert not terminated and info["progressed"] is simplified_always_not_yellow()


def simplified_always_not_yellow():
    from ltlcore import progress
    return progress(Always(Not(YELLOW)), frozenset())


def test_registered_id_builds_zone_env():
    import ltlrl.envs  # noqa: F401 - registers the ids
    env = gym.make("ltlrl/ZoneEnv-v0")
    assert isinstance(env.unwrapped, ZoneEnv)
    obs, info = env.reset(seed=0)
    assert obs["obs"].shape == (N_OBS,) and "task" in info


# ---------------------------------------------------------------------- the render command


def test_scripted_policy_solves_sequence_and_avoidance_tasks():
    from ltlrl.agents import scripted
    from ltlrl.commands import render

    tasks = [
        Eventually(And(BLUE, Eventually(GREEN))),
        Until(Not(YELLOW), And(MAGENTA, Eventually(BLUE))),
    ]
    for task in tasks:
        for seed in range(3):
            env = render.make_zone_env(task, 64, 1000)
            policy = scripted.scripted_policy(env, DEFAULT_COLOURS, seed)
            _, summary = render.record_episode(env, policy, seed, 1000, every=1000)
            assert summary["satisfied"], (str(task), seed, summary)
            assert (
                env.unwrapped.caption == f"{TRUE}   (was: {task})"
            )  # the progressed task is shown


def test_target_colours_by_progression():
    from ltlrl.agents.scripted import target_colours
    wanted, bad = target_colours(Until(Not(YELLOW), And(BLUE, Eventually(GREEN))), DEFAULT_COLOURS)
    assert wanted == ["blue"] and bad == {"yellow"}
    wanted, bad = target_colours(Eventually(GREEN), DEFAULT_COLOURS)
    assert wanted == ["green"] and not bad
    wanted, bad = target_colours(Always(Not(BLUE)), DEFAULT_COLOURS)
    assert wanted == [] and bad == {"blue"}


def test_render_command_writes_gif_and_png(tmp_path, capsys):
    from PIL import Image

    from ltlrl.cli import main
    out = tmp_path / "sub" / "zones.gif"
    assert main(["render", "zones", "--task", "F (blue & F green)", "--out", str(out),
                 "--steps", "40", "--every", "4", "--size", "96", "--seed", "3"]) == 0
    with Image.open(out) as gif:
        assert gif.format == "GIF" and gif.n_frames == 11 and gif.size[0] == 96
    assert "wrote" in capsys.readouterr().out and not list(out.parent.glob(".*"))
    png = tmp_path / "last.png"
    assert main(["render", "zones", "--task", "G !blue", "--out", str(png), "--steps", "10",
                 "--policy", "random", "--size", "96"]) == 0
    with Image.open(png) as image:
        assert image.format == "PNG"


@pytest.mark.parametrize("args, message", [
    (["--task", "F red"], "red"),
    (["--task", "F (blue"], "column"),
    (["--task", "F blue", "--out", "x.txt"], ".gif or .png"),
])
def test_render_command_rejects_bad_input(tmp_path, capsys, args, message):
    from ltlrl.cli import main
    argv = ["render", "zones", "--out", str(tmp_path / "z.gif"), "--steps", "5"] + args
    if "--out" in args:
        argv = ["render", "zones", "--steps", "5"] + args
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_render_command_other_world_with_random_policy(tmp_path, capsys):
    from PIL import Image

    from ltlrl.cli import main
    out = tmp_path / "lw.gif"
    assert main(["render", "letterworld", "--task", "F a & F b", "--out", str(out), "--steps", "8",
                 "--every", "1", "--policy", "random"]) == 0
    with Image.open(out) as gif:
        assert gif.format == "GIF"
    assert (
        main(["render", "letterworld", "--task", "F a", "--out", str(out), "--policy", "scripted"])
        == 2
    )
    assert "scripted policy drives ZoneEnv only" in capsys.readouterr().err
