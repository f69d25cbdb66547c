"""The experiment layer's old import paths still work for one release, with a warning."""

from __future__ import annotations

import importlib
import sys

import pytest

from ltlrl.moved import MOVED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_path_is_the_new_module(old: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delitem(sys.modules, old, raising=False)
    with pytest.deprecated_call(match=MOVED[old]):
        module = importlib.import_module(old)
    assert module is importlib.import_module(MOVED[old])


def test_from_import_of_an_old_name(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delitem(sys.modules, "ltlrl.sweep", raising=False)
    with pytest.deprecated_call():
        from ltlrl.sweep import run_sweep
    from ltlrl.experiments.sweep import run_sweep as new
    assert run_sweep is new


def test_unmoved_names_are_not_aliased() -> None:
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("ltlrl.no_such_module")
