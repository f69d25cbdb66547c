"""The run format: the version stamp every run file carries, and the checks made on loading.

Every file a run writes (``config.json``, ``model.pt``, ``checkpoint.pt``, ``ltl_module.pt``)
records ``run_format`` (an integer, :data:`RUN_FORMAT`) and ``ltlrl_version``. Files written
before the stamp existed are run format 1. Loading a file of an older format migrates it in
memory when that is safe (a :class:`~ltlrl.errors.RunMigrated` note says so; the file is left
unchanged); a newer or unknown format is refused with a :class:`~ltlrl.errors.RunFileError`
naming the file, both versions and what differs. The compatibility promise is in
docs/training.md.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .errors import RunFileError, RunMigrated

RUN_FORMAT = 2
STAMP_KEYS = ("run_format", "ltlrl_version")

# What changed since each older format, and whether reading it as the current one is safe.
MIGRATIONS: dict[int, str] = {
    1: "format 1 had no version stamps; its contents are read unchanged",
}


def package_version() -> str:
    """The installed ltlrl's version."""
    from . import __version__
    return __version__


def stamp() -> dict[str, Any]:
    """The keys every run file carries: ``{"run_format": 2, "ltlrl_version": "..."}``."""
    return {"run_format": RUN_FORMAT, "ltlrl_version": package_version()}


def written_by(data: Mapping[str, Any]) -> str:
    """``ltlrl X.Y.Z`` for a stamped file, else a phrase for an unstamped (format 1) one."""
    version = data.get("ltlrl_version")
    return f"ltlrl {version}" if version else "an ltlrl from before run format 2"


def file_format(path: str | Path, data: Mapping[str, Any]) -> int:
    """The run format of a loaded file; a newer or unknown one raises :class:`RunFileError`."""
    fmt = data.get("run_format", 1)
    if isinstance(fmt, bool) or not isinstance(fmt, int) or fmt < 1:
        raise RunFileError(path, f"run_format {fmt!r} is not a run-format version (expected an "
                                 f"integer 1..{RUN_FORMAT})")
    if fmt > RUN_FORMAT:
        raise RunFileError(path, f"written in run format {fmt} by {written_by(data)}, but this "
                                 f"ltlrl {package_version()} reads run formats 1..{RUN_FORMAT}; "
                                 "upgrade ltlrl to load it")
    if fmt < RUN_FORMAT and fmt not in MIGRATIONS:
        raise RunFileError(path, f"run format {fmt} ({written_by(data)}) can no longer be read "
                                 f"by ltlrl {package_version()} (run format {RUN_FORMAT}); load "
                                 "it with the ltlrl version that wrote it")
    return fmt


def note_migrated(where: str | Path, files: Iterable[tuple[str, int]]) -> None:
    """Say once, for a run (or file), which of its files were read from an older format."""
    old = sorted({(name, fmt) for name, fmt in files if fmt < RUN_FORMAT})
    if not old:
        return
    names = ", ".join(name for name, _ in old)
    fmts = sorted({fmt for _, fmt in old})
    why = "; ".join(MIGRATIONS[f] for f in fmts)
    warnings.warn(f"{where}: {names} in run format {'/'.join(map(str, fmts))}, read as run "
                  f"format {RUN_FORMAT} ({why}); the files are unchanged", RunMigrated,
                  stacklevel=3)


def strip_stamp(data: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` without the stamp keys."""
    return {k: v for k, v in data.items() if k not in STAMP_KEYS}
