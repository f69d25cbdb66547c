"""Evaluating trained runs on task distributions: the paper's Table 1 with confidence intervals.

``evaluate(run, tasks="depth", episodes=100)`` plays a fixed number of episodes per run and
returns an :class:`EpisodeStats`; ``aggregate`` pools runs (seeds) into means with 90%
confidence intervals; ``format_table`` prints them in the paper's "total (discounted)" style.
``evaluate_formulas(run, "suite.ltl")`` plays each formula of a formula file; a task that is not
co-safe plays in the automaton-tracked env and is scored by its accepting visits.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import torch

from ltlcore import parse
from ltlcore import tasks as ltl_tasks
from ltlcore.formula_file import FormulaLine, read_formula_file
from ltlcore.hierarchy import is_cosafe

from .agents.policy import Actor, ActResult
from .errors import UserError

if TYPE_CHECKING:
    from .training.checkpoint import Run

SPLITS = ("iid", "depth", "conjuncts")
MAP_SPLITS = ("train", "fresh")

# two-sided 90% Student-t quantiles t_{0.95, df}, df = 1..30 (beyond: the normal 1.645)
_T95 = (6.314, 2.920, 2.353, 2.132, 2.015, 1.943, 1.895, 1.860, 1.833, 1.812, 1.796, 1.782,
        1.771, 1.761, 1.753, 1.746, 1.740, 1.734, 1.729, 1.725, 1.721, 1.717, 1.714, 1.711,
        1.708, 1.706, 1.703, 1.701, 1.699, 1.697)


@dataclass
class EpisodeStats:
    """Per-episode outcomes of one run on one task distribution."""

    run: str
    split: str
    rewards: list[float]
    discounted: list[float]
    lengths: list[int]
    satisfied: list[bool]
    falsified: list[bool]
    visits: list[int] = field(default_factory=list)
    """Accepting visits per episode (infinite tasks, in the automaton-tracked env)."""

    def summary(self) -> dict[str, float]:
        """Means over episodes (steps to success averaged over successful episodes only); for
        infinite tasks also the accepting visits and the share of episodes never violated."""
        n = len(self.rewards)
        wins = [l for l, s in zip(self.lengths, self.satisfied) if s]
        out = {
            "episodes": n,
            "total_reward": float(np.mean(self.rewards)),
            "discounted_return": float(np.mean(self.discounted)),
            "success_rate": float(np.mean(self.satisfied)),
            "violation_rate": float(np.mean(self.falsified)),
            "mean_steps_to_success": float(np.mean(wins)) if wins else math.nan,
        }
        if self.visits:
            out["accepting_visits"] = float(np.mean(self.visits))
            out["never_violated"] = 1.0 - out["violation_rate"]
        return out


def task_sampler(config: Any, split: str, propositions: Sequence[str]) -> Any:
    """The sampler for ``split`` of a run's config: ``iid`` is the training distribution
    (None: the env's own default), ``depth``/``conjuncts`` the paper's larger tasks of the
    run's family, anything else a task preset by name."""
    if split == "iid":
        name = config.env_tasks
        return None if name is None else ltl_tasks.preset(name, propositions)
    if split in ("depth", "conjuncts"):
        return ltl_tasks.preset(f"{config.tasks}-{split}", propositions)
    try:
        return ltl_tasks.preset(split, propositions)
    except ValueError:
        raise UserError(f"unknown evaluation split {split!r}; valid: {', '.join(SPLITS)} "
                         f"or a task preset ({', '.join(ltl_tasks.preset_names())})") from None


def _quotas(episodes: int, num_envs: int) -> np.ndarray:
    """Episodes each env must finish, so that short episodes are not over-represented."""
    base, extra = divmod(episodes, num_envs)
    return np.array([base + (i < extra) for i in range(num_envs)])


def evaluate(run: Any, tasks: str | Any = "iid", episodes: int = 100, seed: int | None = None,
             num_envs: int = 16, deterministic: bool = False, formula: str | Any = None,
             recorder: Any = None, maps: str = "train") -> EpisodeStats:
    """Play ``episodes`` episodes of ``run``'s policy on a task split, a sampler or one formula.

    ``maps`` (LetterWorld): ``"train"`` plays on the run's training map (fixed mode: the map drawn
    from the run's seed, whatever ``seed`` is), ``"fresh"`` on a new map every episode that is
    not the training map. ``seed`` defaults to the run's own seed. A ``formula`` that is not
    co-safe plays in the automaton-tracked env (as does every task of a run trained in it);
    where the run has no ε-actions (it trained on co-safe tasks, or is a random walk over its
    world's actions) the env takes each open ε-jump at once (``eager_epsilon``).
    """
    from .training.factories import make_envs, propositions_of

    if episodes <= 0:
        raise UserError(f"episodes must be positive, got {episodes}")
    config = run.config
    seed = config.seed if seed is None else seed
    num_envs = max(1, min(num_envs, episodes))
    probe = make_envs(dataclasses.replace(config, num_envs=1), seed)
    props = propositions_of(probe)
    probe.close()
    infinite = False
    if formula is not None:
        f = parse(formula) if isinstance(formula, str) else formula
        sampler, split, infinite = ltl_tasks.FixedTasks((f,)), str(formula), not is_cosafe(f)
    elif isinstance(tasks, str):
        sampler, split = task_sampler(config, tasks, props), tasks
    else:
        sampler, split = tasks, getattr(tasks, "name", type(tasks).__name__)
    env_kwargs = dict(config.env_kwargs)
    if sampler is not None:
        env_kwargs["tasks"] = sampler
    env_kwargs.update(map_options(run, maps))
    if infinite and not env_kwargs.get("automaton"):
        # a run trained without ε-actions: the env takes the jumps (a planner takes its own)
        env_kwargs["automaton"] = {"eager_epsilon": not hasattr(run.model, "planner")}
    # episodes of independent tasks, whatever stream the run trained with
    envs = make_envs(dataclasses.replace(config, num_envs=num_envs, env_kwargs=env_kwargs,
                                         task_streams="independent"), seed)
    try:
        with torch.random.fork_rng():
            torch.manual_seed(seed)
            return _play(run, envs, _quotas(episodes, num_envs), split, seed, deterministic,
                         recorder)
    finally:
        envs.close()


def training_maps(run: Any) -> list[np.ndarray]:
    """The LetterWorld map a fixed-map run trained on (empty when maps were drawn per episode):
    read from the environments saved in its checkpoint, else drawn again from its seed."""
    from .training import checkpoint as ckpt
    from .training.factories import make_envs

    config = run.config
    if config.env != "letterworld" or config.env_kwargs.get("map_mode", "fixed") != "fixed":
        return []
    saved = Path(getattr(run, "path", "")) / "checkpoint.pt"
    if saved.is_file():
        envs = ckpt.load_checkpoint(saved).get("envs")
        if envs is not None:
            return [pickle.loads(envs).maps()[0]]
    probe = make_envs(dataclasses.replace(config, num_envs=1), config.seed)
    probe.reset()
    grid = probe.maps()[0]
    probe.close()
    return [grid]


def map_options(run: Any, maps: str) -> dict[str, Any]:
    """LetterWorld env options that put evaluation on the training map or on unseen ones."""
    config = run.config
    if maps not in MAP_SPLITS:
        raise UserError(f"unknown map split {maps!r}; valid: {', '.join(MAP_SPLITS)}")
    if config.env != "letterworld":
        if maps == "fresh":
            raise UserError(f"maps='fresh' is for LetterWorld, not {config.env!r}")
        return {}
    if maps == "fresh":
        return {"map_mode": "fresh", "map_seed": None, "pinned_map": None,
                "exclude_maps": training_maps(run)}
    pinned = (
        config.env_kwargs.get("map_seed") is not None
        or config.env_kwargs.get("pinned_map") is not None
    )
    if config.env_kwargs.get("map_mode", "fixed") == "fixed" and not pinned:
        return {"pinned_map": training_maps(run)[0]}
    return {}


def _play(run: Run, envs: Any, quotas: np.ndarray, split: str, seed: int, deterministic: bool,
          recorder: Any) -> EpisodeStats:
    """Step ``envs`` until every env has finished its quota of episodes."""
    model: Actor = run.model
    gamma = run.config.ppo.discount
    n = len(quotas)
    label = "random policy" if isinstance(run.model, RandomPolicy) else str(run.path)
    stats = EpisodeStats(label, split, [], [], [], [], [])
    obs, _ = envs.reset(seed=seed)
    state, start = model.initial_state(n), np.ones(n, dtype=bool)
    ret, disc, length = np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int64)
    done_count = np.zeros(n, dtype=np.int64)
    while (done_count < quotas).any():
        with torch.no_grad():
            res = model.act(obs, state, start, deterministic=deterministic)
        obs, reward, term, trunc, infos = envs.step(model.clip_actions(res.actions))
        if recorder is not None:
            recorder(envs, infos)
        ret += reward
        disc += reward * gamma ** length
        length += 1
        ended = np.asarray(term) | np.asarray(trunc)
        for i in np.flatnonzero(ended):
            if done_count[i] < quotas[i]:
                sat, fal = _outcome(infos, int(i))
                if _final(infos, "automaton_state", int(i)) is not None:  # an infinite task
                    stats.visits.append(int(_final(infos, "accepting_visits", int(i))))
                stats.rewards.append(float(ret[i]))
                stats.discounted.append(float(disc[i]))
                stats.lengths.append(int(length[i]))
                stats.satisfied.append(sat)
                stats.falsified.append(fal)
                done_count[i] += 1
            ret[i] = disc[i] = 0.0
            length[i] = 0
        state, start = res.state, ended
    return stats


class RandomPolicy:
    """Uniformly random actions: the reference row of the paper's Table 6 (an ``Actor``)."""

    def __init__(self, action_space: gym.Space, seed: int = 0):
        self.space = action_space
        self.space.seed(seed)

    def initial_state(self, batch: int) -> None:
        """No memory."""
        return None

    def act(self, obs: Mapping[str, Any], state: torch.Tensor | None = None,
            done_mask: Any = None, deterministic: bool = False) -> ActResult:
        """One uniformly drawn action per observation (log-probs and values are zeros)."""
        batch = len(obs["task"]) if "task" in obs else len(obs["obs"])
        actions = np.stack([self.space.sample() for _ in range(batch)])
        zeros = np.zeros(batch, dtype=np.float32)
        return ActResult(actions, zeros, zeros, None)

    def clip_actions(self, actions: np.ndarray) -> np.ndarray:
        """Drawn from the space, so already valid."""
        return actions


def random_run(run: Any) -> Any:
    """A copy of ``run`` whose policy acts uniformly at random (same env, map, tasks and
    discount: the run's path is kept so that evaluation finds its training map)."""
    from .training.factories import make_envs

    probe = make_envs(dataclasses.replace(run.config, num_envs=1), run.config.seed)
    policy = RandomPolicy(probe.single_action_space, run.config.seed)
    probe.close()
    return dataclasses.replace(run, model=policy)


def _outcome(infos: dict, i: int) -> tuple[bool, bool]:
    """(satisfied, falsified) of env i's finished episode, from the vector env's infos."""
    values = []
    for key in ("satisfied", "falsified"):
        if key in infos:
            values.append(bool(np.asarray(infos[key])[i]))
            continue
        final = infos.get("final_info", {})
        if isinstance(final, dict) and key in final:
            values.append(bool(np.asarray(final[key])[i]))
        else:
            values.append(False)
    return values[0], values[1]


def _final(infos: dict, key: str, i: int) -> Any:
    """Env i's ``key`` in the info of its ended episode (None where it has none)."""
    final = infos.get("final_info", {})
    if isinstance(final, dict) and key in final and bool(np.asarray(final.get(f"_{key}",
                                                                             True))[i]):
        value = np.asarray(final[key], dtype=object)[i]
        return None if value is None else value
    return None


def evaluate_formulas(run: Any, formulas: str | Path | Sequence[FormulaLine],
                      episodes: int = 100, seed: int | None = None, deterministic: bool = False,
                      maps: str = "train") -> list[tuple[FormulaLine, EpisodeStats]]:
    """Each formula of a formula file (or of its parsed lines), played for ``episodes``
    episodes; infinite tasks in the automaton-tracked env."""
    lines = read_formula_file(formulas) if isinstance(formulas, (str, Path)) else list(formulas)
    return [(line, evaluate(run, episodes=episodes, seed=seed, deterministic=deterministic,
                            formula=line.formula, maps=maps))
            for line in lines]


def t_quantile_90(df: int) -> float:
    """Two-sided 90% Student-t quantile for ``df`` degrees of freedom."""
    if df <= 0:
        return math.nan
    return _T95[df - 1] if df <= len(_T95) else 1.645


def mean_ci(values: Iterable[float]) -> tuple[float, float]:
    """Mean and half-width of the 90% confidence interval (NaN width for one value)."""
    arr = np.array([v for v in values if not math.isnan(v)], dtype=float)
    if arr.size == 0:
        return math.nan, math.nan
    if arr.size == 1:
        return float(arr[0]), math.nan
    half = t_quantile_90(arr.size - 1) * arr.std(ddof=1) / math.sqrt(arr.size)
    return float(arr.mean()), float(half)


def aggregate(results: Sequence[EpisodeStats]) -> dict[str, dict[str, float]]:
    """Pool runs (seeds): per metric, the mean of the runs' means and its 90% CI."""
    summaries = [r.summary() for r in results]
    table: dict[str, dict[str, float]] = {}
    for key in ("total_reward", "discounted_return", "success_rate", "violation_rate",
                "mean_steps_to_success", "accepting_visits", "never_violated"):
        if key not in summaries[0]:
            continue
        mean, half = mean_ci(s[key] for s in summaries)
        table[key] = {"mean": mean, "ci90": half}
    table["runs"] = {"mean": float(len(results)), "ci90": math.nan}
    table["episodes"] = {"mean": float(sum(s["episodes"] for s in summaries)), "ci90": math.nan}
    return table


def _cell(entry: dict[str, float], digits: int = 3) -> str:
    mean, half = entry["mean"], entry["ci90"]
    if math.isnan(mean):
        return "-"
    return f"{mean:.{digits}f}" + ("" if math.isnan(half) else f" ± {half:.{digits}f}")


def format_table(rows: dict[str, dict[str, dict[str, float]]]) -> str:
    """A text table, one row per label: total reward (discounted return) and the rates."""
    head = ("", "total reward", "discounted return", "success", "violation", "steps to success")
    body = [head] + [
        (label, _cell(t["total_reward"]), _cell(t["discounted_return"]),
         _cell(t["success_rate"]), _cell(t["violation_rate"]),
         _cell(t["mean_steps_to_success"], 1))
        for label, t in rows.items()
    ]
    widths = [max(len(r[i]) for r in body) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in body]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
