"""ZoneEnv: a walled plane with coloured zones and a Safety-Gym-style point robot, on pymunk.

The bare world only: its event is the colour of the zone the robot's centre is in; tasks,
progression and task rewards come from ``ltlrl.envs.taskable.TaskableEnv``. Dynamics, sensors
and sizes are documented in ``docs/zones.md``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import pymunk
from gymnasium import spaces

from ..errors import UserError
from .render import zone_ansi, zone_rgb
from .taskable import events_labeller
from .zone_robots import ROBOT_FIELDS, robot_model, servo_at

__all__ = ["DEFAULT_COLOURS", "ZoneEnv", "ZoneParams", "labeller"]

DEFAULT_COLOURS: tuple[str, ...] = ("blue", "green", "yellow", "magenta")
TWO_PI = 2.0 * math.pi
_NO_EVENTS: frozenset[str] = frozenset()
PLACEMENTS = ("safety-gym", "uniform")
YAW_SERVOS = ("safety-gym", "linear")
SENSOR_LAYOUTS = ("3d", "planar")
MAGNETIC_FIELD = 0.5
"""Strength of MuJoCo's default magnetic field, which points along -y (its units)."""


def labeller(env: gym.Env, action: Any) -> frozenset[str]:
    """Event detector for TaskableEnv: the colours of the zones the robot's centre is in."""
    return events_labeller(env, action)


def _positive(name: str, value: float) -> float:
    """Check that a size parameter is a finite positive number."""
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise UserError(f"ZoneEnv: {name} must be a positive number, got {value!r}")
    return float(value)


def _count(name: str, value: int) -> int:
    """Check that a count is an int >= 1."""
    if not isinstance(value, int) or value < 1:
        raise UserError(f"ZoneEnv: {name} must be an int >= 1, got {value!r}")
    return value


def _check_colours(colours: Iterable[str]) -> tuple[str, ...]:
    """Validate the colour names: non-empty, distinct strings."""
    if isinstance(colours, str):
        raise UserError(
            f"ZoneEnv: colours must be a sequence of names, got the string {colours!r}"
        )
    names = tuple(colours)
    if not names or not all(isinstance(c, str) and c.strip() == c and c for c in names):
        raise UserError(
            f"ZoneEnv: colours must be non-empty names without spaces, got {names!r}"
        )
    if len(set(names)) != len(names):
        raise UserError(f"ZoneEnv: colours must be distinct, got {names!r}")
    return names


@dataclass(frozen=True)
class ZoneParams:
    """ZoneEnv's layout, sensors, physics, episode length and picture size (docs/zones.md).

    Validated when built: a bad value raises ``UserError`` naming the field and the value.
    Sizes are stored as floats, ``colours`` as a tuple (any sequence of names is accepted).

    >>> ZoneParams(zone_radius=0.3).zone_radius
    0.3
    """

    colours: tuple[str, ...] = DEFAULT_COLOURS
    """The zone colours, which are the task propositions (distinct names without spaces)."""
    zones_per_colour: int = 2
    """Zones of each colour placed per episode."""
    zone_radius: float = 0.25
    """Radius of a zone's disc (m); the robot's centre inside it makes its colour true."""
    zone_keepout: float = 0.55
    """Keep-out radius of a zone at placement (m): two objects are at least the sum apart."""
    robot_keepout: float = 0.4
    """Keep-out radius of the robot at placement (m)."""
    robot_radius: float = 0.1
    """Radius of the robot's disc (m)."""
    robot: str = "point"
    """Which robot model gives the fields below that are left at None (``ltlrl.envs.zone_robots``):
    ``point``, calibrated to Safety Gym's Point robot (docs/zones.md), or ``simple``, the robot of
    every run before ``config_version`` 6."""
    half_size: float | None = None
    """Half the side of the square the walls enclose (m); point 2.4, simple 2.5."""
    placement: str | None = None
    """``safety-gym``: the robot first, then the zones, each uniform in ``±(placement_extent -
    its keep-out)``; ``uniform``: zones first, then the robot, all in ``±placement_extent``."""
    placement_extent: float | None = None
    """Extent of the placement square (m); point 2.5 (robot ±2.1, zones ±1.95), simple 2.0."""
    lidar_bins: int = 16
    """Pseudo-lidar bins per colour, around the robot from its heading."""
    lidar_max_dist: float | None = None
    """Range of the linear lidar reading ``max(0, 1 - d / lidar_max_dist)`` (m); None: the
    exponential reading ``exp(-lidar_exp_gain * d)``."""
    lidar_exp_gain: float = 1.0
    """Decay rate of the exponential lidar reading (1/m)."""
    lidar_alias: bool = True
    """Also write a zone's reading into the neighbouring bins, by its position in its bin, so
    that the reading varies smoothly as the robot turns."""
    robot_mass: float = 1.0
    """The robot's mass (kg)."""
    max_force: float | None = None
    """Force along the heading at full thrust (N); point 2.89 (top speed 1.5 m/s), simple 2.0."""
    linear_damping: float | None = None
    """Viscous damping rate k (1/s): velocity decays as ``exp(-k t)``; point 1.927, simple 2."""
    thrust_saturation: float | None = None
    """``|a[0]|`` at which the thrust is full: the force is ``clip(a[0] / thrust_saturation, -1,
    1) * max_force``; point 0.05 (Safety Gym's force range), simple 1 (proportional)."""
    yaw_servo: str | None = None
    """``safety-gym``: the yaw rate follows the Point robot's measured response to ``a[1]``
    (dead zone below 0.08); ``linear``: ``a[1] * max_turn_rate``."""
    max_turn_rate: float | None = None
    """Yaw rate at ``|a[1]| = 1`` (rad/s); point 2.998, simple 4."""
    turn_time_constant: float | None = None
    """Time constant of the first-order lag by which the yaw rate follows the command (s)."""
    gyro_chatter: bool | None = None
    """With the ``safety-gym`` servo, the gyro reads the servo's chatter as measured (a mean
    offset and a spread per command) instead of the yaw rate; point True."""
    wall_friction: float | None = None
    """Friction coefficient between the robot and the walls; point 1, simple 0."""
    sensors: str | None = None
    """``3d``: Safety Gym's 3-axis accelerometer, velocimeter, gyro (and magnetometer);
    ``planar``: forward and leftward acceleration and velocity, and the yaw rate."""
    accelerometer_gravity: float | None = None
    """The accelerometer's z reading (m/s^2, ``3d`` sensors): 9.81 as MuJoCo's, or 0."""
    magnetometer: bool | None = None
    """Include the magnetometer (``3d`` sensors): MuJoCo's field (0, -0.5, 0) in the robot's
    frame, which tells the heading."""
    clip_sensors: bool | None = None
    """Clip sensor readings to the declared bounds (simple) or leave them raw (point)."""
    substeps: int = 2
    """pymunk steps per env step."""
    substep_dt: float = 0.01
    """Length of one pymunk step (s); an env step lasts ``substeps * substep_dt``."""
    timeout: int | None = 1000
    """Steps after which the bare world truncates an episode; None: never (the Taskable
    wrapper's own time-out still applies)."""
    render_size: int = 384
    """Width of the ``rgb_array`` picture (pixels)."""

    def __post_init__(self) -> None:
        set_field = object.__setattr__  # the dataclass is frozen: store the checked values
        set_field(self, "colours", _check_colours(self.colours))
        try:
            model = robot_model(self.robot)
        except ValueError as err:
            raise UserError(f"ZoneEnv: {err}") from None
        for name in ROBOT_FIELDS:
            if getattr(self, name) is None:
                set_field(self, name, getattr(model, name))
        _count("zones_per_colour", self.zones_per_colour)
        _count("lidar_bins", self.lidar_bins)
        _count("substeps", self.substeps)
        timeout = self.timeout
        if timeout is not None and (not isinstance(timeout, int) or timeout < 1):
            raise UserError(f"ZoneEnv: timeout must be a positive int or None, got {timeout!r}")
        for name in ("zone_radius", "zone_keepout", "robot_keepout", "robot_radius",
                     "half_size", "placement_extent"):
            set_field(self, name, _positive(name, getattr(self, name)))
        for name, allowed in (("placement", PLACEMENTS), ("yaw_servo", YAW_SERVOS),
                              ("sensors", SENSOR_LAYOUTS)):
            if getattr(self, name) not in allowed:
                raise UserError(f"ZoneEnv: {name} must be one of {list(allowed)}, "
                                 f"got {getattr(self, name)!r}")
        reach = self.robot_start_extent + self.robot_radius
        if reach > float(self.half_size):  # type: ignore[arg-type]
            raise UserError(f"ZoneEnv: the robot's placement (placement_extent "
                             f"{self.placement_extent:g}, ±{self.robot_start_extent:g} with "
                             f"placement {self.placement!r}) plus robot_radius must not exceed "
                             f"half_size (got {reach:g} > {self.half_size:g})")
        if min(self.robot_start_extent, self.zone_extent) <= 0:
            raise UserError(f"ZoneEnv: placement_extent {self.placement_extent:g} leaves no room "
                             "inside the keep-outs")
        if self.lidar_max_dist is not None:
            set_field(self, "lidar_max_dist", _positive("lidar_max_dist", self.lidar_max_dist))
        for name in ("lidar_exp_gain", "robot_mass", "max_force", "linear_damping",
                     "thrust_saturation", "max_turn_rate", "turn_time_constant", "substep_dt"):
            set_field(self, name, _positive(name, getattr(self, name)))
        for name in ("wall_friction", "accelerometer_gravity"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise UserError(f"ZoneEnv: {name} must be a number >= 0, got {value!r}")
            set_field(self, name, float(value))
        for name in ("lidar_alias", "gyro_chatter", "magnetometer", "clip_sensors"):
            set_field(self, name, bool(getattr(self, name)))
        set_field(self, "render_size", int(_positive("render_size", self.render_size)))

    @property
    def robot_start_extent(self) -> float:
        """The robot's start is drawn uniformly in ± this (m)."""
        if self.placement == "uniform":
            return float(self.placement_extent)  # type: ignore[arg-type]
        return float(self.placement_extent) - self.robot_keepout  # type: ignore[arg-type]

    @property
    def zone_extent(self) -> float:
        """Zone centres are drawn uniformly in ± this (m)."""
        if self.placement == "uniform":
            return float(self.placement_extent)  # type: ignore[arg-type]
        return float(self.placement_extent) - self.zone_keepout  # type: ignore[arg-type]

    @classmethod
    def from_options(cls, options: Mapping[str, Any], base: ZoneParams | None = None, *,
                     owner: str = "ZoneEnv", also_allowed: Iterable[str] = ()) -> ZoneParams:
        """``base`` (default: the defaults) with the fields named in ``options`` replaced.

        Naming another ``robot`` resets the fields ``base`` took from its robot, so they follow
        the new one. An unknown name is an error naming ``owner`` and every allowed name (the
        fields and ``also_allowed``, the other options the caller takes).
        """
        if base is not None and not isinstance(base, ZoneParams):
            raise UserError(f"{owner}: params must be a ZoneParams, got {base!r}")
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(options) - set(names))
        if unknown:
            allowed = sorted({*names, *also_allowed})
            raise UserError(f"unknown option(s) {unknown} for {owner}; allowed: {allowed}")
        if base is None:
            return cls(**options)
        if "robot" in options and options["robot"] != base.robot:
            inherited = robot_model(base.robot)
            reset: dict[str, Any] = {n: None for n in ROBOT_FIELDS
                                     if getattr(base, n) == getattr(inherited, n)}
            base = dataclasses.replace(base, **reset, robot=options["robot"])
        return dataclasses.replace(base, **options)


def _wrap_angle(a: float) -> float:
    """An angle brought into [-pi, pi)."""
    return (a + math.pi) % TWO_PI - math.pi


class ZoneEnv(gym.Env):
    """The bare ZoneEnv world: point robot, walls, coloured zones; observations are a flat Box.

    ## Description
    A walled plane with two zones of each of four colours and a Safety-Gym-style point robot
    (Section 5.1.2, docs/zones.md); being inside a zone makes its colour true.
    ``gym.make("ltlrl/ZoneEnv-v0")`` wraps it in a ``TaskableEnv``.

    ## Action space
    ``Box(-1, 1, (2,))``: (forward/backward force, turn command).

    ## Observation space
    float32: for each colour (in ``propositions`` order) ``lidar_bins`` pseudo-lidar values in
    [0, 1], then the sensors in the robot's frame. ``3d`` (the point robot): accelerometer (3,
    m/s^2, gravity in z), velocimeter (3, m/s), gyro (3, rad/s) and magnetometer (3), raw;
    ``planar`` (the simple robot): accelerometer (2: forward, left), velocimeter (2) and gyro (1:
    yaw rate), clipped.

    ## Rewards
    Always 0 here; the Taskable env adds +1 / -1 when the task is satisfied / falsified.

    ## Starting state
    Robot and zones placed uniformly at random with keep-out distances (or as
    ``reset(options={"zones": ..., "robot": ...})`` says).

    ## Episode end
    Never terminates; truncates after ``timeout`` steps (the Taskable env: 1000).

    ## Arguments
    * ``params``: a :class:`ZoneParams`, the colours and zone count, geometry, sensors,
      physics, ``timeout`` and ``render_size`` (its fields and docs/zones.md give their meaning
      and defaults); None: the defaults.
    * ``**options``: any field of ``ZoneParams`` by name (``ZoneEnv(lidar_bins=8)``,
      ``gym.make(id, lidar_bins=8)``, ``--env-option lidar_bins=8``), replacing that field of
      ``params``; an unknown name or a bad value is a ``UserError`` naming it.
    * ``render_mode``: ``"rgb_array"``, ``"ansi"`` or None.

    ## Example
    >>> env = ZoneEnv()
    >>> obs, _ = env.reset(seed=0)
    >>> obs.shape, env.action_space.shape, env.propositions
    ((76,), (2,), ('blue', 'green', 'yellow', 'magenta'))
    >>> ZoneEnv(ZoneParams(lidar_bins=8, robot="simple")).observation_space.shape
    (37,)
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 25}

    def __init__(self, params: ZoneParams | None = None, *, render_mode: str | None = None,
                 **options: Any) -> None:
        p = ZoneParams.from_options(options, params, also_allowed=("params", "render_mode"))
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UserError(f"ZoneEnv: render_mode must be one of {self.metadata['render_modes']} "
                             f"or None, got {render_mode!r}")
        self.params = p
        self.propositions: tuple[str, ...] = p.colours
        self.zones_per_colour = p.zones_per_colour
        self.zone_radius, self.zone_keepout = p.zone_radius, p.zone_keepout
        self.robot_keepout, self.robot_radius = p.robot_keepout, p.robot_radius
        self.half_size: float = p.half_size  # type: ignore[assignment]
        self.placement_extent: float = p.placement_extent  # type: ignore[assignment]
        self.lidar_bins, self.lidar_max_dist = p.lidar_bins, p.lidar_max_dist
        self.lidar_exp_gain, self.lidar_alias = p.lidar_exp_gain, p.lidar_alias
        self.robot_mass: float = p.robot_mass
        self.max_force: float = p.max_force  # type: ignore[assignment]
        self.linear_damping: float = p.linear_damping  # type: ignore[assignment]
        self.max_turn_rate: float = p.max_turn_rate  # type: ignore[assignment]
        self.turn_time_constant: float = p.turn_time_constant  # type: ignore[assignment]
        self.substeps, self.substep_dt = p.substeps, p.substep_dt
        self.dt = self.substeps * self.substep_dt
        self.timeout = p.timeout
        self.render_mode = render_mode
        self.render_size = p.render_size
        self.caption = ""
        self._thrust_gain = 1.0 / p.thrust_saturation  # type: ignore[operator]
        self._servo_curve = p.yaw_servo == "safety-gym"
        self._chatter = self._servo_curve and bool(p.gyro_chatter)
        self._sensors_3d = p.sensors == "3d"
        self._gravity = float(p.accelerometer_gravity)  # type: ignore[arg-type]
        self._magnetometer = self._sensors_3d and bool(p.magnetometer)
        self._clip = bool(p.clip_sensors)

        n_lidar = len(self.propositions) * self.lidar_bins
        # Sensor bounds: twice the terminal speed F/(m k); the velocity change that allows over
        # an env step (clipped readings) or over one substep (raw 3-D readings, which the
        # accelerometer reads per substep); the yaw rate's maximum (twice that with chatter).
        self._v_lim = 2.0 * self.max_force / (self.robot_mass * self.linear_damping)
        raw_3d = self._sensors_3d and not self._clip
        self._a_lim = 2.0 * self._v_lim / (self.substep_dt if raw_3d else self.dt)
        self._sensor_high = self._sensor_bounds()
        sensor_high = np.array(self._sensor_high)
        low = np.concatenate([np.zeros(n_lidar), -sensor_high]).astype(np.float32)
        high = np.concatenate([np.ones(n_lidar), sensor_high]).astype(np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)

        self._singletons = {c: frozenset((c,)) for c in self.propositions}
        self._turn_alpha = 1.0 - math.exp(-self.substep_dt / self.turn_time_constant)
        self._bin_scale = self.lidar_bins / TWO_PI
        self._zones: list[tuple[float, float, int]] = []
        self._space: pymunk.Space | None = None
        self._body: pymunk.Body | None = None
        self._heading = 0.0
        self._omega = 0.0
        self._gyro = 0.0
        self._vel = (0.0, 0.0)
        self._noise: list[float] = []
        self._events = _NO_EVENTS
        self._t = 0

    def _sensor_bounds(self) -> list[float]:
        """The bound of each sensor reading, in observation order (its clip when clipping)."""
        a, v, w = self._a_lim, self._v_lim, self.max_turn_rate * (2.0 if self._chatter else 1.0)
        if not self._sensors_3d:
            return [a, a, v, v, w]
        g = self._gravity + a
        bounds = [a, a, g, v, v, v, w, w, w]
        return bounds + [MAGNETIC_FIELD] * 3 if self._magnetometer else bounds

    # ------------------------------------------------------------------ world state

    @property
    def zones(self) -> tuple[tuple[float, float, str], ...]:
        """The zones of this episode as (x, y, colour)."""
        return tuple((x, y, self.propositions[c]) for x, y, c in self._zones)

    @property
    def robot_pose(self) -> tuple[float, float, float]:
        """The robot's (x, y, heading) in metres/radians."""
        x, y = self._require_reset().position
        return float(x), float(y), self._heading

    @property
    def event_letters(self) -> str:
        """``one-hot`` when the keep-outs keep zones from overlapping (at most one colour is
        true at a time), else ``all``."""
        return "one-hot" if self.zone_keepout >= self.zone_radius else "all"

    @property
    def velocity(self) -> tuple[float, float]:
        """The robot's velocity in the world frame (m/s)."""
        vx, vy = self._require_reset().velocity
        return float(vx), float(vy)

    @property
    def gyro_index(self) -> int:
        """Where the gyro's yaw-rate reading sits in the observation."""
        return len(self.propositions) * self.lidar_bins + (8 if self._sensors_3d else 4)

    @property
    def steps(self) -> int:
        """Steps taken in the current episode."""
        return self._t

    def events(self) -> frozenset[str]:
        """The colours of the zones the robot's centre is in (empty set when in none)."""
        return self._events

    def set_caption(self, text: str) -> None:
        """Set the caption (the current task) drawn under the rendered picture."""
        self.caption = str(text)

    def _require_reset(self) -> pymunk.Body:
        """The robot's body; a clear error when the env is used before reset()."""
        if self._body is None:
            raise RuntimeError("ZoneEnv: call reset() before step(), render() or robot_pose")
        return self._body

    # ------------------------------------------------------------------ layout

    def _sample_layout(self) -> tuple[list[tuple[float, float, int]], tuple[float, float, float]]:
        """Zones and robot pose uniformly at random, keep-out circles disjoint (by rejection).

        ``uniform`` placement draws the zones first, then the robot, all in the same square;
        ``safety-gym`` the robot first, each object in the square shrunk by its keep-out.
        """
        rng = self.np_random
        p = self.params
        zone_order = [c for c in range(len(self.propositions))
                      for _ in range(self.zones_per_colour)]
        order = [-1] + zone_order if p.placement == "safety-gym" else zone_order + [-1]
        extents = {-1: p.robot_start_extent, 0: p.zone_extent}
        for _ in range(10):  # restarts; each object gets 1000 tries per restart
            placed: list[tuple[float, float, float]] = []  # x, y, keep-out radius
            zones: list[tuple[float, float, int]] = []
            robot = (0.0, 0.0)
            ok = True
            for c in order:
                keep = self.robot_keepout if c < 0 else self.zone_keepout
                e = extents[min(c, 0)]
                for _ in range(1000):
                    x, y = (float(v) for v in rng.uniform(-e, e, 2))
                    if all(
                        (x - px) ** 2 + (y - py) ** 2 >= (keep + pk) ** 2 for px, py, pk in placed
                    ):
                        break
                else:
                    ok = False
                    break
                placed.append((x, y, keep))
                if c >= 0:
                    zones.append((x, y, c))
                else:
                    robot = (x, y)
            if ok:
                heading = float(rng.uniform(-math.pi, math.pi))
                return zones, (robot[0], robot[1], heading)
        raise UserError("ZoneEnv: could not place the zones and robot without overlap; use fewer "
                         "zones, smaller keep-outs or a larger placement_extent")

    def _layout_from_options(
        self, options: dict
    ) -> tuple[list[tuple[float, float, int]], tuple[float, float, float]]:
        """Layout from reset options: {'zones': [(x, y, colour), ...], 'robot': (x, y, heading)}."""
        unknown = set(options) - {"zones", "robot"}
        if unknown:
            raise UserError(
                f"ZoneEnv.reset: unknown options {sorted(unknown)}; allowed: 'zones', 'robot'"
            )
        zones, robot = self._sample_layout()
        if "zones" in options:
            zones = []
            for item in options["zones"]:
                x, y, colour = item
                if colour not in self.propositions:
                    raise UserError(
                        f"ZoneEnv.reset: zone colour {colour!r} is not one of {self.propositions}"
                    )
                zones.append((float(x), float(y), self.propositions.index(colour)))
        if "robot" in options:
            x, y, heading = (float(v) for v in options["robot"])
            lim = self.half_size - self.robot_radius
            if not (abs(x) <= lim and abs(y) <= lim and math.isfinite(heading)):
                raise UserError(
                    f"ZoneEnv.reset: robot pose {options['robot']!r} must lie within ±{lim}"
                )
            robot = (x, y, heading)
        return zones, robot

    def _build_space(self, robot: tuple[float, float, float]) -> None:
        """A fresh pymunk space (episodes never share solver caches): walls and the robot disc."""
        space = pymunk.Space()
        space.damping = math.exp(-self.linear_damping)  # fraction of velocity kept per second
        space.collision_slop = 0.001
        h, thick = self.half_size, 0.05
        corners = [
            (-h - thick, -h - thick),
            (h + thick, -h - thick),
            (h + thick, h + thick),
            (-h - thick, h + thick),
        ]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            wall = pymunk.Segment(space.static_body, a, b, thick)
            wall.friction = float(self.params.wall_friction)  # type: ignore[arg-type]
            wall.elasticity = 0.0
            space.add(wall)
        body = pymunk.Body(self.robot_mass, float("inf"))
        body.position = robot[0], robot[1]
        disc = pymunk.Circle(body, self.robot_radius)
        disc.friction = 1.0 if self.params.wall_friction else 0.0  # pymunk multiplies the two
        disc.elasticity = 0.0
        space.add(body, disc)
        self._space, self._body = space, body

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode: new random layout (or the one given in options), robot at rest."""
        super().reset(seed=seed)
        if options:
            zones, robot = self._layout_from_options(options)
        else:
            zones, robot = self._sample_layout()
        self._zones = zones
        self._build_space(robot)
        self._heading = robot[2]
        self._omega = 0.0
        self._gyro = 0.0
        self._vel = (0.0, 0.0)
        self._noise = []
        self._t = 0
        obs = self._observe(robot[0], robot[1], 0.0, 0.0, 0.0, 0.0)
        return obs, {}

    def _chatter_noise(self) -> float:
        """A standard normal draw for the gyro's chatter, from the env's seeded generator."""
        if not self._noise:  # clipped at 4 sigma, so the gyro stays inside its declared bound
            self._noise = np.clip(self.np_random.standard_normal(1024), -4.0, 4.0).tolist()
        return self._noise.pop()

    # ------------------------------------------------------------------ dynamics

    def step(self, action):
        """Apply (thrust, turn) for ``substeps`` pymunk steps: obs, 0.0, False, truncated, {}."""
        self._require_reset()
        if len(action) != 2:
            raise ValueError(f"ZoneEnv.step: action must have 2 components, got {action!r}")
        fwd, turn = float(action[0]), float(action[1])
        if not (math.isfinite(fwd) and math.isfinite(turn)):
            raise ValueError(f"ZoneEnv.step: action must be finite, got {action!r}")
        fwd = -1.0 if fwd < -1.0 else 1.0 if fwd > 1.0 else fwd
        turn = -1.0 if turn < -1.0 else 1.0 if turn > 1.0 else turn
        thrust = fwd * self._thrust_gain
        thrust = -1.0 if thrust < -1.0 else 1.0 if thrust > 1.0 else thrust
        force = thrust * self.max_force
        if self._servo_curve:
            rate, gyro_mean, gyro_std = servo_at(abs(turn))
            target = math.copysign(rate * self.max_turn_rate, turn)
        else:
            target = turn * self.max_turn_rate
        alpha, dt = self._turn_alpha, self.substep_dt
        body, space = self._body, self._space
        omega, heading = self._omega, self._heading
        last = self.substeps - 1
        last_v = self._vel
        for i in range(self.substeps):
            omega += (target - omega) * alpha
            heading += omega * dt
            body.force = (force * math.cos(heading), force * math.sin(heading))
            if i == last and self._sensors_3d:
                last_v = body.velocity
            space.step(dt)
        heading = _wrap_angle(heading)
        self._omega, self._heading = omega, heading
        self._gyro = omega
        if self._chatter and turn:
            gyro = math.copysign(gyro_mean, turn) + gyro_std * self._chatter_noise()
            self._gyro = gyro * self.max_turn_rate
        x, y = body.position
        vx, vy = body.velocity
        if self._sensors_3d:  # the acceleration of the last substep, as MuJoCo's sensor reads
            inv = 1.0 / dt
            ax, ay = (vx - last_v[0]) * inv, (vy - last_v[1]) * inv
        else:  # the velocity change over the env step
            inv = 1.0 / self.dt
            ax, ay = (vx - self._vel[0]) * inv, (vy - self._vel[1]) * inv
        self._vel = (vx, vy)
        obs = self._observe(x, y, vx, vy, ax, ay)
        self._t += 1
        truncated = self.timeout is not None and self._t >= self.timeout
        return obs, 0.0, False, truncated, {}

    def _sensor_values(self, vx: float, vy: float, ax: float, ay: float) -> list[float]:
        """The robot-frame sensor readings in observation order, clipped if the params say so."""
        heading = self._heading
        cos_h, sin_h = math.cos(heading), math.sin(heading)
        a_fwd, a_left = cos_h * ax + sin_h * ay, -sin_h * ax + cos_h * ay
        v_fwd, v_left = cos_h * vx + sin_h * vy, -sin_h * vx + cos_h * vy
        if not self._sensors_3d:
            values = [a_fwd, a_left, v_fwd, v_left, self._gyro]
        else:
            values = [a_fwd, a_left, self._gravity, v_fwd, v_left, 0.0, 0.0, 0.0, self._gyro]
            if self._magnetometer:
                values += [-MAGNETIC_FIELD * sin_h, -MAGNETIC_FIELD * cos_h, 0.0]
        if self._clip:
            values = [-lim if v < -lim else lim if v > lim else v
                      for v, lim in zip(values, self._sensor_high)]
        return values

    def _observe(
        self, x: float, y: float, vx: float, vy: float, ax: float, ay: float
    ) -> np.ndarray:
        """Lidar per colour plus robot-frame sensors; also updates the current events."""
        bins = self.lidar_bins
        lidar = [0.0] * (len(self.propositions) * bins)
        heading = self._heading
        r2 = self.zone_radius * self.zone_radius
        max_dist, gain, scale, alias = (
            self.lidar_max_dist,
            self.lidar_exp_gain,
            self._bin_scale,
            self.lidar_alias,
        )
        inside: int | set[int] | None = None
        for zx, zy, c in self._zones:
            dx, dy = zx - x, zy - y
            d2 = dx * dx + dy * dy
            if d2 <= r2:
                inside = (
                    c if inside is None else (inside if isinstance(inside, set) else {inside}) | {c}
                )
            dist = math.sqrt(d2)
            if max_dist is None:
                value = math.exp(-gain * dist)
            else:
                value = 1.0 - dist / max_dist
                if value <= 0.0:
                    continue
            pos = ((math.atan2(dy, dx) - heading) % TWO_PI) * scale
            b = int(pos)
            if b >= bins:  # pos can round up to exactly `bins`
                b = 0
            base = c * bins
            i = base + b
            if value > lidar[i]:
                lidar[i] = value
            if alias and bins > 1:
                frac = pos - math.floor(pos)
                j = base + (b + 1) % bins
                k = base + (b - 1) % bins
                if frac * value > lidar[j]:
                    lidar[j] = frac * value
                if (1.0 - frac) * value > lidar[k]:
                    lidar[k] = (1.0 - frac) * value
        if inside is None:
            self._events = _NO_EVENTS
        elif isinstance(inside, set):
            self._events = frozenset(self.propositions[c] for c in inside)
        else:
            self._events = self._singletons[self.propositions[inside]]
        lidar += self._sensor_values(vx, vy, ax, ay)
        return np.array(lidar, dtype=np.float32)

    # ------------------------------------------------------------------ rendering

    def render(self):
        """A top-down picture (rgb_array) or a character map (ansi), with the caption."""
        if self.render_mode is None:
            gym.logger.warn(
                "ZoneEnv.render called without a render_mode; "
                "pass render_mode='rgb_array' or 'ansi'"
            )
            return None
        self._require_reset()
        if self.render_mode == "ansi":
            return zone_ansi(self)
        return zone_rgb(self)
