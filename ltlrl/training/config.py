"""Typed training configuration and the paper's PPO presets (Appendix Tables 3-5).

``make_config(env, tasks, method, **overrides)`` gives a :class:`TrainConfig` whose PPO part is
exactly the paper's hyperparameters for that (environment, method, task family); every field
can still be overridden. Unknown names raise ``ValueError`` listing the valid ones.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Literal, cast, get_args

from ..agents.ppo import PPOConfig
from ..artefacts import MODULE_ENVS, default_module, shipped_modules
from ..envs.registry import WORLDS
from ..envs.user import ensure_world, world_module
from ..errors import UserError

if TYPE_CHECKING:
    from ..agents.model import Encoder

Method = Literal["gnn", "gru", "lstm", "gnn-pre", "gru-pre", "gru-noprog", "no-ltl", "myopic",
                 "seq"]
TaskStreams = Literal["shared", "independent"]

ENVS = tuple(WORLDS)
TASK_FAMILIES = ("avoidance", "partially-ordered")
METHODS: tuple[str, ...] = get_args(Method)
TASK_STREAMS: tuple[str, ...] = get_args(TaskStreams)


@dataclass(frozen=True)
class MethodSpec:
    """How a method name maps onto a model and an observation mode."""

    encoder: Encoder        # model's LTL module: gnn | gru | lstm | none | myopic | sequence
    task_observation: str   # env's task observation: full | none | partial | drop (sequence
                            # methods train on ltlrl.envs.sequence and evaluate with "full")
    recurrent: bool         # memory after the env module (GRU baseline, No LTL)
    pretrained: bool        # the "pre" variants: the LTL module comes from `ltlrl pretrain`
    preset_column: str      # the column of the paper's tables


METHOD_SPECS: dict[str, MethodSpec] = {
    "gnn": MethodSpec("gnn", "full", False, False, "GNN_prog"),
    "gru": MethodSpec("gru", "full", False, False, "GRU_prog"),
    "lstm": MethodSpec("lstm", "full", False, False, "LSTM_prog"),
    "gnn-pre": MethodSpec("gnn", "full", False, True, "GNN_prog^pre"),
    "gru-pre": MethodSpec("gru", "full", False, True, "GRU_prog^pre"),
    "gru-noprog": MethodSpec("gru", "none", True, False, "GRU"),
    "no-ltl": MethodSpec("none", "drop", True, False, "No LTL"),
    "myopic": MethodSpec("myopic", "partial", False, False, "Myopic"),
    # beyond the paper: DeepLTL-style reach-avoid sequences, trained by curriculum, planned
    # from the task's LDBA at test time (ltlrl/envs/sequence.py, ltlrl/agents/planner.py)
    "seq": MethodSpec("sequence", "full", False, False, "seq (DeepLTL's LetterWorld settings)"),
}


# ModelConfig defaults that changed, newest first: a config.json older than ``before`` (its
# config_version), of a method and env that ``applies`` to, was made with ``defaults``.
LEGACY_MODEL_DEFAULTS: tuple[tuple[int, Callable[[MethodSpec, str], bool], dict[str, Any]],
                             ...] = (
    # 5 (2026-12-18): continuous actions (ZoneEnv) through the authors' Gaussian head
    (5, lambda spec, env: env == "zones", {"gaussian_head": "independent"}),
    # 4 (2026-12-18): the recurrent baselines' memory is as wide as the env module's output
    (4, lambda spec, env: spec.recurrent, {"memory_size": 128}),
    # 3 (2026-12-15): padded-last RNNs pad PPO minibatches to the rollout's longest formula
    (3, lambda spec, env: spec.encoder in ("gru", "lstm"), {"rnn_padding": "minibatch"}),
    # 2: n-ary operators nested to the left
    (2, lambda spec, env: True, {"nesting": "right"}),
)

# Env defaults that changed, newest first: a config.json older than ``before``, of an env that
# ``applies`` to, was made with ``env_kwargs`` of ``defaults``.
LEGACY_ENV_DEFAULTS: tuple[tuple[int, Callable[[str], bool], dict[str, Any]], ...] = (
    # 6 (2026-12-21): ZoneEnv's robot calibrated to Safety Gym's Point robot (docs/zones.md)
    (6, lambda env: env == "zones", {"robot": "simple"}),
)


@dataclass
class TrainConfig:
    """Everything one training run needs; saved as ``config.json`` in the run directory."""

    env: str = "letterworld"
    """The world: a built-in one's short name, or one of ``ltlrl.register_world``."""
    world_module: str | None = None
    """The module that registers ``env`` (``ltlrl.register_world``), imported before the env
    is built; None for the built-in worlds."""
    tasks: str = "avoidance"
    """Task family (avoidance, partially-ordered) or another ``ltlcore.tasks`` preset name."""
    method: Method = "gnn"
    """The paper's method: which LTL module, task observation and memory the agent has."""
    frames: int = 20_000_000
    """Environment frames to train for."""
    seed: int = 1
    """Random seed of the model, the envs and the tasks."""
    num_envs: int = 16
    """Parallel environments (the world's default, as torch-ac's procs)."""
    out: str = "runs/default"
    """The run directory."""
    pretrained: str | None = None
    """LTL module saved by ``ltlrl pretrain`` (``ltl_module.pt``), for the ``-pre`` methods."""
    freeze_ltl: bool = False
    """Keep the pretrained LTL module fixed."""
    pretrained_columns: dict[str, str] = field(default_factory=dict)
    """Move the pretrained module to other propositions: each target token named here reads
    the input column of the saved token it maps to (``ltlrl.agents.transfer.remap_columns``);
    empty: every token reads its own."""
    device: str = "cpu"
    """Torch device (``cpu``, ``cuda``, ``cuda:1``, ...)."""
    threads: int = 1
    """Torch threads."""
    checkpoint_every: int = 10
    """Updates between checkpoints (and one at the end)."""
    log_every: int = 1
    """Updates between log rows."""
    progress_bar: bool = True
    """Show a progress bar (the CLI's ``--no-progress`` hides it)."""
    tensorboard: bool = True
    """Write TensorBoard logs (the CLI's ``--no-tensorboard`` skips them)."""
    eval_every: int = 0
    """Updates between evaluations during training (``eval.csv``, ``best_model.pt``); 0: none."""
    eval_tasks: str = "iid"
    """Task split of those evaluations: iid, depth, conjuncts or a task preset name."""
    eval_episodes: int = 20
    """Episodes per evaluation during training."""
    eval_maps: Literal["train", "fresh"] = "train"
    """LetterWorld maps of those evaluations: the training map, or fresh unseen ones."""
    task_streams: TaskStreams = "shared"
    """``shared``: every parallel env draws the same task sequence, as the authors' forked
    workers did (their copies of Python's ``random`` were identical); ``independent``: one task
    stream per env."""
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    """Extra keyword arguments for the env."""
    model: dict[str, Any] = field(default_factory=dict)
    """Extra ``ModelConfig`` fields (``encoder`` and ``recurrent`` follow the method)."""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """The PPO hyperparameters (the paper's preset unless overridden)."""
    preset: str = ""
    """Which table column the PPO part came from."""
    config_version: int = 6
    """Which ModelConfig and env defaults the run was made with (``LEGACY_MODEL_DEFAULTS``,
    ``LEGACY_ENV_DEFAULTS``): a
    config.json without this field is version 1, and an older one is read with the defaults
    of its time."""

    @property
    def env_tasks(self) -> str | None:
        """The task distribution handed to the env (None: the env's own default).

        The paper's families are sized for LetterWorld's 12 letters; a world whose tasks
        differ says so in its ``WorldSpec.task_families`` (ZoneEnv, the door world).
        """
        return WORLDS[self.env].env_tasks(self.tasks)

    @property
    def spec(self) -> MethodSpec:
        """The method's model/observation settings."""
        return METHOD_SPECS[self.method]

    @property
    def steps_per_env(self) -> int:
        """Rollout length per env (steps_per_update / num_envs)."""
        return self.ppo.steps_per_update // self.num_envs

    def validate(self) -> TrainConfig:
        """Check names and sizes; raise ValueError naming what is wrong and what is allowed."""
        ensure_world(self.env, self.world_module)
        check_name("tasks", self.tasks, TASK_FAMILIES, allow_other=True)
        check_name("method", self.method, METHODS)
        check_name("task_streams", self.task_streams, TASK_STREAMS)
        if self.spec.pretrained and not self.pretrained:
            raise UserError(f"method {self.method!r} needs --pretrained PATH (an LTL module "
                             f"saved by `ltlrl pretrain`): no shipped module fits env "
                             f"{self.env!r} with {self.tasks!r} tasks "
                             f"(shipped: {', '.join(shipped_modules()) or 'none'}, for "
                             f"{', '.join(MODULE_ENVS)})")
        fixed = sorted(set(self.model) & {"encoder", "recurrent"})
        if fixed:
            raise UserError(f"model fields {fixed} follow the method; choose another --method")
        if self.freeze_ltl and not self.pretrained:
            raise UserError("--freeze-ltl needs --pretrained PATH")
        if self.pretrained_columns:
            if not self.pretrained:
                raise UserError("pretrained_columns needs a pretrained LTL module")
            if not all(isinstance(k, str) and isinstance(v, str)
                       for k, v in self.pretrained_columns.items()):
                raise UserError("pretrained_columns must map token names to token names, got "
                                f"{self.pretrained_columns!r}")
        for name in ("frames", "num_envs", "threads", "checkpoint_every", "log_every",
                     "eval_episodes"):
            if getattr(self, name) <= 0:
                raise UserError(f"{name} must be positive, got {getattr(self, name)}")
        if self.eval_every < 0:
            raise UserError(f"eval_every must be 0 (no evaluation) or positive, got "
                            f"{self.eval_every}")
        ppo = self.ppo
        if ppo.steps_per_update % self.num_envs:
            raise UserError(f"steps_per_update ({ppo.steps_per_update}) must be a multiple of "
                             f"num_envs ({self.num_envs})")
        if self.steps_per_env % ppo.recurrence:
            raise UserError(f"steps per env ({self.steps_per_env}) must be a multiple of "
                             f"recurrence ({ppo.recurrence})")
        if ppo.epochs <= 0 or ppo.minibatch_size <= 0 or ppo.lr <= 0:
            raise UserError("epochs, minibatch_size and lr must be positive")
        if not 0 <= ppo.discount <= 1 or not 0 <= ppo.gae_lambda <= 1:
            raise UserError("discount and gae_lambda must lie in [0, 1]")
        return self

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return asdict(self)

    def to_json(self) -> str:
        """The config as pretty JSON (what config.json holds)."""
        return json.dumps(self.to_dict(), indent=2, sort_keys=True)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TrainConfig:
        """Rebuild from :meth:`to_dict` output (or a whole ``config.json``: its run-format
        stamp is ignored here, ``ltlrl.training.runfiles.read_config`` checks it); unknown
        keys and values of the wrong type are a :class:`UserError` naming them."""
        data = {k: v for k, v in data.items() if k not in ("run_format", "ltlrl_version")}
        data.setdefault("task_streams", "independent")  # runs from before the option had these
        version = data.setdefault("config_version", 1)
        spec = METHOD_SPECS.get(str(data.get("method")))
        for before, applies, defaults in LEGACY_MODEL_DEFAULTS:
            if version < before and spec is not None and applies(spec, str(data.get("env"))):
                data["model"] = {**defaults, **data.get("model", {})}
        for before, env_applies, env_defaults in LEGACY_ENV_DEFAULTS:
            if version < before and env_applies(str(data.get("env"))):
                data["env_kwargs"] = {**env_defaults, **data.get("env_kwargs", {})}
        ppo = data.pop("ppo", {})
        if not isinstance(ppo, dict):
            raise UserError(f"config field 'ppo' must be an object of PPO fields, got {ppo!r}")
        ppo = PPOConfig(**_typed(PPOConfig, _known(PPOConfig, ppo, "ppo"), "ppo"))
        return cls(ppo=ppo, **_typed(cls, _known(cls, data, "config"), "config"))


def _known(cls: type, data: dict[str, Any], what: str) -> dict[str, Any]:
    """``data`` if all its keys are fields of ``cls``, else UserError naming the strays."""
    names = {f.name for f in dataclasses.fields(cls)}
    stray = sorted(set(data) - names)
    if stray:
        raise UserError(f"unknown {what} field(s) {stray}; valid: {sorted(names)}")
    return data


def _expected_types(field: dataclasses.Field) -> tuple[type, ...]:
    """The JSON types a field accepts, read off its default."""
    if field.default is None:
        return (str, type(None))
    if field.default is dataclasses.MISSING:
        return (type(field.default_factory()),)  # type: ignore[misc,operator]
    if isinstance(field.default, float):
        return (int, float)
    return (type(field.default),)


def _typed(cls: type, data: dict[str, Any], what: str) -> dict[str, Any]:
    """``data`` if each value has its field's type (bools are not ints), else UserError."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key, value in data.items():
        want = _expected_types(fields[key])
        if not isinstance(value, want) or (isinstance(value, bool) and bool not in want):
            names = " or ".join("null" if t is type(None) else t.__name__ for t in want)
            raise UserError(f"{what} field {key!r} must be {names}, got {value!r}")
    return data


def check_name(kind: str, value: str, valid: tuple[str, ...], allow_other: bool = False) -> None:
    """Raise ValueError if ``value`` is not among ``valid`` (unless ``allow_other``)."""
    if value not in valid and not allow_other:
        raise UserError(f"unknown {kind} {value!r}; valid: {', '.join(valid)}")


# --------------------------------------------------------------------------- the paper's tables

# Table 3 (LetterWorld; same for Avoidance and Partially-Ordered): only epochs, minibatch and
# lr differ between columns.
_LETTER_COLUMNS = {
    # method: (epochs, minibatch, lr)
    "gnn-pre": (4, 256, 3e-4), "gru-pre": (8, 256, 3e-4), "gnn": (4, 256, 3e-4),
    # Myopic: Table 3 says lr 1e-4, but the authors' command (and so their curves) used 1e-3
    "gru": (8, 256, 3e-4), "lstm": (8, 256, 3e-4), "myopic": (8, 256, 1e-3),
    "gru-noprog": (4, 1024, 3e-4), "no-ltl": (4, 1024, 3e-4),
    # not in the paper: DeepLTL's published LetterWorld settings (8 epochs, minibatch 256,
    # discount 0.94 = the world's); the rest as the other LetterWorld columns
    "seq": (8, 256, 3e-4),
}

# Table 4 (ZoneEnv, Avoidance only): columns GNN_prog^pre, GNN_prog, Myopic.
_ZONE_COLUMNS = {"gnn-pre": 2048, "gnn": 2048, "myopic": 1024}   # minibatch sizes

# Table 5 (LTLBootcamp pretraining): (a) Avoidance, (b) Partially-Ordered; GNN_prog, GRU_prog.
_BOOTCAMP: dict[tuple[str, str], dict[str, Any]] = {
    ("avoidance", "gnn"): dict(epochs=2, lr=1e-3, gae_lambda=0.5, clip=0.1),
    ("avoidance", "gru"): dict(epochs=2, lr=1e-3, gae_lambda=0.5, clip=0.1),
    ("partially-ordered", "gnn"): dict(epochs=2, lr=1e-3, gae_lambda=0.5, clip=0.1),
    ("partially-ordered", "gru"): dict(epochs=4, lr=3e-3, gae_lambda=0.95, clip=0.2),
}


def preset(env: str, tasks: str, method: str) -> tuple[PPOConfig, str]:
    """The paper's PPO hyperparameters for (env, tasks, method) and a note naming the source."""
    ensure_world(env)
    check_name("method", method, METHODS)
    spec = METHOD_SPECS[method]
    recurrence = 4 if spec.recurrent else 1
    if env in ("letterworld", "doors") or WORLDS[env].module is not None:
        epochs, minibatch, lr = _LETTER_COLUMNS[method]
        other = "the door world" if env == "doors" else repr(env)
        source = "Table 3 (LetterWorld)" if env == "letterworld" else \
            f"Table 3 (LetterWorld; the paper has no table for {other})"
        return PPOConfig(steps_per_update=2048, epochs=epochs, minibatch_size=minibatch,
                         discount=WORLDS[env].discount, lr=lr, gae_lambda=0.95,
                         entropy_coef=0.01,
                         recurrence=recurrence), f"{source}, column {spec.preset_column}"
    if env == "zones":
        column = method if method in _ZONE_COLUMNS else "gnn"
        source = f"Table 4 (ZoneEnv), column {METHOD_SPECS[column].preset_column}"
        if column != method:
            source += f" (the paper has no ZoneEnv column for {spec.preset_column})"
        return PPOConfig(
            steps_per_update=65536,
            epochs=10,
            minibatch_size=_ZONE_COLUMNS[column],
            discount=WORLDS[env].discount,
            lr=3e-4,
            gae_lambda=0.95,
            entropy_coef=0.003,
            recurrence=recurrence,
        ), source
    if spec.encoder == "sequence":
        raise UserError(f"method {method!r} needs a world with an env observation, not {env!r}")
    family = tasks if tasks in TASK_FAMILIES else "avoidance"
    encoder = "gru" if spec.encoder in ("gru", "lstm") else "gnn"
    row = _BOOTCAMP[(family, encoder)]
    part = "(a) Avoidance" if family == "avoidance" else "(b) Partially-Ordered"
    source = f"Table 5 {part} (LTLBootcamp), column {METHOD_SPECS[encoder].preset_column}"
    if method not in ("gnn", "gru"):
        source += f" (used for {method})"
    return PPOConfig(steps_per_update=8192, minibatch_size=1024, discount=WORLDS[env].discount,
                     entropy_coef=0.01, recurrence=recurrence, **row), source


def make_config(env: str = "letterworld", tasks: str = "avoidance", method: str = "gnn",
                ppo_overrides: dict[str, Any] | None = None, **overrides: Any) -> TrainConfig:
    """A validated :class:`TrainConfig` with the paper's preset for (env, tasks, method)."""
    ensure_world(env, overrides.get("world_module"))
    overrides.setdefault("world_module", world_module(WORLDS[env]))
    ppo, source = preset(env, tasks, method)
    unknown = set(ppo_overrides or {}) - {f.name for f in dataclasses.fields(PPOConfig)}
    if unknown:
        raise UserError(f"unknown PPO field(s) {sorted(unknown)}; valid: "
                         f"{[f.name for f in dataclasses.fields(PPOConfig)]}")
    ppo = dataclasses.replace(ppo, **(ppo_overrides or {}))
    # steps per update split as num_envs x steps_per_env, as torch-ac's procs x frames_per_proc
    overrides.setdefault("num_envs", WORLDS[env].num_envs)
    if method in METHOD_SPECS and METHOD_SPECS[method].pretrained \
            and overrides.get("pretrained") is None:
        overrides["pretrained"] = default_module(env, tasks, METHOD_SPECS[method].encoder)
    if env == "letterworld" and method in METHOD_SPECS \
            and METHOD_SPECS[method].encoder == "sequence":
        # the sequence curriculum draws a new map every episode (DeepLTL's LetterWorld)
        overrides["env_kwargs"] = {"map_mode": "fresh", **overrides.get("env_kwargs", {})}
    _known(TrainConfig, overrides, "config")
    return TrainConfig(env=env, tasks=tasks, method=cast(Method, method), ppo=ppo, preset=source,
                       **overrides).validate()
