"""Learning curves like the paper's figures: a metric against frames, mean and 90% CI over seeds.

Runs are grouped by label (by default the run's method, e.g. all seeds of ``gnn``); each run's
curve is smoothed, interpolated onto a shared frame grid, and the seeds are pooled.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic_write import atomic_output
from ..errors import RunFileError, UserError
from ..evaluation import t_quantile_90

METRICS = ("discounted_return_mean", "return_mean")
_TITLES = {"discounted_return_mean": "Discounted return", "return_mean": "Total reward"}


def run_label(path: Path) -> str:
    """A run's label: its method and task family from config.json, else the folder name."""
    from ..training.runfiles import read_config

    if (path / "config.json").is_file():
        config, _ = read_config(path)      # a damaged config.json is an error naming it
        return f"{config.method} ({config.tasks})"
    return path.name


def read_curve(path: Path, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """(frames, metric) from a run's log.csv, rows without a value dropped."""
    from ..training.logging import read_log

    if not (path / "log.csv").is_file():
        raise RunFileError(path, "no log.csv: is it a training run directory?")
    rows = read_log(path)
    if rows and metric not in rows[0]:
        raise UserError(f"{path}/log.csv has no column {metric!r}; valid: {METRICS}")
    pts = [(r["frames"], r[metric]) for r in rows if not np.isnan(r[metric])]
    if not pts:
        return np.zeros(0), np.zeros(0)
    frames, values = map(np.asarray, zip(*pts))
    return frames, values


def smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average over ``window`` log rows (shorter at the start)."""
    if window <= 1 or values.size == 0:
        return values
    cum = np.cumsum(np.insert(values, 0, 0.0))
    idx = np.arange(1, values.size + 1)
    lo = np.maximum(0, idx - window)
    return (cum[idx] - cum[lo]) / (idx - lo)


def pooled_curves(paths: Sequence[Path], metric: str, smoothing: int, points: int = 200,
                  labels: Sequence[str] | None = None) -> dict[str, tuple[np.ndarray, ...]]:
    """Per label: (frame grid, mean, CI half-width, seeds at each grid point). The grid runs
    to the longest seed's end; past a shorter seed's end the pool holds the seeds that got
    there (a sweep still training, or seeds run to other lengths)."""
    groups: dict[str, list[tuple[np.ndarray, np.ndarray]]] = defaultdict(list)
    for i, path in enumerate(paths):
        frames, values = read_curve(path, metric)
        if frames.size:
            label = labels[i] if labels else run_label(path)
            groups[label].append((frames, smooth(values, smoothing)))
    pooled: dict[str, tuple[np.ndarray, ...]] = {}
    for label, curves in groups.items():
        start = max(f[0] for f, _ in curves)
        end = max(f[-1] for f, _ in curves)
        grid = np.linspace(start, end, points) if end > start else np.array([end])
        stack = np.stack([np.interp(grid, f, v) for f, v in curves])
        there = np.stack([grid <= f[-1] for f, _ in curves])
        n = there.sum(axis=0)
        mean = np.where(there, stack, 0.0).sum(axis=0) / n
        var = np.where(there, (stack - mean) ** 2, 0.0).sum(axis=0) / np.maximum(n - 1, 1)
        t = np.array([t_quantile_90(k - 1) if k > 1 else 0.0 for k in n])
        pooled[label] = (grid, mean, t * np.sqrt(var / n), n)
    return pooled


def _draw_pooled(ax: Any, label: str, grid: np.ndarray, mean: np.ndarray, half: np.ndarray,
                 n: np.ndarray) -> str:
    """One pooled curve with its CI band; past the shortest seed's end (fewer seeds), thinner
    and fainter. Returns its colour."""
    full = n == n.max()
    x = grid / 1e6
    most = int(n.max())
    legend = f"{label}, {most} seed{'s' * (most > 1)}"
    if not full.all():
        legend += f" (fewer past {x[full][-1]:.2g}M)"
    line, = ax.plot(x[full], mean[full], label=legend)
    colour = line.get_color()
    ax.fill_between(x[full], (mean - half)[full], (mean + half)[full], color=colour, alpha=0.2)
    if not full.all():
        rest = slice(int(np.flatnonzero(full)[-1]), None)   # joined to the full-pool part
        ax.plot(x[rest], mean[rest], color=colour, linewidth=0.8, alpha=0.6)
        ax.fill_between(x[rest], (mean - half)[rest], (mean + half)[rest], color=colour,
                        alpha=0.08)
    return colour


def plot_runs(paths: Sequence[str | Path], out: str | Path, metric: str = METRICS[0],
              smoothing: int = 5, title: str | None = None,
              labels: Sequence[str] | None = None,
              reference: Mapping[str, Sequence[tuple[float, float]]] | None = None,
              reference_label: str = "reference") -> Path:
    """Draw the pooled learning curves of ``paths`` into ``out`` (PNG/PDF/SVG), atomically.

    ``reference`` maps a label to (millions of frames, value) points, drawn dashed in the
    colour of that label's curve (e.g. the paper's published curves)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if metric not in METRICS:
        raise UserError(f"unknown metric {metric!r}; valid: {', '.join(METRICS)}")
    run_paths = [Path(p) for p in paths]
    missing = [str(p) for p in run_paths if not p.is_dir()]
    if missing:
        raise RunFileError(missing[0], "no such run directory"
                           + (f" (nor {', '.join(missing[1:])})" if missing[1:] else ""))
    pooled = pooled_curves(run_paths, metric, smoothing, labels=labels)
    if not pooled:
        raise UserError("none of the runs has logged any episode yet")
    fig, ax = plt.subplots(figsize=(6, 4))
    colours = {}
    for label, (grid, mean, half, n) in pooled.items():
        colours[label] = _draw_pooled(ax, label, grid, mean, half, n)
    right = max((grid[-1] / 1e6 for grid, *_ in pooled.values()), default=0.0)
    for label, points in (reference or {}).items():
        shown = [(x, y) for x, y in points if x <= 1.05 * right]
        if shown and label in colours:
            ax.plot(*zip(*shown), "o--", color=colours[label], alpha=0.7, markersize=3,
                    label=f"{label}, {reference_label}")
    ax.set_xlabel("Frames (millions)")
    ax.set_ylabel(_TITLES[metric])
    ax.set_title(title or "Learning curves (mean and 90% CI over seeds)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    try:
        with atomic_output(out) as tmp:
            fig.savefig(tmp, dpi=120)
    finally:
        plt.close(fig)
    return Path(out)
