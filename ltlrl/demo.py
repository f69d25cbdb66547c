"""The README's main job: a few minutes, end to end, on a laptop-class CPU.

Pretrains a GNN LTL module on LTLBootcamp, transfers it into a GNN_prog agent trained on
LetterWorld's Avoidance tasks, evaluates the agent (and a random policy) on i.i.d. tasks and on
the larger, unseen ↑depth / ↑conjuncts tasks, prints the tables, writes them to
``OUT/results.md`` (and the success rates to ``OUT/results.json``) and plots the learning curve.
The demo is deterministic: the same budgets and seed give the same tables on every run.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import UserError
from .evaluation import SPLITS, aggregate, evaluate, format_table, random_run
from .experiments.plotting import plot_runs
from .training.config import make_config
from .training.trainer import pretrain, train


@dataclass
class DemoConfig:
    """Budgets of the demo (frames are environment steps)."""

    out: str = "runs/demo"
    """Output folder (emptied first if an earlier demo made it)."""
    tasks: str = "avoidance"
    """Task family of the pretraining, the training and the evaluation."""
    # LTLBootcamp's GNN reaches its plateau (~0.8) by about 0.25M frames
    pretrain_frames: int = 250_000
    """Frames of the LTLBootcamp pretraining."""
    train_frames: int = 300_000
    """Frames of the LetterWorld training."""
    episodes: int = 100
    """Evaluation episodes per split, for the agent and for the random policy."""
    seed: int = 1
    """Seed of both runs and of the evaluation."""
    progress_bar: bool = True
    """Show the progress bars."""


_MARKER = ".ltlrl-demo"


def _fresh_output(out: Path) -> Path:
    """The demo's folder, emptied if an earlier demo made it; refuse any other existing folder."""
    if out.exists():
        if not (out / _MARKER).is_file():
            raise UserError(f"{out} exists and was not made by `ltlrl demo`; "
                            "choose another --out")
        print(f"replacing the previous demo output in {out}/")
        shutil.rmtree(out)
    out.mkdir(parents=True)
    (out / _MARKER).touch()
    return out


def run_demo(cfg: DemoConfig) -> dict[str, dict]:
    """Pretrain, train, evaluate and plot; return ``{split: {row label: table}}``."""
    out = _fresh_output(Path(cfg.out))
    common: dict[str, Any] = {"seed": cfg.seed, "progress_bar": cfg.progress_bar}
    print(f"[1/4] pretraining a GNN LTL module on LTLBootcamp ({cfg.pretrain_frames:,} frames)")
    pre_cfg = make_config("bootcamp", cfg.tasks, "gnn", frames=cfg.pretrain_frames,
                          out=str(out / "pretrain"), **common)
    _, module = pretrain(pre_cfg)
    print(f"[2/4] training GNN_prog^pre on LetterWorld ({cfg.train_frames:,} frames)")
    train_cfg = make_config("letterworld", cfg.tasks, "gnn-pre", frames=cfg.train_frames,
                            pretrained=str(module), out=str(out / "gnn-pre"), **common)
    run = train(train_cfg)
    print(f"[3/4] evaluating on {cfg.episodes} episodes per split (tasks unseen in training)")
    tables: dict[str, dict] = {}
    for split in SPLITS:
        tables[split] = {
            "GNN_prog^pre": aggregate([evaluate(run, split, episodes=cfg.episodes)]),
            "random policy": aggregate([evaluate(random_run(run), split, episodes=cfg.episodes)]),
        }
        print(f"\n{split} ({cfg.tasks} tasks)\n{format_table(tables[split])}")
    _write_tables(out, cfg, tables)
    curve = plot_runs([out / "gnn-pre"], out / "curves.png",
                      title=f"GNN_prog^pre on LetterWorld, {cfg.tasks} tasks")
    print(f"\n[4/4] tables: {out / 'results.md'}; learning curve: {curve}; logs, TensorBoard "
          f"and checkpoints under {out}/")
    return tables


def _write_tables(out: Path, cfg: DemoConfig, tables: dict[str, dict]) -> None:
    """The printed tables as ``results.md`` and their success rates as ``results.json``."""
    head = (f"# ltlrl demo: GNN_prog^pre on LetterWorld, {cfg.tasks} tasks\n\n"
            f"Pretraining {cfg.pretrain_frames:,} frames, training {cfg.train_frames:,} frames, "
            f"seed {cfg.seed}, {cfg.episodes} evaluation episodes per split.\n")
    parts = [f"\n## {split}\n\n```\n{format_table(rows)}\n```\n" for split, rows in tables.items()]
    (out / "results.md").write_text(head + "".join(parts), encoding="utf-8")
    rates = {split: {label: table["success_rate"]["mean"] for label, table in rows.items()}
             for split, rows in tables.items()}
    (out / "results.json").write_text(json.dumps({"success_rate": rates}, indent=2) + "\n")
