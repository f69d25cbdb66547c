"""Training logs: a CSV file, TensorBoard scalars and a tqdm progress bar, behind one object."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path
from typing import Any

from ..errors import RunFileError

# Columns every log.csv has, in this order (more may follow); evaluation code relies on them.
COLUMNS = (
    "update", "frames", "fps", "time", "return_mean", "discounted_return_mean", "length_mean",
    "episodes", "satisfied_rate", "policy_loss", "value_loss", "entropy", "grad_norm",
    "approx_kl", "clip_fraction",
)
# Columns that depend on wall-clock time, so differ between otherwise identical runs.
TIMING_COLUMNS = ("fps", "time")


class TrainLogger:
    """Writes one row per logged update to ``log.csv`` (+ TensorBoard) and drives the bar."""

    def __init__(self, out: Path, total_frames: int, start_frames: int = 0,
                 start_update: int = 0, tensorboard: bool = True, progress_bar: bool = True,
                 extra_columns: tuple[str, ...] = ()):
        self.path = Path(out) / "log.csv"
        self.columns = COLUMNS + tuple(c for c in extra_columns if c not in COLUMNS)
        self._truncate_after(start_update)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._file = open(self.path, "a", newline="")
        self._csv = csv.DictWriter(self._file, fieldnames=self.columns, extrasaction="ignore")
        if new:
            self._csv.writeheader()
            self._file.flush()
        self._writer = _summary_writer(Path(out) / "tb") if tensorboard else None
        self._bar = _progress_bar(total_frames, start_frames) if progress_bar else None

    def _truncate_after(self, update: int) -> None:
        """Drop rows beyond ``update`` (written after the checkpoint a resumed run starts from)."""
        if not self.path.exists():
            return
        with open(self.path, newline="") as handle:
            rows = list(csv.DictReader(handle))
        kept = [r for r in rows if int(r["update"]) <= update]
        if len(kept) == len(rows):
            return
        tmp = self.path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(rows[0]) if rows else COLUMNS,
                                    extrasaction="ignore")
            writer.writeheader()
            writer.writerows(kept)
        os.replace(tmp, self.path)

    def log(self, row: dict[str, Any]) -> None:
        """Append ``row`` to the CSV and TensorBoard."""
        self._csv.writerow({k: _fmt(row.get(k)) for k in self.columns})
        self._file.flush()
        if self._writer is not None:
            for key, value in row.items():
                if key not in ("update", "frames") and isinstance(value, (int, float)) \
                        and not math.isnan(float(value)):
                    self._writer.add_scalar(f"train/{key}", value, row["frames"])

    def progress(self, frames: int, fps: float, ret: float, disc: float) -> None:
        """Advance the bar to ``frames`` and show fps, mean return and discounted return."""
        if self._bar is None:
            return
        self._bar.update(frames - self._bar.n)
        self._bar.set_postfix(fps=f"{fps:.0f}", R=f"{ret:.3f}", dR=f"{disc:.3f}", refresh=False)

    def close(self) -> None:
        """Flush and close everything."""
        self._file.close()
        if self._writer is not None:
            self._writer.close()
        if self._bar is not None:
            self._bar.close()


def _fmt(value: Any) -> Any:
    """CSV cell: floats with full precision, missing values empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return value


def _summary_writer(path: Path):
    """A TensorBoard SummaryWriter (imported lazily: it is slow to import)."""
    from torch.utils.tensorboard import SummaryWriter
    return SummaryWriter(log_dir=str(path))


def _progress_bar(total: int, initial: int):
    """A tqdm bar counting frames."""
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit="frames", unit_scale=True, dynamic_ncols=True)


def read_log(path: str | Path) -> list[dict[str, float]]:
    """The rows of a run's ``log.csv`` as dicts of floats (empty cells become NaN)."""
    path = Path(path)
    if path.is_dir():
        path = path / "log.csv"
    if not path.is_file():
        raise RunFileError(path, "missing (no training log)")
    rows = []
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            for line, row in enumerate(csv.DictReader(handle), 2):
                rows.append({k: _cell(v, path, line, k) for k, v in row.items()})
    except (UnicodeDecodeError, csv.Error) as exc:
        raise RunFileError(path, f"not a readable CSV log ({exc})") from None
    return rows


def _cell(value: str | None, path: Path, line: int, column: str | None) -> float:
    """One log cell as a float (empty: NaN); anything else names the file, line and column."""
    if value == "":
        return math.nan
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise RunFileError(path, f"line {line}, column {column!r}: {value!r} is not a number "
                                 "(damaged or truncated log?)") from None
