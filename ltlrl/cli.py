"""The ``ltlrl`` console script: a thin layer that discovers the sub-commands in ``ltlrl.commands``.

Each module in ``ltlrl/commands/`` defines ``register(subparsers)``, which adds its parser and sets
``func`` (a callable taking the parsed ``argparse.Namespace`` and returning an exit code).
Bad input (a :class:`~ltlrl.errors.UserError`, a formula that does not parse, a bad task preset,
a path that is missing or not writable) is one line on stderr and exit status 2; any other
exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import pkgutil
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Iterator

from ltlcore.cli import OneLineParser
from ltlcore.formula_file import FormulaFileError
from ltlcore.parser import ParseError
from ltlcore.tasks import TaskSpecError

from . import __version__, commands
from .envs.user import import_worlds
from .errors import RunMigrated, UserError

__all__ = ["UserError", "build_parser", "main"]

USER_ERRORS = (UserError, ParseError, TaskSpecError, FormulaFileError)
DESCRIPTION = ("Train, evaluate and watch RL agents that follow LTL instructions "
               "(LTL2Action): `ltlrl COMMAND --help` describes each command.")


def build_parser() -> OneLineParser:
    parser = OneLineParser(prog="ltlrl", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"ltlrl {__version__}")
    parser.add_argument("--import", dest="imports", action="append", default=[],
                        metavar="MODULE",
                        help="import MODULE first, so that the worlds it registers with "
                             "ltlrl.register_world can be named (repeatable; a module in the "
                             "current folder is found; default: none)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


@functools.lru_cache(maxsize=1)
def _parser() -> OneLineParser:
    """The parser, built once per process (it imports every command module)."""
    return build_parser()


def _path_error(exc: OSError) -> bool:
    """An OS error about a path the user gave (missing, not writable, a folder...)."""
    return exc.filename is not None


def _one_line_warnings(prefix: str) -> Callable:
    """A ``warnings.showwarning`` that prints ``prefix: warning: message`` on one line."""
    def show(message, category, filename, lineno, file=None, line=None) -> None:
        kind = "note" if issubclass(category, RunMigrated) else "warning"
        print(f"{prefix}: {kind}: {message}", file=sys.stderr)
    return show


RESUME_HINTS = {
    "sweep": "; run the same command again: finished trials are kept, the others resume from "
             "their last checkpoints",
    "train": "; add --resume to the same command to go on from the last checkpoint",
    "pretrain": "; add --resume to the same command to go on from the last checkpoint",
}


class Terminated(KeyboardInterrupt):
    """SIGTERM (a ``kill``, a scheduler's pre-emption) raised as an interrupt, so that a command
    unwinds as from Ctrl-C: a sweep shuts its Ray workers down and releases its lock."""


_terminated = threading.Event()  # set by SIGTERM: Ray re-raises the interrupt as a plain one


def _raise_terminated(signum: int, frame: object) -> None:
    _terminated.set()
    raise Terminated


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM raises :class:`Terminated` while the command runs (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _terminated.clear()
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one line (or the help)
        return int(exc.code or 0)
    prefix = f"ltlrl {args.command}"
    with warnings.catch_warnings(), _sigterm_as_interrupt():
        warnings.showwarning = _one_line_warnings(prefix)
        try:
            for module in args.imports:
                import_worlds(module)
            return int(args.func(args) or 0)
        except USER_ERRORS as exc:
            return _error(prefix, exc)
        except OSError as exc:
            if isinstance(exc, BrokenPipeError):  # output piped into e.g. `head`
                sys.stderr.close()
                return 0
            if not _path_error(exc):
                raise
            return _error(prefix, exc)
        except KeyboardInterrupt as exc:
            terminated = isinstance(exc, Terminated) or _terminated.is_set()
            how = "terminated" if terminated else "interrupted"
            print(f"{prefix}: {how}{RESUME_HINTS.get(args.command, '')}", file=sys.stderr)
            return 143 if terminated else 130


def _error(prefix: str, exc: BaseException) -> int:
    """Print the error (one line; a parse error adds its caret excerpt) and return 2."""
    print(f"{prefix}: error: {exc}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
