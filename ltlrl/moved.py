"""Old import paths of modules that moved, kept working for one release with a warning.

``import ltlrl.sweep`` (or ``from ltlrl.sweep import run_sweep``) gives the module at its new
place, ``ltlrl.experiments.sweep``, and a ``DeprecationWarning``. The aliases are an import
hook rather than files at the old paths, so that git still sees each move as a rename.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

#: old dotted name -> new one; remove an entry one release after its move
MOVED: dict[str, str] = {
    "ltlrl.experiment": "ltlrl.experiments.files",
    "ltlrl.sweep": "ltlrl.experiments.sweep",
    "ltlrl.sweep_events": "ltlrl.experiments.events",
    "ltlrl.adopt": "ltlrl.experiments.adopt",
    "ltlrl.report": "ltlrl.experiments.report",
    "ltlrl.plotting": "ltlrl.experiments.plotting",
}


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the old names of :data:`MOVED` and loads them as the new module itself."""

    def find_spec(self, fullname: str, path: object = None,
                  target: ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        return importlib.util.spec_from_loader(fullname, self) if fullname in MOVED else None

    def exec_module(self, module: ModuleType) -> None:
        new = MOVED[module.__name__]
        # stacklevel 2 is the importing line: the interpreter skips importlib's own frames
        warnings.warn(f"{module.__name__} moved to {new}; the old name goes in the next release",
                      DeprecationWarning, stacklevel=2)
        # the import system returns whatever sys.modules holds once this returns
        sys.modules[module.__name__] = importlib.import_module(new)


def install() -> None:
    """Put the alias finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Alias) for f in sys.meta_path):
        sys.meta_path.append(_Alias())
