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

__all__ = ["DEFAULT_COLOURS", "ZoneEnv", "ZoneParams", "labeller"]

DEFAULT_COLOURS: tuple[str, ...] = ("blue", "green", "yellow", "magenta")
TWO_PI = 2.0 * math.pi
_NO_EVENTS: frozenset[str] = frozenset()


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
    half_size: float = 2.5
    """Half the side of the walled square plane (m)."""
    placement_extent: float = 2.0
    """Zones and the robot are placed uniformly in ``±placement_extent`` (m);
    ``placement_extent + robot_radius`` may not exceed ``half_size``."""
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
    max_force: float = 2.0
    """Force along the heading at action ``a[0] = ±1`` (N)."""
    linear_damping: float = 2.0
    """Viscous damping rate k (1/s): velocity decays as ``exp(-k t)``."""
    max_turn_rate: float = 4.0
    """Yaw rate commanded at action ``a[1] = ±1`` (rad/s)."""
    turn_time_constant: float = 0.05
    """Time constant of the first-order lag by which the yaw rate follows the command (s)."""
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
        _count("zones_per_colour", self.zones_per_colour)
        _count("lidar_bins", self.lidar_bins)
        _count("substeps", self.substeps)
        timeout = self.timeout
        if timeout is not None and (not isinstance(timeout, int) or timeout < 1):
            raise UserError(f"ZoneEnv: timeout must be a positive int or None, got {timeout!r}")
        for name in ("zone_radius", "zone_keepout", "robot_keepout", "robot_radius",
                     "half_size", "placement_extent"):
            set_field(self, name, _positive(name, getattr(self, name)))
        if self.placement_extent + self.robot_radius > self.half_size:
            raise UserError("ZoneEnv: placement_extent + robot_radius must not exceed half_size "
                             f"(got {self.placement_extent} + {self.robot_radius} > "
                             f"{self.half_size})")
        if self.lidar_max_dist is not None:
            set_field(self, "lidar_max_dist", _positive("lidar_max_dist", self.lidar_max_dist))
        for name in ("lidar_exp_gain", "robot_mass", "max_force", "linear_damping",
                     "max_turn_rate", "turn_time_constant", "substep_dt"):
            set_field(self, name, _positive(name, getattr(self, name)))
        set_field(self, "lidar_alias", bool(self.lidar_alias))
        set_field(self, "render_size", int(_positive("render_size", self.render_size)))

    @classmethod
    def from_options(cls, options: Mapping[str, Any], base: ZoneParams | None = None, *,
                     owner: str = "ZoneEnv", also_allowed: Iterable[str] = ()) -> ZoneParams:
        """``base`` (default: the defaults) with the fields named in ``options`` replaced.

        An unknown name is an error naming ``owner`` and every allowed name (the fields and
        ``also_allowed``, the other options the caller takes).
        """
        if base is not None and not isinstance(base, ZoneParams):
            raise UserError(f"{owner}: params must be a ZoneParams, got {base!r}")
        names = [f.name for f in dataclasses.fields(cls)]
        unknown = sorted(set(options) - set(names))
        if unknown:
            allowed = sorted({*names, *also_allowed})
            raise UserError(f"unknown option(s) {unknown} for {owner}; allowed: {allowed}")
        return cls(**options) if base is None else dataclasses.replace(base, **options)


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
    [0, 1], then accelerometer (2: forward, left; m/s^2), velocimeter (2: forward, left; m/s)
    and gyro (1: yaw rate, rad/s), all in the robot's frame.

    ## Rewards
    Always 0 here; the Taskable env adds +1 / -1 when the task is satisfied / falsified.

    ## Starting state
    Zones and robot placed uniformly at random with keep-out distances (or as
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
    ((69,), (2,), ('blue', 'green', 'yellow', 'magenta'))
    >>> ZoneEnv(ZoneParams(lidar_bins=8)).observation_space.shape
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
        self.half_size, self.placement_extent = p.half_size, p.placement_extent
        self.lidar_bins, self.lidar_max_dist = p.lidar_bins, p.lidar_max_dist
        self.lidar_exp_gain, self.lidar_alias = p.lidar_exp_gain, p.lidar_alias
        self.robot_mass, self.max_force = p.robot_mass, p.max_force
        self.linear_damping = p.linear_damping
        self.max_turn_rate, self.turn_time_constant = p.max_turn_rate, p.turn_time_constant
        self.substeps, self.substep_dt = p.substeps, p.substep_dt
        self.dt = self.substeps * self.substep_dt
        self.timeout = p.timeout
        self.render_mode = render_mode
        self.render_size = p.render_size
        self.caption = ""

        n_lidar = len(self.propositions) * self.lidar_bins
        # Sensor bounds: twice the terminal speed F/(m k); an env step cannot change the velocity
        # by more than twice that; the yaw rate never exceeds the commanded maximum. Readings are
        # clipped to them.
        self._v_lim = 2.0 * self.max_force / (self.robot_mass * self.linear_damping)
        self._a_lim = 2.0 * self._v_lim / self.dt
        sensor_high = [self._a_lim, self._a_lim, self._v_lim, self._v_lim, self.max_turn_rate]
        low = np.concatenate([np.zeros(n_lidar), -np.array(sensor_high)]).astype(np.float32)
        high = np.concatenate([np.ones(n_lidar), np.array(sensor_high)]).astype(np.float32)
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
        self._vel = (0.0, 0.0)
        self._events = _NO_EVENTS
        self._t = 0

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
        """Zones and robot pose uniformly at random, keep-out circles disjoint (by rejection)."""
        rng = self.np_random
        e = self.placement_extent
        for _ in range(10):  # restarts; each object gets 1000 tries per restart
            placed: list[tuple[float, float, float]] = []  # x, y, keep-out radius
            zones: list[tuple[float, float, int]] = []
            ok = True
            order = [c for c in range(len(self.propositions)) for _ in range(self.zones_per_colour)]
            for c in order + [-1]:
                keep = self.robot_keepout if c < 0 else self.zone_keepout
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
            if ok:
                heading = float(rng.uniform(-math.pi, math.pi))
                return zones, (x, y, heading)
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
            wall.friction = 0.0
            wall.elasticity = 0.0
            space.add(wall)
        body = pymunk.Body(self.robot_mass, float("inf"))
        body.position = robot[0], robot[1]
        disc = pymunk.Circle(body, self.robot_radius)
        disc.friction = 0.0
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
        self._vel = (0.0, 0.0)
        self._t = 0
        obs = self._observe(robot[0], robot[1], 0.0, 0.0, 0.0, 0.0)
        return obs, {}

    # ------------------------------------------------------------------ dynamics

    def step(self, action):
        """Apply (force, turn) for ``substeps`` pymunk steps: obs, 0.0, False, truncated, {}."""
        self._require_reset()
        if len(action) != 2:
            raise ValueError(f"ZoneEnv.step: action must have 2 components, got {action!r}")
        fwd, turn = float(action[0]), float(action[1])
        if not (math.isfinite(fwd) and math.isfinite(turn)):
            raise ValueError(f"ZoneEnv.step: action must be finite, got {action!r}")
        fwd = -1.0 if fwd < -1.0 else 1.0 if fwd > 1.0 else fwd
        turn = -1.0 if turn < -1.0 else 1.0 if turn > 1.0 else turn
        force = fwd * self.max_force
        target = turn * self.max_turn_rate
        alpha, dt = self._turn_alpha, self.substep_dt
        body, space = self._body, self._space
        omega, heading = self._omega, self._heading
        for _ in range(self.substeps):
            omega += (target - omega) * alpha
            heading += omega * dt
            body.force = (force * math.cos(heading), force * math.sin(heading))
            space.step(dt)
        heading = _wrap_angle(heading)
        self._omega, self._heading = omega, heading
        x, y = body.position
        vx, vy = body.velocity
        pvx, pvy = self._vel
        self._vel = (vx, vy)
        inv = 1.0 / self.dt
        obs = self._observe(x, y, vx, vy, (vx - pvx) * inv, (vy - pvy) * inv)
        self._t += 1
        truncated = self.timeout is not None and self._t >= self.timeout
        return obs, 0.0, False, truncated, {}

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
        cos_h, sin_h = math.cos(heading), math.sin(heading)
        a_lim, v_lim = self._a_lim, self._v_lim
        for value, lim in ((cos_h * ax + sin_h * ay, a_lim), (-sin_h * ax + cos_h * ay, a_lim),
                           (cos_h * vx + sin_h * vy, v_lim), (-sin_h * vx + cos_h * vy, v_lim)):
            lidar.append(-lim if value < -lim else lim if value > lim else value)
        lidar.append(self._omega)
        obs = np.array(lidar, dtype=np.float32)
        return obs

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
