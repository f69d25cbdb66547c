"""The automata modules moved into ``ltlcore/automata/`` stay importable from their old paths
(with a DeprecationWarning), and their public names from ``ltlcore`` itself."""

from __future__ import annotations

import importlib
import sys
import warnings

import pytest

MOVED = ("buchi", "decide", "dfa", "emptiness", "guards", "hoa", "nnf")


@pytest.mark.parametrize("name", MOVED)
def test_old_module_paths_still_work_with_a_deprecation_warning(name):
    sys.modules.pop(f"ltlcore.{name}", None)
    with pytest.warns(DeprecationWarning, match=f"ltlcore.automata.{name}"):
        old = importlib.import_module(f"ltlcore.{name}")
    assert old is importlib.import_module(f"ltlcore.automata.{name}")


def test_public_automata_names_are_importable_from_ltlcore():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        from ltlcore import (  # noqa: F401
            DFA,
            AutomatonTooLarge,
            Buchi,
            equivalent,
            is_satisfiable,
            to_buchi,
            to_dfa,
        )
