"""No import cycle in ltlrl: the layers import downwards only (the rule: tests/import_graph.py).

Imports inside functions count (a lazy import hides a cycle from the interpreter, not from the
design); imports under ``if TYPE_CHECKING:`` do not. ``ltlcore`` is checked too, now that its
automata live in one folder without a cycle (issue 26).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from import_graph import cycles, import_graph


@pytest.mark.parametrize("package", ["ltlrl", "ltlcore"])
def test_no_import_cycle(package: str) -> None:
    found = cycles(import_graph(package))
    assert not found, f"import cycles in {package}: " + "; ".join(" <-> ".join(c) for c in found)


def test_experiment_layer_is_one_folder() -> None:
    """The experiment layer lives in ltlrl.experiments, and nothing below it imports it."""
    graph = import_graph("ltlrl")
    layer = {m for m in graph if m.startswith("ltlrl.experiments")}
    assert {"ltlrl.experiments.files", "ltlrl.experiments.sweep", "ltlrl.experiments.events",
            "ltlrl.experiments.adopt", "ltlrl.experiments.report",
            "ltlrl.experiments.plotting"} <= layer
    below = ("ltlrl.training", "ltlrl.agents", "ltlrl.envs", "ltlrl.evaluation", "ltlrl.shipped",
             "ltlrl.artefacts")
    users = {m for m, targets in graph.items() if targets & layer and m.startswith(below)}
    assert not users


def _package(root: Path, files: dict[str, str]) -> None:
    """A throw-away package ``cyc`` under ``root`` with these modules."""
    for name, text in {"__init__.py": "", **files}.items():
        path = root / "cyc" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_the_rule(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A lazy import closes a cycle; a TYPE_CHECKING one does not; ``from . import x`` names x."""
    _package(tmp_path, {
        "a.py": "from . import b\n",
        "b.py": "def f():\n    from .sub import c\n",
        "sub/__init__.py": "",
        "sub/c.py": "from .. import a\nfrom typing import TYPE_CHECKING\n"
                    "if TYPE_CHECKING:\n    from ..d import D\n",
        "d.py": "import cyc.sub.c\n",
    })
    monkeypatch.syspath_prepend(str(tmp_path))
    graph = import_graph("cyc")
    assert graph["cyc.a"] == {"cyc.b"} and graph["cyc.b"] == {"cyc.sub.c"}
    assert graph["cyc.sub.c"] == {"cyc.a"} and graph["cyc.d"] == {"cyc.sub.c"}
    assert cycles(graph) == [["cyc.a", "cyc.b", "cyc.sub.c"]]


# docs/architecture.md's layers, top first: a module imports only from its own layer or below
LAYERS = (
    ("ltlrl.cli", "ltlrl.commands"),
    ("ltlrl.demo",),
    ("ltlrl.experiments",),
    ("ltlrl.video",),
    ("ltlrl.shipped", "ltlrl.loading"),
    ("ltlrl.evaluation", "ltlrl.training"),
    ("ltlrl.agents",),
    ("ltlrl.envs",),
    ("ltlrl.artefacts", "ltlrl.errors", "ltlrl.atomic_write", "ltlrl.runformat",
     "ltlrl.fielddocs", "ltlrl.moved", "ltlrl"),
)


def _layer(module: str) -> int:
    """The index in LAYERS of the longest prefix naming ``module``."""
    best = max((len(p), i) for i, layer in enumerate(LAYERS) for p in layer
               if module == p or module.startswith(p + "."))
    return best[1]


def test_layers_import_downwards() -> None:
    graph = import_graph("ltlrl")
    upward = [f"{a} -> {b}" for a, targets in sorted(graph.items()) for b in sorted(targets)
              if a != "ltlrl" and b != "ltlrl" and _layer(b) < _layer(a)]
    assert not upward, "imports that go up docs/architecture.md's layers: " + ", ".join(upward)
