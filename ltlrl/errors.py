"""Errors and warnings about the user's input, kept apart from bugs: the CLI prints these as one
line (errors: exit status 2), while any other exception keeps its traceback.

The errors subclass ``ValueError``, so code that caught ``ValueError`` before still works.
"""

from __future__ import annotations

import os
from pathlib import Path


class UserError(ValueError):
    """Bad input from the user: an option, a config value, a task, a path."""


class RunFileError(UserError):
    """A file of a run is missing, damaged, or written in a format this version cannot load.

    The message always starts with the file's path; ``path`` keeps it for callers.
    """

    def __init__(self, path: str | os.PathLike[str], problem: str) -> None:
        self.path = Path(path)
        self.problem = one_line(problem)
        super().__init__(f"{self.path}: {self.problem}")


def brief(exc: BaseException, limit: int = 160) -> str:
    """``Type: message`` of an exception from a dependency, on one line and cut at its first
    sentence (torch's messages run to a paragraph)."""
    text = one_line(str(exc))
    cut = text.find(". ")
    text = (
        text[: cut + 1] if 0 < cut < limit else text[:limit] + ("..." if len(text) > limit else "")
    )
    return f"{type(exc).__name__}: {text}"


def one_line(text: str) -> str:
    """``text`` with its whitespace runs (newlines included) collapsed to single spaces."""
    return " ".join(str(text).split())


class RunMigrated(UserWarning):
    """A run file of an older run format was read and upgraded in memory (the file is unchanged)."""


class TaskWarning(UserWarning):
    """A task that progression may never reward (it is not co-safe)."""
