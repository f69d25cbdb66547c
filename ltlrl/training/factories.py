"""Building a run's pieces: its vector env, model, optimiser and device, and the seeding.

``train`` and ``load_run`` call these unless they are given factories of their own (tests and
experiments plug in theirs through ``EnvFactory``/``ModelFactory``).
"""

from __future__ import annotations

import functools
import hashlib
import random
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from .. import artefacts
from ..errors import RunFileError, UserError
from .config import TrainConfig

if TYPE_CHECKING:
    from ..agents.model import ActorCritic

__all__ = ["EnvFactory", "ModelFactory", "make_envs", "sequence_envs", "acting_env_options",
           "sequence_model", "propositions_of", "model_config",
           "make_model", "resolve_device", "make_optimizer", "load_pretrained",
           "pretrained_digest", "seed_everything", "describe_parameters"]

EnvFactory = Callable[[TrainConfig, int], Any]        # (config, seed) -> VectorEnv


ModelFactory = Callable[[TrainConfig, Any], Any]      # (config, envs) -> model


def make_envs(config: TrainConfig, seed: int):
    """The run's vector env from ``ltlrl.envs.make_vec`` (short env names mapped to ids); a
    sequence method trains on ``make_sequence_vec`` (see ``sequence_envs``)."""
    from ..envs import WORLDS, make_vec
    from ..envs.user import ensure_world

    ensure_world(config.env, config.world_module)
    if config.spec.encoder == "sequence":
        return sequence_envs(config, seed)
    kwargs: dict[str, Any] = dict(tasks=config.env_tasks,
                                  task_observation=config.spec.task_observation)
    if config.task_streams == "shared":
        kwargs["task_seed"] = seed
    kwargs.update(config.env_kwargs)
    return make_vec(WORLDS[config.env].env_id, config.num_envs, seed=seed, **kwargs)


SEQUENCE_EPSILON_ACTIONS = 4
"""ε-actions of the env a sequence policy is evaluated in (the planner takes jumps 0..3)."""


def sequence_envs(config: TrainConfig, seed: int):
    """A sequence method's envs: the curriculum's ``SequenceVectorEnv`` for training; with
    ``env_kwargs["tasks"]`` (evaluation, ``ltlrl play``) the automaton-tracked formula env
    whose run the planner follows (the sequence env's own options dropped)."""
    from ..envs import WORLDS, make_vec
    from ..envs.sequence import make_sequence_vec

    kwargs = dict(config.env_kwargs)
    if "tasks" not in kwargs:
        return make_sequence_vec(config.env, config.num_envs, seed, **kwargs)
    kwargs = acting_env_options(config, kwargs)
    if config.task_streams == "shared":
        kwargs.setdefault("task_seed", seed)
    return make_vec(WORLDS[config.env].env_id, config.num_envs, seed=seed, **kwargs)


def acting_env_options(config: TrainConfig, kwargs: dict[str, Any]) -> dict[str, Any]:
    """Options of the formula env a run acts in (evaluation, ``ltlrl play``, videos): as given
    for most methods; for a sequence method without the sequence env's own options and with
    the automaton run observed, whose state the planner follows."""
    if config.spec.encoder != "sequence":
        return kwargs
    from ..envs.sequence import SEQUENCE_OPTIONS

    out = {k: v for k, v in kwargs.items() if k not in SEQUENCE_OPTIONS or k == "timeout"}
    if config.env == "letterworld":
        out.setdefault("map_mode", "fresh")
    jumps = SEQUENCE_EPSILON_ACTIONS if _discrete_world(config.env) else 1  # a Box: one
    given = kwargs.get("automaton")
    out["automaton"] = {**(given if isinstance(given, dict) else {}), "observe_run": True,
                        "letters": "one-hot", "epsilon_actions": jumps}
    out["task_observation"] = "full"
    return out


@functools.lru_cache(maxsize=16)
def _discrete_world(env: str) -> bool:
    """Whether the world's actions are Discrete (else a Box, whose ε-jump is one component)."""
    import gymnasium as gym

    from ..envs import WORLDS

    world = gym.make(WORLDS[env].bare_id)
    try:
        return isinstance(world.action_space, gym.spaces.Discrete)
    finally:
        world.close()


def propositions_of(envs) -> tuple[str, ...]:
    """The env's propositions, from the vector env or its first sub-env."""
    props = getattr(envs, "propositions", None)
    if props is None and hasattr(envs, "get_attr"):
        props = envs.get_attr("propositions")[0]
    if props is None:
        raise ValueError("the environment does not expose `propositions`")
    return tuple(props)


def model_config(config: TrainConfig):
    """The ``ModelConfig`` for the run's method (plus ``config.model`` overrides)."""
    from ..agents.model import ModelConfig
    spec = config.spec
    return ModelConfig(encoder=spec.encoder, recurrent=spec.recurrent, **config.model)


def make_model(config: TrainConfig, envs):
    """The run's actor-critic via ``build_model`` (+ the pretrained LTL module if given), on
    ``config.device``."""
    from ..agents.model import build_model
    device = resolve_device(config.device)
    if config.spec.encoder == "sequence":
        return sequence_model(config, envs).to(device)
    model = build_model(envs.single_observation_space, envs.single_action_space,
                        propositions_of(envs), model_config(config))
    if config.pretrained:
        load_pretrained(model, config.pretrained, config.freeze_ltl,
                        config.pretrained_columns or None)
    return model.to(device)


def sequence_model(config: TrainConfig, envs):
    """A sequence method's ``PlanningPolicy``: the actor-critic sized by the training env's
    spaces (a formula env, at evaluation, has no ``sequence`` entry: its layout is rebuilt)."""
    import gymnasium as gym

    from ..agents.model import build_model
    from ..agents.planner import PlanningPolicy
    from ..envs.sequence import SEQUENCE_OPTIONS, SequenceLayout

    props = propositions_of(envs)
    steps = int(config.env_kwargs.get("sequence_steps", SEQUENCE_OPTIONS["sequence_steps"]))
    layout = SequenceLayout(props, steps)
    space = envs.single_observation_space
    action_space = envs.single_action_space
    if "sequence" not in space.spaces:  # the formula env: the world's actions, its view
        if isinstance(action_space, gym.spaces.Discrete):
            action_space = gym.spaces.Discrete(int(action_space.n) - SEQUENCE_EPSILON_ACTIONS)
        else:  # a Box: its last component is the ε-jump
            action_space = gym.spaces.Box(action_space.low[:-1], action_space.high[:-1],
                                          dtype=action_space.dtype)
        space = gym.spaces.Dict({"obs": space["obs"], "sequence": layout.space()})
    net = build_model(space, action_space, props, model_config(config))
    return PlanningPolicy(net, layout, SEQUENCE_EPSILON_ACTIONS)


def resolve_device(name: str) -> torch.device:
    """``torch.device(name)``, refusing names torch does not know and unavailable devices."""
    try:
        device = torch.device(name)
    except (RuntimeError, TypeError) as exc:
        raise UserError(
            f"unknown device {name!r} ({exc}); use e.g. 'cpu', 'cuda', 'cuda:0'"
        ) from None
    if device.type == "cuda":
        if not torch.cuda.is_available():
            raise UserError(f"device {name!r} requested but CUDA is not available here; use 'cpu'")
        if device.index is not None and device.index >= torch.cuda.device_count():
            raise UserError(f"device {name!r} requested but only {torch.cuda.device_count()} "
                             "CUDA device(s) exist")
    elif device.type == "mps":
        if not (hasattr(torch.backends, "mps") and torch.backends.mps.is_available()):
            raise UserError(f"device {name!r} requested but MPS is not available here; use 'cpu'")
    elif device.type != "cpu":
        raise UserError(f"device {name!r} is not supported; use 'cpu', 'cuda[:N]' or 'mps'")
    return device


def make_optimizer(params, ppo) -> torch.optim.Adam:
    """Adam with the run's lr/eps; the fused implementation where torch has one (same update
    rule, one kernel for all parameters instead of a dozen small ops per tensor)."""
    try:
        return torch.optim.Adam(params, lr=ppo.lr, eps=ppo.adam_eps, fused=True)
    except (RuntimeError, TypeError, ValueError):  # fused unsupported for this device/dtype
        return torch.optim.Adam(params, lr=ppo.lr, eps=ppo.adam_eps)


def load_pretrained(model, path: str, freeze: bool,
                    columns: dict[str, str] | None = None) -> None:
    """Load an LTL module saved by ``ltlrl pretrain`` (or a shipped one, ``shipped:<name>``)
    into ``model``, optionally frozen, its input columns remapped by ``columns``."""
    from ..agents import transfer
    file = artefacts.resolve(path)
    if not file.is_file():
        raise RunFileError(path, "no such file (the --pretrained LTL module)")
    transfer.load_ltl_module(model, file, freeze=freeze, columns=columns)


def pretrained_digest(ref: str | None) -> str | None:
    """SHA-256 of the LTL module that ``ref`` (a path or ``shipped:<name>``) names; None when
    there is no ref or no such file. Runs record it, so that a run resumed or adopted with the
    module at another path can prove that it is the same module."""
    if not ref:
        return None
    try:
        file = artefacts.resolve(ref)
        return hashlib.sha256(file.read_bytes()).hexdigest() if file.is_file() else None
    except UserError:
        return None


def seed_everything(seed: int) -> np.random.Generator:
    """Seed torch, numpy and python; return the trainer's own minibatch generator."""
    torch.manual_seed(seed)
    np.random.seed(seed % 2**32)
    random.seed(seed)
    return np.random.default_rng(seed)


def describe_parameters(model: ActorCritic) -> str:
    """One line with the model's trainable parameter counts per module (the paper's ~10^4 LTL)."""
    counts = model.parameter_counts
    names = {"env": "env module", "ltl": "LTL module", "memory": "memory", "rl": "RL module",
             "total": "total"}
    return "model parameters: " + ", ".join(f"{names.get(k, k)} {v:,}" for k, v in counts().items())
