"""Your own gymnasium env as an ltlrl world: ``register_world`` and how runs find it again.

``register_world("cartpole", "CartPole-v1", label, ("left", "right"), tasks=[...],
timeout=200)`` adds a ``WorldSpec`` to ``ltlrl.envs.registry.WORLDS`` and registers the
gymnasium id ``ltlrl/cartpole-v0`` (the Taskable env), so that ``make_config``, ``ltlrl train
--env cartpole``, ``ltlrl evaluate``, ``ltlrl play --agent`` and sweeps take it like a built-in
world. The run's ``config.json`` records the module that made the call (``world_module``), and
loading the run imports that module again; so put the call in an importable module (a file
beside where you run ``ltlrl``, or your installed package), not in ``__main__``. An installed
package can also name the module under the ``ltlrl.worlds`` entry-point group (``cartpole =
"mypkg.worlds"``), which ltlrl imports when a run names an unknown world.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import inspect
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
from gymnasium.envs.registration import register, registry

from ..errors import UserError
from .registry import TASKABLE_OPTIONS, WORLDS, WorldSpec, add_world
from .taskable import Labeller, TaskableEnv

__all__ = ["ENTRY_POINT_GROUP", "ensure_world", "import_worlds", "register_world",
           "world_module"]

ENTRY_POINT_GROUP = "ltlrl.worlds"


class _UserWorld:
    """The gymnasium entry point of a registered world: its env wrapped as a Taskable env."""

    def __init__(self, name: str, env: str | Callable[..., gym.Env], labeller: Labeller,
                 propositions: tuple[str, ...], tasks: Any, timeout: int) -> None:
        self.name, self.env, self.labeller = name, env, labeller
        self.propositions, self.tasks, self.timeout = propositions, tasks, timeout

    def base(self, **options: Any) -> gym.Env:
        """The user's env itself, with its own options."""
        if isinstance(self.env, str):
            return gym.make(self.env, **options)
        return self.env(**options)

    def __call__(self, **kwargs: Any) -> TaskableEnv:
        o = {**TASKABLE_OPTIONS, **{k: v for k, v in kwargs.items() if k in TASKABLE_OPTIONS}}
        own = {k: v for k, v in kwargs.items() if k not in TASKABLE_OPTIONS}
        if o["render_mode"] is not None:
            own["render_mode"] = o["render_mode"]
        return TaskableEnv(self.base(**own), self.labeller, o["tasks"] or self.tasks,
                           task_observation=o["task_observation"],
                           propositions=self.propositions,
                           max_steps=o["timeout"] or self.timeout, task_seed=o["task_seed"])


def _caller_module() -> str:
    """The ``__name__`` of the module that called ``register_world``."""
    frame = inspect.currentframe()
    caller = frame.f_back.f_back if frame is not None and frame.f_back is not None else None
    return str(caller.f_globals.get("__name__", "__main__")) if caller is not None else "__main__"


def _register_id(env_id: str, entry: Callable[..., gym.Env]) -> None:
    """(Re-)register a gymnasium id, without its checker wrappers, as the built-in worlds."""
    if env_id in registry:
        del registry[env_id]
    register(id=env_id, entry_point=entry, order_enforce=False, disable_env_checker=True)


def register_world(name: str, env: str | Callable[..., gym.Env], labeller: Labeller,
                   propositions: Sequence[str], tasks: Any, timeout: int,
                   discount: float = 0.99, num_envs: int = 16) -> WorldSpec:
    """Make a gymnasium env (an id, or a callable returning the env) a world named ``name``.

    ``labeller(env, action)`` returns the propositions true after each step (it sees the
    user's env); ``tasks`` are the default tasks (a preset name, a formula, a list of formulas
    or a sampler), ``timeout`` the steps after which an episode is truncated, ``discount`` the
    PPO discount of its runs and ``num_envs`` their parallel envs.
    """
    if not name or "/" in name or any(c.isspace() for c in name):
        raise UserError(f"world name {name!r} must be a non-empty word without '/' or spaces")
    if name in WORLDS and WORLDS[name].module is None:
        raise UserError(f"{name!r} is a built-in world; choose another name")
    if not isinstance(timeout, int) or timeout <= 0:
        raise UserError(f"timeout must be a positive int (steps), got {timeout!r}")
    if not 0 <= discount <= 1:
        raise UserError(f"discount must lie in [0, 1], got {discount!r}")
    props = tuple(propositions)
    if not props:
        raise UserError("a world needs at least one proposition")
    entry = _UserWorld(name, env, labeller, props, tasks, timeout)
    try:
        entry(tasks=None).close()  # fail now, with the env's own message, not later
    except gym.error.Error as exc:
        raise UserError(f"world {name!r}: gymnasium cannot make env {env!r}: {exc}") from None
    env_id = f"ltlrl/{name}-v0"
    bare_id = env if isinstance(env, str) else f"ltlrl/{name}-bare-v0"
    _register_id(env_id, entry)
    if not isinstance(env, str):
        _register_id(bare_id, entry.base)
    spec = WorldSpec(name=name, env_id=env_id, bare_id=bare_id, timeout=timeout,
                     default_tasks=None, discount=discount, entry_point=entry,
                     bare_entry_point=entry.base, world_options=None, num_envs=num_envs,
                     task_families={"avoidance": None, "partially-ordered": None},
                     module=_caller_module())
    add_world(spec)
    return spec


def import_worlds(module: str) -> None:
    """Import ``module``, also from the current directory (as ``python -m`` would); a module
    that cannot be found is a UserError naming it."""
    if os.getcwd() not in sys.path:
        sys.path.append(os.getcwd())
    try:
        importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name is None or not (module == exc.name or module.startswith(exc.name + ".")):
            raise  # the module exists but imports something missing: its own error
        raise UserError(f"cannot import module {module!r} (no module {exc.name!r} in the "
                        "current folder or the installed packages)") from None


def ensure_world(name: str, module: str | None = None) -> None:
    """Make world ``name`` known: import ``module`` (the one a run recorded), else an
    installed package's ``ltlrl.worlds`` entry point of that name; error if still unknown."""
    if name in WORLDS:
        return
    if module and module != "__main__":
        try:
            import_worlds(module)
        except UserError as exc:
            raise UserError(f"world {name!r} is registered by module {module!r}: {exc}; run "
                            "from the folder that holds it or install its package") from None
    for entry in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        if name not in WORLDS and entry.name == name:
            entry.load()
    if name not in WORLDS:
        how = "ltlrl.register_world(...) in this process" if module == "__main__" else \
            "ltlrl.register_world (and `ltlrl --import MODULE`)"
        raise UserError(f"unknown env {name!r}; valid: {', '.join(WORLDS)}, or a world "
                        f"registered with {how}")


def world_module(spec: WorldSpec | None) -> str | None:
    """The module a run records to find ``spec`` again (None: built-in or ``__main__``)."""
    module = None if spec is None else spec.module
    return None if module in (None, "__main__") else module

