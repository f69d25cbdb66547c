"""Gymnasium environments for LTL instructions: the Taskable wrapper, the worlds, registration.

Importing this package registers the ids in ``ENV_IDS`` (and the bare worlds) with gymnasium;
``make_vec`` is the one way the trainer builds batched envs.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

from ltlcore.tasks import FixedTasks

from ..errors import UserError
from .bootcamp import LTLBootcamp
from .doors import LockingDoors
from .doors import default_tasks as default_door_tasks
from .letterworld import LetterWorld
from .spaces import FormulaSpace, GraphTaskObservation, TokenTaskObservation
from .taskable import TaskableEnv, events_labeller
from .zones import ZoneEnv

__all__ = [
    "ENV_IDS", "BARE_IDS", "DISCOUNTS", "TIMEOUTS", "make_vec", "make_letterworld", "make_bootcamp",
    "make_doors", "make_zones", "TaskableEnv", "FormulaSpace", "GraphTaskObservation", "TokenTaskObservation",
    "LetterWorld", "LTLBootcamp", "LockingDoors", "ZoneEnv", "events_labeller",
]

ENV_IDS: dict[str, str] = {
    "letterworld": "ltlrl/LetterWorld-v0",
    "bootcamp": "ltlrl/LTLBootcamp-v0",
    "zones": "ltlrl/ZoneEnv-v0",
    "doors": "ltlrl/Doors-v0",
}
BARE_IDS: dict[str, str] = {
    "letterworld": "ltlrl/LetterWorld-bare-v0",
    "bootcamp": "ltlrl/LTLBootcamp-bare-v0",
    "zones": "ltlrl/ZoneEnv-bare-v0",
    "doors": "ltlrl/Doors-bare-v0",
}
DISCOUNTS: dict[str, float] = {"letterworld": 0.94, "zones": 0.998, "bootcamp": 0.9, "doors": 0.94}
# LetterWorld and LTLBootcamp end when `time > 75` in the authors' code: 76 moves.
TIMEOUTS: dict[str, int] = {"letterworld": 76, "zones": 1000, "bootcamp": 76, "doors": 50}
# The paper's default task distribution per world (a preset name of ltlcore.tasks.preset).
DEFAULT_TASKS: dict[str, str] = {"letterworld": "avoidance", "bootcamp": "avoidance", "zones": "zones-avoidance"}

# task_seed: seed every sub-env's task stream alike (the same task sequence in each), as the
# authors' forked workers did; None: each env's stream comes from its own reset seed
_TASKABLE = {"tasks": None, "task_observation": "full", "timeout": None, "render_mode": None,
             "task_seed": None}
LETTERWORLD_OPTIONS = {**_TASKABLE, "size": 7, "letters": tuple("abcdefghijkl"), "copies": 2,
                       "map_mode": "fixed", "map_seed": None, "exclude_maps": None,
                       "pinned_map": None}
BOOTCAMP_OPTIONS = {**_TASKABLE, "propositions": tuple("abcdefghijkl")}
DOORS_OPTIONS = dict(_TASKABLE)


def _options(env_id: str, given: dict[str, Any], allowed: dict[str, Any]) -> dict[str, Any]:
    """Defaults updated with ``given``; an unknown keyword is an error naming the allowed ones."""
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise UserError(f"unknown option(s) {unknown} for {env_id}; allowed: {sorted(allowed)}")
    return {**allowed, **given}


def make_letterworld(**kwargs: Any) -> TaskableEnv:
    """LetterWorld as a Taskable env (options: see ``LETTERWORLD_OPTIONS``)."""
    o = _options(ENV_IDS["letterworld"], kwargs, LETTERWORLD_OPTIONS)
    world = LetterWorld(size=o["size"], letters=o["letters"], copies=o["copies"], map_mode=o["map_mode"],
                        map_seed=o["map_seed"], render_mode=o["render_mode"], exclude_maps=o["exclude_maps"],
                        pinned_map=o["pinned_map"])
    return TaskableEnv(world, events_labeller, o["tasks"] or DEFAULT_TASKS["letterworld"],
                       task_observation=o["task_observation"], max_steps=o["timeout"] or TIMEOUTS["letterworld"],
                       task_seed=o["task_seed"])


def make_bootcamp(**kwargs: Any) -> TaskableEnv:
    """LTLBootcamp as a Taskable env (options: see ``BOOTCAMP_OPTIONS``)."""
    o = _options(ENV_IDS["bootcamp"], kwargs, BOOTCAMP_OPTIONS)
    world = LTLBootcamp(propositions=o["propositions"], render_mode=o["render_mode"])
    return TaskableEnv(world, events_labeller, o["tasks"] or DEFAULT_TASKS["bootcamp"],
                       task_observation=o["task_observation"], max_steps=o["timeout"] or TIMEOUTS["bootcamp"],
                       task_seed=o["task_seed"])


def make_doors(**kwargs: Any) -> TaskableEnv:
    """The locking-door world as a Taskable env; default tasks: the paper's two, equally likely."""
    o = _options(ENV_IDS["doors"], kwargs, DOORS_OPTIONS)
    world = LockingDoors(render_mode=o["render_mode"])
    tasks = o["tasks"] or FixedTasks(default_door_tasks(), world.propositions)
    return TaskableEnv(world, events_labeller, tasks, task_observation=o["task_observation"],
                       max_steps=o["timeout"] or TIMEOUTS["doors"], task_seed=o["task_seed"])


def make_zones(**kwargs: Any) -> TaskableEnv:
    """ZoneEnv as a Taskable env (the world's own options, e.g. ``render_size``, pass through)."""
    taskable = dict(_TASKABLE)
    world_kwargs = {k: v for k, v in kwargs.items() if k not in taskable}
    o = {**taskable, **{k: v for k, v in kwargs.items() if k in taskable}}
    try:
        world = ZoneEnv(render_mode=o["render_mode"], **world_kwargs)
    except TypeError as exc:
        raise UserError(f"bad option for {ENV_IDS['zones']}: {exc}; Taskable options: {sorted(taskable)}") from exc
    return TaskableEnv(world, events_labeller, o["tasks"] or DEFAULT_TASKS["zones"],
                       task_observation=o["task_observation"], max_steps=o["timeout"] or TIMEOUTS["zones"],
                       task_seed=o["task_seed"])


def _bare_letterworld(**kwargs: Any) -> LetterWorld:
    """The bare LetterWorld (no task)."""
    allowed = {k: LETTERWORLD_OPTIONS[k] for k in ("size", "letters", "copies", "map_mode", "map_seed",
                                                   "render_mode", "exclude_maps", "pinned_map")}
    return LetterWorld(**_options(BARE_IDS["letterworld"], kwargs, allowed))


def _bare_bootcamp(**kwargs: Any) -> LTLBootcamp:
    """The bare LTLBootcamp (no task)."""
    return LTLBootcamp(**_options(BARE_IDS["bootcamp"], kwargs, {"propositions": tuple("abcdefghijkl"), "render_mode": None}))


def _bare_doors(**kwargs: Any) -> LockingDoors:
    """The bare locking-door world (no task)."""
    return LockingDoors(**_options(BARE_IDS["doors"], kwargs, {"render_mode": None}))


def _bare_zones(**kwargs: Any) -> ZoneEnv:
    """The bare ZoneEnv (no task)."""
    return ZoneEnv(**kwargs)


def _register_all() -> None:
    """Register every id once (idempotent: re-importing does not warn)."""
    entries = [
        (ENV_IDS["letterworld"], make_letterworld), (ENV_IDS["bootcamp"], make_bootcamp),
        (ENV_IDS["doors"], make_doors), (BARE_IDS["letterworld"], _bare_letterworld),
        (BARE_IDS["bootcamp"], _bare_bootcamp), (BARE_IDS["doors"], _bare_doors),
        (ENV_IDS["zones"], make_zones), (BARE_IDS["zones"], _bare_zones),
    ]
    for env_id, entry in entries:
        if env_id not in registry:
            # The Taskable env is returned as is (no order/passive-checker wrappers), so that its
            # attributes (propositions, task, progressed) stay reachable; run check_env in tests.
            register(id=env_id, entry_point=entry, order_enforce=False, disable_env_checker=True)


_register_all()


def make_vec(env_id: str, num_envs: int, seed: int | None = None, **kwargs: Any):
    """A batched env: the native numpy one where it exists, else a ``SyncVectorEnv`` (same-step autoreset).

    ``env_id`` is a registered id or a short name of ``ENV_IDS``; ``seed`` seeds the first reset
    (sub-env ``i`` gets ``seed + i``, as gymnasium's vector envs do).
    """
    from .vector import make_vec as _make_vec

    return _make_vec(env_id, num_envs, seed=seed, **kwargs)
