"""The one registry of worlds: a frozen ``WorldSpec`` per world, and their gymnasium ids.

A world's ids, time-out, default tasks, discount, allowed options, native vector class and
number of training envs are written here and nowhere else: ``ltlrl.envs`` registers the ids
from it (``gym.make`` gives the Taskable env, ``gym.make_vec`` the native numpy vector env
where one exists), and the training config, the CLI and ``make_vec`` read it. This module
imports no world, so every other module of the package may import it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from gymnasium.envs.registration import load_env_creator, register, registry

from ..errors import UserError

__all__ = ["TASKABLE_OPTIONS", "WORLDS", "WorldSpec", "add_world", "find_world",
           "register_worlds"]

# task_seed: seed every sub-env's task stream alike (the same task sequence in each), as the
# authors' forked workers did; None: each env's stream comes from its own reset seed
TASKABLE_OPTIONS: Mapping[str, Any] = MappingProxyType(
    {"tasks": None, "task_observation": "full", "timeout": None, "render_mode": None,
     "task_seed": None, "automaton": False})
"""The options every Taskable env takes, with their defaults (None: the world's default)."""


@dataclass(frozen=True)
class WorldSpec:
    """One world: how gymnasium knows it and the defaults a run on it starts from."""

    name: str
    """Short name used by the CLI and the training config (``"letterworld"``)."""
    env_id: str
    """Gymnasium id of the Taskable env (the world with a task)."""
    bare_id: str
    """Gymnasium id of the world alone, without a task."""
    timeout: int
    """Steps after which an episode is truncated."""
    default_tasks: str | None
    """``ltlcore.tasks.preset`` name of the paper's task distribution; None: the world's own."""
    discount: float
    """The paper's discount for this world (Tables 3-5)."""
    entry_point: str | Callable[..., Any]
    """``module:function`` (or a callable) building the Taskable env from keyword options."""
    bare_entry_point: str | Callable[..., Any]
    """``module:function`` (or a callable) building the bare world."""
    world_options: Mapping[str, Any] | None
    """The bare world's options with their defaults; None: passed to the world, which checks
    them itself (ZoneEnv: its ``ZoneParams``)."""
    vector_class: str | None = None
    """``module:class`` of the native numpy vector env; None: ``SyncVectorEnv`` of singles."""
    num_envs: int = 16
    """Training envs, as torch-ac's procs: steps per update = num_envs x steps per env."""
    task_families: Mapping[str, str | None] = field(default_factory=dict)
    """The env's task preset for a paper family name where it differs (None: its own tasks)."""
    module: str | None = None
    """The module whose ``ltlrl.register_world`` call made this world; None: built in."""

    @property
    def taskable_options(self) -> dict[str, Any]:
        """All options of the Taskable env with their defaults (the world's ones included)."""
        return {**TASKABLE_OPTIONS, **(self.world_options or {})}

    def options(self, given: Mapping[str, Any], bare: bool = False) -> dict[str, Any]:
        """Defaults updated with ``given``; an unknown keyword is an error naming the allowed."""
        allowed = (self.world_options or {}) if bare else self.taskable_options
        unknown = sorted(set(given) - set(allowed))
        if unknown:
            env_id = self.bare_id if bare else self.env_id
            raise UserError(f"unknown option(s) {unknown} for {env_id}; allowed: {sorted(allowed)}")
        return {**allowed, **given}

    def env_tasks(self, family: str) -> str | None:
        """The ``tasks`` option for a config's task family (None: the env's default)."""
        return self.task_families.get(family, family)


_LETTERS = tuple("abcdefghijkl")
_FACTORIES = "ltlrl.envs.factories"

_WORLDS: dict[str, WorldSpec] = {w.name: w for w in (
    WorldSpec(
        name="letterworld", env_id="ltlrl/LetterWorld-v0", bare_id="ltlrl/LetterWorld-bare-v0",
        # the authors' LetterWorld ends when `time > 75`: 76 moves
        timeout=76, default_tasks="avoidance", discount=0.94,
        entry_point=f"{_FACTORIES}:make_letterworld",
        bare_entry_point=f"{_FACTORIES}:bare_letterworld",
        world_options={"size": 7, "letters": _LETTERS, "copies": 2, "map_mode": "fixed",
                       "map_seed": None, "render_mode": None, "exclude_maps": None,
                       "pinned_map": None},
        vector_class="ltlrl.envs.vector:LetterWorldVectorEnv"),
    WorldSpec(
        name="zones", env_id="ltlrl/ZoneEnv-v0", bare_id="ltlrl/ZoneEnv-bare-v0",
        timeout=1000, default_tasks="zones-avoidance", discount=0.998,
        entry_point=f"{_FACTORIES}:make_zones", bare_entry_point=f"{_FACTORIES}:bare_zones",
        world_options=None,  # ZoneParams (ltlrl/envs/zones.py) owns the options and defaults
        # the paper's families are sized for 12 letters; ZoneEnv's "avoidance" is its reduced
        # set (1 conjunct, depth 1-2, Section 5.1.2)
        task_families={"avoidance": "zones-avoidance"}),
    WorldSpec(
        name="doors", env_id="ltlrl/Doors-v0", bare_id="ltlrl/Doors-bare-v0",
        timeout=50, default_tasks=None, discount=0.94,
        entry_point=f"{_FACTORIES}:make_doors", bare_entry_point=f"{_FACTORIES}:bare_doors",
        world_options={"render_mode": None},
        # the door world has its own two tasks (Section 3.4) whatever family names the preset
        task_families={"avoidance": None, "partially-ordered": None}),
    WorldSpec(
        name="bootcamp", env_id="ltlrl/LTLBootcamp-v0", bare_id="ltlrl/LTLBootcamp-bare-v0",
        timeout=76, default_tasks="avoidance", discount=0.9,
        entry_point=f"{_FACTORIES}:make_bootcamp",
        bare_entry_point=f"{_FACTORIES}:bare_bootcamp",
        world_options={"propositions": _LETTERS, "render_mode": None},
        vector_class="ltlrl.envs.vector:BootcampVectorEnv"),
)}
WORLDS: Mapping[str, WorldSpec] = MappingProxyType(_WORLDS)
"""Every world by short name: the built-in ones, then those of ``ltlrl.register_world``."""


def add_world(spec: WorldSpec) -> None:
    """Add (or replace) a user world; ``ltlrl.envs.user.register_world`` is the way in."""
    if spec.module is None:
        raise ValueError("a user world records the module that registered it")
    _WORLDS[spec.name] = spec


def find_world(name_or_id: str) -> WorldSpec | None:
    """The world with this short name or Taskable id, or None."""
    if name_or_id in WORLDS:
        return WORLDS[name_or_id]
    return next((w for w in WORLDS.values() if w.env_id == name_or_id), None)


class _NativeVectorEntry:
    """``vector_entry_point`` of a world: its numpy vector env with the registry's defaults."""

    def __init__(self, world: WorldSpec) -> None:
        self.world = world

    def __call__(self, num_envs: int = 1, seed: int | None = None, **kwargs: Any) -> Any:
        world = self.world
        opts = world.options(kwargs)
        opts["tasks"] = opts["tasks"] or world.default_tasks
        opts["timeout"] = opts["timeout"] or world.timeout
        vector_class: Any = load_env_creator(str(world.vector_class))
        return vector_class(num_envs, seed=seed, **opts)


def register_worlds() -> None:
    """Register every world's ids once (idempotent: re-importing does not warn)."""
    for world in WORLDS.values():
        vector = _NativeVectorEntry(world) if world.vector_class else None
        for env_id, entry, vec in ((world.env_id, world.entry_point, vector),
                                   (world.bare_id, world.bare_entry_point, None)):
            if env_id not in registry:
                # The Taskable env is returned as is (no order/passive-checker wrappers), so
                # that its attributes (propositions, task, progressed) stay reachable; tests
                # run check_env on it.
                register(id=env_id, entry_point=entry, vector_entry_point=vec,
                         order_enforce=False, disable_env_checker=True)
