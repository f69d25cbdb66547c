"""Gymnasium environments for LTL instructions: the Taskable wrapper, the worlds, registration.

Importing this package registers every world of ``ltlrl.envs.registry.WORLDS`` with gymnasium
(the Taskable id and the bare world's); ``make_vec`` is the one way the trainer builds batched
envs, and ``gym.make_vec(id, n)`` gives the same native numpy vector env where one exists.
"""

from __future__ import annotations

from .bootcamp import LTLBootcamp
from .doors import LockingDoors
from .factories import make_bootcamp, make_doors, make_letterworld, make_zones
from .letterworld import LetterWorld
from .registry import WORLDS, WorldSpec, find_world, register_worlds
from .spaces import FormulaSpace, GraphTaskObservation, TokenTaskObservation
from .taskable import TaskableEnv, events_labeller
from .vector import make_vec
from .zones import ZoneEnv

__all__ = [
    "WORLDS", "WorldSpec", "find_world", "ENV_IDS", "BARE_IDS", "make_vec", "make_letterworld",
    "make_bootcamp", "make_doors", "make_zones", "TaskableEnv", "FormulaSpace",
    "GraphTaskObservation", "TokenTaskObservation", "LetterWorld", "LTLBootcamp", "LockingDoors",
    "ZoneEnv", "events_labeller",
]

#: Taskable id by short name (a view of ``WORLDS``)
ENV_IDS: dict[str, str] = {name: w.env_id for name, w in WORLDS.items()}
#: bare world id by short name (a view of ``WORLDS``)
BARE_IDS: dict[str, str] = {name: w.bare_id for name, w in WORLDS.items()}

register_worlds()
