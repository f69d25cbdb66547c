"""Evaluation during training: every ``eval_every`` updates, play ``eval_episodes`` episodes on
the ``eval_tasks`` split, append a row to ``eval.csv`` (and TensorBoard's ``eval/`` scalars) and
keep the best policy so far as ``best_model.pt`` beside ``model.pt``.

"Best" is the highest mean discounted return. A resumed run drops the rows after the checkpoint
it resumes from; if ``best_model.pt`` came after that checkpoint it is removed too (its
timeline was discarded) and the next evaluation starts the best afresh.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

from ..errors import UserError
from .config import TrainConfig
from .runfiles import save_model

__all__ = ["BEST_FILE", "EVAL_COLUMNS", "EVAL_FILE", "PeriodicEvaluation", "evaluation_of",
           "read_eval_log"]

EVAL_FILE = "eval.csv"
BEST_FILE = "best_model.pt"
EVAL_COLUMNS = ("update", "frames", "episodes", "success_rate", "violation_rate",
                "total_reward", "discounted_return", "mean_steps_to_success")
METRIC = "discounted_return"


def read_eval_log(out: Path) -> list[dict[str, float]]:
    """The rows of ``out/eval.csv`` as numbers (empty without the file)."""
    path = Path(out) / EVAL_FILE
    if not path.is_file():
        return []
    with open(path, newline="") as handle:
        return [{k: float(v) if v else math.nan for k, v in row.items()}
                for row in csv.DictReader(handle)]


def _write_rows(path: Path, rows: list[dict[str, Any]]) -> None:
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=EVAL_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def _best_updates(out: Path) -> int | None:
    """The update at which ``best_model.pt`` was saved (None without one)."""
    from .runfiles import read_model_file
    path = out / BEST_FILE
    return int(read_model_file(path)[0]["updates"]) if path.is_file() else None


class PeriodicEvaluation:
    """Evaluates the policy in training every ``config.eval_every`` updates."""

    def __init__(self, config: TrainConfig, out: Path, propositions: tuple[str, ...],
                 resumed_update: int | None) -> None:
        from ..evaluation import MAP_SPLITS, task_sampler
        if config.eval_maps not in MAP_SPLITS:
            raise UserError(f"unknown eval_maps {config.eval_maps!r}; valid: "
                            f"{', '.join(MAP_SPLITS)}")
        if config.eval_maps == "fresh" and config.env != "letterworld":
            raise UserError(f"eval_maps 'fresh' is for LetterWorld, not {config.env!r}")
        task_sampler(config, config.eval_tasks, propositions)  # a bad split fails now
        self.config, self.out = config, out
        self.path = out / EVAL_FILE
        self.best = self._restart(resumed_update)
        self._writer: Any = None

    def _restart(self, resumed_update: int | None) -> float:
        """The best score so far, after dropping what a resumed run will redo."""
        if resumed_update is None:
            self.path.unlink(missing_ok=True)
            (self.out / BEST_FILE).unlink(missing_ok=True)
            return -math.inf
        kept = [r for r in read_eval_log(self.out) if r["update"] <= resumed_update]
        _write_rows(self.path, [{k: _cell(k, v) for k, v in r.items()} for r in kept])
        saved = _best_updates(self.out)
        if saved is None or saved > resumed_update:
            (self.out / BEST_FILE).unlink(missing_ok=True)
            return -math.inf
        return max((r[METRIC] for r in kept), default=-math.inf)

    def due(self, updates: int) -> bool:
        """Whether the policy is evaluated after update ``updates``."""
        return updates % self.config.eval_every == 0

    def __call__(self, model: Any, updates: int, frames: int) -> dict[str, float]:
        """Evaluate ``model`` now: write its row, its scalars and, if best, ``best_model.pt``."""
        from ..evaluation import evaluate
        from .checkpoint import Run
        config = self.config
        model.eval()
        stats = evaluate(Run(config, model, self.out), config.eval_tasks,
                         episodes=config.eval_episodes, maps=config.eval_maps)
        row = {"update": updates, "frames": frames, **stats.summary()}
        new = not self.path.is_file()
        with open(self.path, "a", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=EVAL_COLUMNS, extrasaction="ignore")
            if new:
                writer.writeheader()
            writer.writerow({k: _cell(k, v) for k, v in row.items()})
        self._scalars(row, frames)
        if row[METRIC] > self.best:
            self.best = row[METRIC]
            save_model(model, config, self.out / BEST_FILE, frames, updates)
        return row

    def _scalars(self, row: dict[str, float], frames: int) -> None:
        """TensorBoard scalars ``eval/<metric>`` (when the run writes TensorBoard logs)."""
        if not self.config.tensorboard:
            return
        if self._writer is None:
            from torch.utils.tensorboard import SummaryWriter
            self._writer = SummaryWriter(log_dir=str(self.out / "tb"))
        for key, value in row.items():
            if key not in ("update", "frames") and not math.isnan(float(value)):
                self._writer.add_scalar(f"eval/{key}", value, frames)
        self._writer.flush()

    def close(self) -> None:
        """Close the TensorBoard writer."""
        if self._writer is not None:
            self._writer.close()


def _cell(key: str, value: float) -> Any:
    """A CSV cell: counters as ints, NaN empty, other numbers in full."""
    if isinstance(value, float) and math.isnan(value):
        return ""
    return int(value) if key in ("update", "frames", "episodes") else repr(float(value))


def evaluation_of(config: TrainConfig, out: Path, envs: Any,
                  resumed_update: int | None) -> PeriodicEvaluation | None:
    """The run's periodic evaluation (None when ``eval_every`` is 0, the default)."""
    if not config.eval_every:
        return None
    from .factories import propositions_of
    return PeriodicEvaluation(config, out, propositions_of(envs), resumed_update)
