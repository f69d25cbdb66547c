"""Experiment files: a small TOML file that names the runs behind one paper figure or table.

``load_experiment("experiments/fig3.toml", scale="local")`` reads and checks the file (an unknown
key, a bad method or a TOML syntax error is a ``ValueError`` naming the file and, for syntax,
the line with a caret); ``expand(experiment)`` turns it into :class:`Trial` objects, the
LTLBootcamp pretraining trials first. The format is described in docs/sweeps.md.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..training.config import METHOD_SPECS, TrainConfig, check_name, make_config

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 only
    import tomli as tomllib

_TOP_KEYS = {"name", "description", "env", "tasks", "methods", "seeds", "frames", "ppo",
             "env_options", "train", "overrides", "variants", "evaluation", "pretraining",
             "report", "scales"}
_TRAIN_KEYS = {"num_envs", "checkpoint_every", "log_every", "task_streams", "threads", "model",
               "tensorboard", "device", "freeze_ltl", "pretrained_columns", "world_module"}
_OVERRIDE_KEYS = {"seeds", "frames", "ppo", "env_options", "train"}
_VARIANT_KEYS = {"method", "seeds", "frames", "ppo", "env_options", "train", "pretraining"}
_VARIANT_NAME = re.compile(r"[a-z0-9]+(-[a-z0-9]+)*")
_EVAL_KEYS = {"splits", "episodes", "maps", "seed", "deterministic", "suites", "greedy_suites"}
_PRETRAIN_KEYS = {"frames", "tasks", "ppo", "env_options", "train", "per_seed", "encoders"}
_PRETRAIN_ENCODER_KEYS = {"frames", "ppo", "env_options", "train"}
_REPORT_KEYS = {"metric", "smoothing", "reference", "points", "points_source", "at", "table"}


@dataclass(frozen=True)
class Evaluation:
    """Table-1 style evaluation of each trained trial: splits × map splits, episodes each."""

    splits: tuple[str, ...] = ("iid",)
    episodes: int = 100
    maps: tuple[str, ...] = ("train",)
    seed: int = 2024
    deterministic: bool = False
    suites: tuple[tuple[str, tuple[tuple[int, str], ...]], ...] = ()
    """Formula files, each as (name, its (line, formula text) pairs): every formula played
    for ``episodes`` episodes per map split (``ltlrl evaluate --formulas``)."""
    greedy_suites: bool = False
    """Also play every suite with greedy actions (``--deterministic``: the Gaussian's mean,
    the most likely discrete action), as DeepLTL evaluates on ZoneEnv."""

    def files(self) -> list[str]:
        """The result file of each (split, maps) pair and of each (suite, maps) pair (and
        policy mode)."""
        modes = (False, True) if self.greedy_suites else (False,)
        return [f"eval-{s}-{m}.json" for s in self.splits for m in self.maps] + \
            [suite_file(name, m, greedy) for greedy in modes
             for name, _ in self.suites for m in self.maps]


def suite_file(name: str, maps: str, greedy: bool = False) -> str:
    """The result file of formula suite ``name`` evaluated on ``maps`` (with greedy actions,
    where the evaluation also plays those)."""
    return f"suite-{name}-{maps}{'-greedy' if greedy else ''}.json"


@dataclass(frozen=True)
class Trial:
    """One training run of a sweep: a TrainConfig's worth of settings and its evaluation."""

    name: str
    env: str
    tasks: str
    method: str
    seed: int
    frames: int
    ppo: dict[str, Any] = field(default_factory=dict)
    env_options: dict[str, Any] = field(default_factory=dict)
    train: dict[str, Any] = field(default_factory=dict)
    pretrained_from: str | None = None    # the pretraining trial whose LTL module this one loads
    evaluation: Evaluation | None = None

    @property
    def is_pretraining(self) -> bool:
        return self.env == "bootcamp"

    def config(self, out: str | Path, pretrained: str | Path | None = None) -> TrainConfig:
        """The validated TrainConfig of this trial, writing into ``out``."""
        options = {"checkpoint_every": 10, "tensorboard": False, "threads": 1, **self.train}
        return make_config(self.env, self.tasks, self.method, ppo_overrides=dict(self.ppo),
                           frames=self.frames, seed=self.seed, out=str(out),
                           pretrained=None if pretrained is None else str(pretrained),
                           progress_bar=False, env_kwargs=dict(self.env_options), **options)

    def to_dict(self) -> dict[str, Any]:
        return _without_later_defaults(dataclasses.asdict(self))


def _without_later_defaults(data: dict[str, Any]) -> dict[str, Any]:
    """``data`` without the evaluation keys added later, where they have their defaults (an
    empty ``suites``, ``greedy_suites`` off): the records of trials made before those keys
    existed describe the same trials."""
    evaluation = data.get("evaluation")
    if evaluation:
        if not evaluation["suites"]:
            del evaluation["suites"]
        if not evaluation.get("greedy_suites", True):
            del evaluation["greedy_suites"]
    return data


@dataclass(frozen=True)
class Experiment:
    """A parsed experiment file (after its scale was applied)."""

    name: str
    description: str
    env: str
    tasks: tuple[str, ...]
    methods: tuple[str, ...]
    seeds: tuple[int, ...]
    frames: int
    ppo: dict[str, Any]
    env_options: dict[str, Any]
    train: dict[str, Any]
    overrides: dict[str, dict[str, Any]]
    evaluation: Evaluation | None
    pretraining: dict[str, Any] | None
    report: dict[str, Any]
    source: str = ""
    scale: str | None = None
    variants: dict[str, dict[str, Any]] = field(default_factory=dict)

    def base_method(self, name: str) -> str:
        """The method that ``name`` (a method or a variant of one) trains."""
        return self.variants[name]["method"] if name in self.variants else name

    def to_dict(self) -> dict[str, Any]:
        return _without_later_defaults(dataclasses.asdict(self))


def load_experiment(path: str | Path, scale: str | None = None,
                    overrides: dict[str, Any] | None = None) -> Experiment:
    """Read ``path``, apply ``[scales.<scale>]`` and then ``overrides`` (both merged key by key
    into the file's tables), and check everything; errors are ValueErrors naming the file."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"no experiment file {path}")
    text = path.read_text()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(_syntax_error(path, text, exc)) from None
    try:
        return _build(data, path, scale, overrides or {})
    except (ValueError, TypeError) as exc:
        raise UserError(f"{path}: {exc}") from None


def _syntax_error(path: Path, text: str, exc: Exception) -> str:
    """tomllib's message with the offending line and a caret under the column."""
    found = re.search(r"line (\d+), column (\d+)", str(exc))
    if not found:
        return f"{path}: {exc}"
    line, col = int(found[1]), int(found[2])
    source = text.splitlines()[line - 1] if 0 < line <= len(text.splitlines()) else ""
    return f"{path}:{line}:{col}: {exc}\n  {source}\n  {' ' * (col - 1)}^"


def merge(base: dict[str, Any], extra: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``extra`` merged in, tables key by key, other values replaced."""
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _known(table: dict[str, Any], valid: set[str], where: str) -> dict[str, Any]:
    stray = sorted(set(table) - valid)
    if stray:
        raise UserError(f"unknown key(s) {stray} in {where}; valid: {sorted(valid)}")
    return table


def _table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise UserError(f"{where}{key} must be a table, got {value!r}")
    return value


def _names(value: Any, key: str) -> tuple[str, ...]:
    items = (value,) if isinstance(value, str) else value
    if not isinstance(items, (list, tuple)) or not items or \
            not all(isinstance(x, str) for x in items):
        raise UserError(f"{key} must be a name or a non-empty list of names, got {value!r}")
    return tuple(items)


def _seeds(value: Any, key: str = "seeds") -> tuple[int, ...]:
    """``seeds = 3`` means seeds 1, 2, 3; a list names them."""
    if isinstance(value, int) and not isinstance(value, bool) and value > 0:
        return tuple(range(1, value + 1))
    if isinstance(value, list) and value and all(isinstance(s, int) for s in value) \
            and len(set(value)) == len(value):
        return tuple(value)
    raise UserError(f"{key} must be a positive count or a list of distinct integers, "
                     f"got {value!r}")


def _positive(value: Any, key: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
        raise UserError(f"{key} must be a positive integer, got {value!r}")
    return value


def _build(data: dict[str, Any], path: Path, scale: str | None,
           overrides: dict[str, Any]) -> Experiment:
    scales = _table(data, "scales", "")
    if scale is not None:
        if scale not in scales:
            raise UserError(f"no scale {scale!r}; the file defines: "
                             f"{', '.join(sorted(scales)) or 'none'}")
        data = merge(data, scales[scale])
    data = merge(data, overrides)
    _known(data, _TOP_KEYS, "the file")
    for missing in ("env", "methods", "frames"):
        if missing not in data:
            raise UserError(f"missing key {missing!r}")
    methods = _names(data["methods"], "methods")
    variants = _variants(_table(data, "variants", ""))
    for method in methods:
        check_name("method", method, (*METHOD_SPECS, *variants))
    train = _known(_table(data, "train", ""), _TRAIN_KEYS, "[train]")
    per_method = _table(data, "overrides", "")
    for method, table in per_method.items():
        check_name("method in [overrides]", method, methods)
        _known(table, _OVERRIDE_KEYS, f"[overrides.{method}]")
        if "seeds" in table:
            _seeds(table["seeds"], f"overrides.{method}.seeds")
    evaluation = None
    if "evaluation" in data:
        ev = _known(_table(data, "evaluation", ""), _EVAL_KEYS, "[evaluation]")
        evaluation = Evaluation(
            splits=_names(ev.get("splits", ["iid"]), "evaluation.splits"),
            episodes=_positive(ev.get("episodes", 100), "evaluation.episodes"),
            maps=_names(ev.get("maps", ["train"]), "evaluation.maps"),
            seed=int(ev.get("seed", 2024)),
            deterministic=_flag(ev.get("deterministic", False), "evaluation.deterministic"),
            suites=_suites(ev.get("suites", []), path.parent),
            greedy_suites=_flag(ev.get("greedy_suites", False), "evaluation.greedy_suites"))
        _check_evaluation(evaluation, str(data["env"]))
    pretraining = None
    if "pretraining" in data:
        pretraining = _known(_table(data, "pretraining", ""), _PRETRAIN_KEYS, "[pretraining]")
        _positive(pretraining.get("frames"), "pretraining.frames")
        _check_pretraining_encoders(_table(pretraining, "encoders", "pretraining."))
    elif any(METHOD_SPECS[variants.get(m, {}).get("method", m)].pretrained for m in methods):
        raise UserError("a *-pre method needs a [pretraining] table (its frames at least)")
    name = data.get("name", path.stem)
    if scale is not None:
        name = f"{name}-{scale}"
    experiment = Experiment(
        name=name, description=str(data.get("description", "")), env=str(data["env"]),
        tasks=_names(data.get("tasks", "avoidance"), "tasks"), methods=methods,
        seeds=_seeds(data.get("seeds", 1)), frames=_positive(data["frames"], "frames"),
        ppo=_table(data, "ppo", ""), env_options=_table(data, "env_options", ""), train=train,
        overrides=per_method, evaluation=evaluation, pretraining=pretraining,
        report=_known(_table(data, "report", ""), _REPORT_KEYS, "[report]"),
        source=str(path), scale=scale, variants=variants)
    for trial in expand(experiment):   # every trial's config must build
        trial.config(Path("runs") / experiment.name / trial.name,
                     "pretrained.pt" if trial.pretrained_from else None)
    return experiment


def _variants(table: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """``[variants.<name>]``: a method under another name with settings of its own (an
    ablation); ``method`` names the method, the other keys are those of ``[overrides]`` plus
    ``pretraining`` (the LTLBootcamp run a ``*-pre`` variant loads, if it differs)."""
    for name in table:
        spec = _known(_table(table, name, "variants."), _VARIANT_KEYS, f"[variants.{name}]")
        if name in METHOD_SPECS:
            raise UserError(f"variant {name!r} has the name of a method; name it for what it "
                            f"changes (e.g. {name}-right-nesting)")
        if not _VARIANT_NAME.fullmatch(name):
            raise UserError(f"variant name {name!r} must be lower-case words joined by '-' "
                            "(it is part of the trial's folder name)")
        if "method" not in spec:
            raise UserError(f"[variants.{name}] needs method = \"<the method it varies>\"")
        check_name(f"method of [variants.{name}]", spec["method"], tuple(METHOD_SPECS))
        if "seeds" in spec:
            _seeds(spec["seeds"], f"variants.{name}.seeds")
        if "pretraining" in spec:
            if not METHOD_SPECS[spec["method"]].pretrained:
                raise UserError(f"[variants.{name}] has a pretraining table, but "
                                f"{spec['method']!r} loads no pretrained module")
            _known(_table(spec, "pretraining", f"variants.{name}."), _PRETRAIN_ENCODER_KEYS,
                   f"[variants.{name}.pretraining]")
    return table


def _check_pretraining_encoders(encoders: dict[str, Any]) -> None:
    """``[pretraining.encoders.<encoder>]`` tables: an encoder's own frames, ppo, ... ."""
    pretrained = sorted({spec.encoder for spec in METHOD_SPECS.values() if spec.pretrained})
    for encoder, table in encoders.items():
        check_name("encoder in [pretraining.encoders]", encoder, tuple(pretrained))
        table = _known(_table(encoders, encoder, "pretraining.encoders."),
                       _PRETRAIN_ENCODER_KEYS, f"[pretraining.encoders.{encoder}]")
        if "frames" in table:
            _positive(table["frames"], f"pretraining.encoders.{encoder}.frames")


def _suites(value: Any, folder: Path) -> tuple[tuple[str, tuple[tuple[int, str], ...]], ...]:
    """``evaluation.suites``: formula files relative to the experiment file, read now (a trial
    records its formulas, so a changed file is evaluated again)."""
    from ltlcore.formula_file import FormulaFileError, read_formula_file

    if not isinstance(value, list) or not all(isinstance(x, str) for x in value):
        raise UserError(f"evaluation.suites must be a list of formula files, got {value!r}")
    suites = []
    for name in value:
        path = folder / name
        if not path.is_file():
            raise UserError(f"evaluation.suites: no formula file {name!r} next to the "
                             f"experiment file (looked for {path})")
        try:
            lines = read_formula_file(path)
        except FormulaFileError as exc:
            raise UserError(f"evaluation.suites: {exc}") from None
        suites.append((path.stem, tuple((line.line, line.text) for line in lines)))
    if len({n for n, _ in suites}) != len(suites):
        raise UserError(f"evaluation.suites: two files share a name: {value!r}")
    return tuple(suites)


def _check_evaluation(evaluation: Evaluation, env: str) -> None:
    """Refuse split and map names that evaluation would only reject after training."""
    from ltlcore.tasks import preset_names

    from ..evaluation import MAP_SPLITS, SPLITS
    for split in evaluation.splits:
        check_name("evaluation split", split, (*SPLITS, *preset_names()))
    for maps in evaluation.maps:
        check_name("evaluation maps", maps, MAP_SPLITS)
        if maps == "fresh" and env != "letterworld":
            raise UserError(f"evaluation maps 'fresh' is for LetterWorld, not {env!r}")
    if evaluation.greedy_suites and (evaluation.deterministic or not evaluation.suites):
        raise UserError("evaluation.greedy_suites plays the suites again with greedy actions: "
                        "it needs suites, and deterministic = false (else they would be played "
                        "greedily twice)")


def _flag(value: Any, key: str) -> bool:
    """A TOML boolean; anything else (a string "false", a number) is refused."""
    if not isinstance(value, bool):
        raise UserError(f"{key} must be true or false, got {value!r}")
    return value


def _trial_name(env: str, tasks: str, method: str, seed: int) -> str:
    return f"{env}-{tasks}-{method}-s{seed}"


def pretraining_trial(experiment: Experiment, tasks: str, encoder: str, seed: int,
                      variant: str | None = None) -> Trial:
    """The LTLBootcamp run whose LTL module the ``<encoder>-pre`` trials of ``tasks`` load:
    ``[pretraining]``, then ``[pretraining.encoders.<encoder>]`` over it, then a variant's
    own ``pretraining`` table (its run is then named for the variant)."""
    spec = experiment.pretraining or {}
    family = spec.get("tasks", tasks)
    seed = seed if spec.get("per_seed", True) else 1
    layers = [spec, spec.get("encoders", {}).get(encoder, {})]
    own = experiment.variants.get(variant or "", {}).get("pretraining")
    if own is not None:
        layers.append(own)
    frames = _last(layers, "frames")
    label = encoder
    if own is not None:  # gnn-pre-right-nesting's pretraining: bootcamp-...-gnn-right-nesting-s1
        base = experiment.base_method(variant or "")
        label += "-" + (variant[len(base) + 1:] if variant and variant.startswith(base + "-")
                        else variant or "")
    return Trial(name=_trial_name("bootcamp", family, label, seed), env="bootcamp",
                 tasks=family, method=encoder, seed=seed, frames=frames,
                 ppo=_layered(layers, "ppo"), env_options=_layered(layers, "env_options"),
                 train=_layered(layers, "train"))


def _last(layers: list[dict[str, Any]], key: str) -> Any:
    """The value of ``key`` in the last layer that sets it."""
    return next(layer[key] for layer in reversed(layers) if key in layer)


def _layered(layers: list[dict[str, Any]], key: str) -> dict[str, Any]:
    """Table ``key`` of each layer merged over the ones before (tables key by key)."""
    out: dict[str, Any] = {}
    for layer in layers:
        out = merge(out, layer.get(key, {}))
    return out


def expand(experiment: Experiment) -> list[Trial]:
    """Every trial of the experiment: pretraining trials first (each once), then tasks ×
    methods × seeds in the file's order."""
    pretrain: dict[str, Trial] = {}
    trials: list[Trial] = []
    for tasks in experiment.tasks:
        for name in experiment.methods:
            method = experiment.base_method(name)
            variant = experiment.variants.get(name, {})
            shared = {"frames": experiment.frames, "ppo": experiment.ppo,
                      "env_options": experiment.env_options, "train": experiment.train}
            layers = [shared, variant, experiment.overrides.get(name, {})]
            frames = _last(layers, "frames")
            seeds = _seeds(_last([{"seeds": list(experiment.seeds)}, *layers], "seeds"))
            for seed in seeds:
                source = None
                if METHOD_SPECS[method].pretrained:
                    pre = pretraining_trial(experiment, tasks, METHOD_SPECS[method].encoder, seed,
                                            name if variant else None)
                    pretrain.setdefault(pre.name, pre)
                    source = pre.name
                trials.append(Trial(
                    name=_trial_name(experiment.env, tasks, name, seed), env=experiment.env,
                    tasks=tasks, method=method, seed=seed, frames=_positive(frames, "frames"),
                    ppo=_layered(layers, "ppo"), env_options=_layered(layers, "env_options"),
                    train=_layered(layers, "train"), pretrained_from=source,
                    evaluation=experiment.evaluation))
    return [*pretrain.values(), *trials]
