"""ZoneEnv: a walled plane with coloured zones and a Safety-Gym-style point robot, on pymunk.

The bare world only: its event is the colour of the zone the robot's centre is in; tasks,
progression and task rewards come from ``ltlrl.envs.taskable.TaskableEnv``. Dynamics, sensors
and sizes are documented in ``docs/zones.md``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
import pymunk
from gymnasium import spaces

from ..errors import UserError
from .render import zone_ansi, zone_rgb

DEFAULT_COLOURS: tuple[str, ...] = ("blue", "green", "yellow", "magenta")
TWO_PI = 2.0 * math.pi
_NO_EVENTS: frozenset[str] = frozenset()


def labeller(env: gym.Env, action: Any) -> frozenset[str]:
    """Event detector for TaskableEnv: the colours of the zones the robot's centre is in."""
    return env.unwrapped.events()


def _positive(name: str, value: float) -> float:
    """Check that a size parameter is a finite positive number."""
    if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise UserError(f"ZoneEnv: {name} must be a positive number, got {value!r}")
    return float(value)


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
    ``colours``, ``zones_per_colour`` and the keyword-only geometry, sensor and physics
    parameters below (docs/zones.md gives their meaning and defaults), ``render_mode``
    (``rgb_array``, ``ansi``) and ``render_size``.

    ## Example
    >>> env = ZoneEnv()
    >>> obs, _ = env.reset(seed=0)
    >>> obs.shape, env.action_space.shape, env.propositions
    ((69,), (2,), ('blue', 'green', 'yellow', 'magenta'))
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 25}

    def __init__(
        self,
        colours: Sequence[str] = DEFAULT_COLOURS,
        zones_per_colour: int = 2,
        *,
        zone_radius: float = 0.25,
        zone_keepout: float = 0.55,
        robot_keepout: float = 0.4,
        robot_radius: float = 0.1,
        half_size: float = 2.5,
        placement_extent: float = 2.0,
        lidar_bins: int = 16,
        lidar_max_dist: float | None = None,
        lidar_exp_gain: float = 1.0,
        lidar_alias: bool = True,
        robot_mass: float = 1.0,
        max_force: float = 2.0,
        linear_damping: float = 2.0,
        max_turn_rate: float = 4.0,
        turn_time_constant: float = 0.05,
        substeps: int = 2,
        substep_dt: float = 0.01,
        timeout: int | None = 1000,
        render_mode: str | None = None,
        render_size: int = 384,
    ) -> None:
        self.propositions: tuple[str, ...] = self._check_colours(colours)
        if not isinstance(zones_per_colour, int) or zones_per_colour < 1:
            raise UserError(
                f"ZoneEnv: zones_per_colour must be an int >= 1, got {zones_per_colour!r}"
            )
        if not isinstance(lidar_bins, int) or lidar_bins < 1:
            raise UserError(f"ZoneEnv: lidar_bins must be an int >= 1, got {lidar_bins!r}")
        if not isinstance(substeps, int) or substeps < 1:
            raise UserError(f"ZoneEnv: substeps must be an int >= 1, got {substeps!r}")
        if timeout is not None and (not isinstance(timeout, int) or timeout < 1):
            raise UserError(f"ZoneEnv: timeout must be a positive int or None, got {timeout!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UserError(f"ZoneEnv: render_mode must be one of {self.metadata['render_modes']} "
                             f"or None, got {render_mode!r}")
        self.zones_per_colour = zones_per_colour
        self.zone_radius = _positive("zone_radius", zone_radius)
        self.zone_keepout = _positive("zone_keepout", zone_keepout)
        self.robot_keepout = _positive("robot_keepout", robot_keepout)
        self.robot_radius = _positive("robot_radius", robot_radius)
        self.half_size = _positive("half_size", half_size)
        self.placement_extent = _positive("placement_extent", placement_extent)
        if self.placement_extent + self.robot_radius > self.half_size:
            raise UserError("ZoneEnv: placement_extent + robot_radius must not exceed half_size "
                             f"(got {placement_extent} + {robot_radius} > {half_size})")
        self.lidar_bins = lidar_bins
        self.lidar_max_dist = (
            None if lidar_max_dist is None else _positive("lidar_max_dist", lidar_max_dist)
        )
        self.lidar_exp_gain = _positive("lidar_exp_gain", lidar_exp_gain)
        self.lidar_alias = bool(lidar_alias)
        self.robot_mass = _positive("robot_mass", robot_mass)
        self.max_force = _positive("max_force", max_force)
        self.linear_damping = _positive("linear_damping", linear_damping)
        self.max_turn_rate = _positive("max_turn_rate", max_turn_rate)
        self.turn_time_constant = _positive("turn_time_constant", turn_time_constant)
        self.substeps = substeps
        self.substep_dt = _positive("substep_dt", substep_dt)
        self.dt = self.substeps * self.substep_dt
        self.timeout = timeout
        self.render_mode = render_mode
        self.render_size = int(_positive("render_size", render_size))
        self.caption = ""

        n_lidar = len(self.propositions) * lidar_bins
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
        self._bin_scale = lidar_bins / TWO_PI
        self._zones: list[tuple[float, float, int]] = []
        self._space: pymunk.Space | None = None
        self._body: pymunk.Body | None = None
        self._heading = 0.0
        self._omega = 0.0
        self._vel = (0.0, 0.0)
        self._events = _NO_EVENTS
        self._t = 0

    @staticmethod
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

    # ------------------------------------------------------------------ world state

    @property
    def zones(self) -> tuple[tuple[float, float, str], ...]:
        """The zones of this episode as (x, y, colour)."""
        return tuple((x, y, self.propositions[c]) for x, y, c in self._zones)

    @property
    def robot_pose(self) -> tuple[float, float, float]:
        """The robot's (x, y, heading) in metres/radians."""
        self._require_reset()
        x, y = self._body.position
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

    def _require_reset(self) -> None:
        """Raise a clear error when the env is used before reset()."""
        if self._body is None:
            raise RuntimeError("ZoneEnv: call reset() before step(), render() or robot_pose")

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
        inside = None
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
