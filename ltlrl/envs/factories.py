"""Each world's Taskable env and bare world, built from keyword options (gymnasium entry points).

The options, their defaults, the time-outs and the default tasks come from
``ltlrl.envs.registry``; these functions only put the pieces together.
"""

from __future__ import annotations

from typing import Any

from ltlcore.tasks import FixedTasks

from .automaton import AutomatonTaskableEnv
from .bootcamp import LTLBootcamp
from .doors import LockingDoors
from .doors import default_tasks as default_door_tasks
from .letterworld import LetterWorld
from .registry import TASKABLE_OPTIONS, WORLDS, WorldSpec
from .taskable import TaskableEnv, events_labeller
from .zones import ZoneEnv, ZoneParams

__all__ = ["make_letterworld", "make_bootcamp", "make_doors", "make_zones", "bare_letterworld",
           "bare_bootcamp", "bare_doors", "bare_zones"]

_LETTERWORLD, _BOOTCAMP, _DOORS, _ZONES = (WORLDS[n] for n in
                                           ("letterworld", "bootcamp", "doors", "zones"))


def _taskable(spec: WorldSpec, world: Any, o: dict[str, Any], tasks: Any = None) -> TaskableEnv:
    """``world`` with the task options ``o`` (``tasks`` overrides the world's default tasks)."""
    source = o["tasks"] or tasks or spec.default_tasks
    assert source is not None, f"{spec.name} has no default tasks"
    common = {"task_observation": o["task_observation"],
              "max_steps": o["timeout"] or spec.timeout, "task_seed": o["task_seed"]}
    if o["automaton"]:
        return AutomatonTaskableEnv(world, events_labeller, source, automaton=o["automaton"],
                                    **common)
    return TaskableEnv(world, events_labeller, source, **common)


def _world_part(spec: WorldSpec, o: dict[str, Any]) -> dict[str, Any]:
    """The options of ``o`` that belong to the bare world."""
    return {k: o[k] for k in spec.world_options or {}}


def make_letterworld(**kwargs: Any) -> TaskableEnv:
    """LetterWorld as a Taskable env (options: ``WORLDS["letterworld"].taskable_options``)."""
    o = _LETTERWORLD.options(kwargs)
    return _taskable(_LETTERWORLD, LetterWorld(**_world_part(_LETTERWORLD, o)), o)


def make_bootcamp(**kwargs: Any) -> TaskableEnv:
    """LTLBootcamp as a Taskable env (options: ``WORLDS["bootcamp"].taskable_options``)."""
    o = _BOOTCAMP.options(kwargs)
    return _taskable(_BOOTCAMP, LTLBootcamp(**_world_part(_BOOTCAMP, o)), o)


def make_doors(**kwargs: Any) -> TaskableEnv:
    """The locking-door world as a Taskable env; default tasks: the paper's two, equally likely."""
    o = _DOORS.options(kwargs)
    world = LockingDoors(**_world_part(_DOORS, o))
    return _taskable(_DOORS, world, o, FixedTasks(default_door_tasks(), world.propositions))


def make_zones(**kwargs: Any) -> TaskableEnv:
    """ZoneEnv as a Taskable env: the Taskable options, ``params`` and any ``ZoneParams`` field
    by name (``render_size``, ``lidar_bins``, ...), which ``ZoneParams`` checks."""
    world_kwargs = {k: v for k, v in kwargs.items() if k not in TASKABLE_OPTIONS}
    o = {**TASKABLE_OPTIONS, **{k: v for k, v in kwargs.items() if k in TASKABLE_OPTIONS}}
    base = world_kwargs.pop("params", None)
    params = ZoneParams.from_options(world_kwargs, base, owner=_ZONES.env_id,
                                     also_allowed=(*TASKABLE_OPTIONS, "params"))
    return _taskable(_ZONES, ZoneEnv(params, render_mode=o["render_mode"]), o)


def bare_letterworld(**kwargs: Any) -> LetterWorld:
    """The bare LetterWorld (no task)."""
    return LetterWorld(**_LETTERWORLD.options(kwargs, bare=True))


def bare_bootcamp(**kwargs: Any) -> LTLBootcamp:
    """The bare LTLBootcamp (no task)."""
    return LTLBootcamp(**_BOOTCAMP.options(kwargs, bare=True))


def bare_doors(**kwargs: Any) -> LockingDoors:
    """The bare locking-door world (no task)."""
    return LockingDoors(**_DOORS.options(kwargs, bare=True))


def bare_zones(**kwargs: Any) -> ZoneEnv:
    """The bare ZoneEnv (no task)."""
    return ZoneEnv(**kwargs)
