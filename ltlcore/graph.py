"""A formula's syntax tree as a networkx DiGraph, and a matplotlib drawing of it.

networkx and matplotlib are optional: they are imported only inside these functions.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

from .formula import OPS, Formula, Op

__all__ = ["to_networkx", "draw", "node_label"]


def node_label(f: Formula) -> str:
    """The label of ``f``'s root: the atom's name or the operator's Spot symbol."""
    return f.name if f.op is Op.AP else OPS[f.op].spot  # type: ignore[return-value]


def _require(module: str) -> Any:
    try:
        return __import__(module)
    except ImportError:
        raise ImportError(f"this function needs {module}: pip install {module}") from None


def to_networkx(f: Formula):
    """The syntax tree (shared subformulas repeated) as a ``networkx.DiGraph``.

    Nodes are ``0..n-1`` in pre-order (0 is the root) with attributes ``label`` (see
    ``node_label``), ``op`` and ``formula``; edges go parent -> child with ``position``
    (0-based operand index). Built iteratively, so deep formulas are fine.
    """
    nx = _require("networkx")
    graph = nx.DiGraph(root=0)
    stack: list[tuple[Formula, int | None, int]] = [(f, None, 0)]
    while stack:
        node, parent, position = stack.pop()
        ident = graph.number_of_nodes()
        graph.add_node(ident, label=node_label(node), op=node.op, formula=node)
        if parent is not None:
            graph.add_edge(parent, ident, position=position)
        for i in range(len(node.children) - 1, -1, -1):
            stack.append((node.children[i], ident, i))
    return graph


def _layout(graph) -> dict[int, tuple[float, float]]:
    """Tree layout: leaves spaced evenly left to right, parents centred over their children."""
    order: list[int] = []
    stack = [0]
    while stack:  # pre-order; reversed it lists children before parents
        n = stack.pop()
        order.append(n)
        kids = sorted(graph.successors(n), key=lambda c: graph.edges[n, c]["position"])
        stack.extend(reversed(kids))
    depth = {0: 0}
    for n in order:
        for c in graph.successors(n):
            depth[c] = depth[n] + 1
    xs: dict[int, float] = {}
    next_leaf = 0.0
    for n in order:  # pre-order visits leaves left to right
        if graph.out_degree(n) == 0:
            xs[n] = next_leaf
            next_leaf += 1.0
    for n in reversed(order):
        if n not in xs:
            kids = list(graph.successors(n))
            xs[n] = sum(xs[c] for c in kids) / len(kids)
    return {n: (xs[n], -float(depth[n])) for n in order}


def draw(f: Formula, path: str | os.PathLike, dpi: int = 120) -> Path:
    """Draw ``f``'s syntax tree to an image file (format from the suffix); returns the path."""
    _require("matplotlib")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    graph = to_networkx(f)
    pos = _layout(graph)
    width = max(x for x, _ in pos.values()) + 1
    height = -min(y for _, y in pos.values()) + 1
    fig = Figure(figsize=(min(2 + 0.8 * width, 60), min(1.5 + 0.9 * height, 60)))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_axis_off()
    for parent, child in graph.edges:
        (x0, y0), (x1, y1) = pos[parent], pos[child]
        ax.plot([x0, x1], [y0, y1], color="0.5", linewidth=1, zorder=1)
    for n, (x, y) in pos.items():
        ax.text(x, y, graph.nodes[n]["label"], ha="center", va="center", zorder=2,
                bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.3"})
    ax.set_xlim(-0.7, width - 0.3)
    ax.set_ylim(-height + 0.5, 0.5)
    target = Path(path)
    fmt = target.suffix.lstrip(".") or "png"
    fd, tmp = tempfile.mkstemp(dir=target.parent or ".", suffix=target.suffix or ".png")
    os.close(fd)
    try:
        fig.savefig(tmp, format=fmt, dpi=dpi)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)  # mkstemp makes files private
        os.replace(tmp, target)
    except BaseException:
        os.unlink(tmp)
        raise
    return target
