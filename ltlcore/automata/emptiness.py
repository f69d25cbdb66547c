"""Emptiness of generalised Büchi graphs by strongly connected components, with a lasso.

A graph is ``succ[u] = [(v, marks, label), ...]`` over nodes ``0..n-1``: ``marks`` is a bit
mask of the acceptance sets the edge belongs to, ``label`` anything (a letter, a cube).
A run is accepting when it visits every acceptance set infinitely often, which happens
exactly when it can reach a non-trivial SCC whose internal edges carry every mark.
Tarjan's algorithm (iterative) finds the SCCs; the lasso is then built by breadth-first
search: a path to the SCC and a cycle inside it through one edge of each set.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Any

__all__ = ["Edge", "accepting_lasso", "sccs"]

Edge = tuple[int, int, Any]  # (target, marks, label)


def sccs(succ: Sequence[Sequence[Edge]], root: int) -> list[list[int]]:
    """The SCCs reachable from ``root`` (Tarjan, iterative), sinks first."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    out: list[list[int]] = []
    work: list[tuple[int, int]] = [(root, 0)]  # (node, next edge to look at)
    index[root] = low[root] = 0
    counter = 1
    stack.append(root)
    on_stack.add(root)
    while work:
        u, i = work[-1]
        edges = succ[u]
        if i < len(edges):
            work[-1] = (u, i + 1)
            v = edges[i][0]
            if v not in index:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on_stack.add(v)
                work.append((v, 0))
            elif v in on_stack and index[v] < low[u]:
                low[u] = index[v]
            continue
        work.pop()
        if work:
            parent = work[-1][0]
            if low[u] < low[parent]:
                low[parent] = low[u]
        if low[u] == index[u]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == u:
                    break
            out.append(comp)
    return out


def _accepting_component(succ: Sequence[Sequence[Edge]], comp: list[int],
                         all_marks: int) -> bool:
    """Whether the SCC has an internal edge and its internal edges carry every mark."""
    members = set(comp)
    seen_edge = False
    marks = 0
    for u in comp:
        for v, m, _ in succ[u]:
            if v in members:
                seen_edge = True
                marks |= m
    return seen_edge and marks & all_marks == all_marks


def _path(succ: Sequence[Sequence[Edge]], start: int, goal, allowed: set[int] | None,
          ) -> tuple[list[Edge], int] | None:
    """A shortest path of at least one edge from ``start`` that ends with an edge
    ``goal(u, edge)`` accepts, through nodes of ``allowed`` (``None``: any); returns the
    edges and the node the last one enters."""
    parent: dict[int, tuple[int, Edge] | None] = {start: None}
    queue = deque([start])
    while queue:
        u = queue.popleft()
        for edge in succ[u]:
            v = edge[0]
            if allowed is not None and v not in allowed:
                continue
            if goal(u, edge):
                path = [edge]
                w = u
                while (step := parent[w]) is not None:
                    w, e = step
                    path.append(e)
                path.reverse()
                return path, v
            if v not in parent:
                parent[v] = (u, edge)
                queue.append(v)
    return None


def accepting_lasso(succ: Sequence[Sequence[Edge]], root: int, all_marks: int,
                    ) -> tuple[list[Any], list[Any]] | None:
    """Labels of an accepting run ``prefix · loop^ω`` from ``root``, or ``None`` (empty)."""
    for comp in sccs(succ, root):
        if _accepting_component(succ, comp, all_marks):
            return _lasso_into(succ, root, set(comp), all_marks)
    return None


def _lasso_into(succ: Sequence[Sequence[Edge]], root: int, comp: set[int],
                all_marks: int) -> tuple[list[Any], list[Any]]:
    """A path from ``root`` into ``comp`` and a cycle in it through every mark."""
    prefix: list[Edge]
    if root in comp:
        prefix, entry = [], root
    else:
        found = _path(succ, root, lambda u, e: e[0] in comp, None)
        assert found is not None  # comp was reached from root
        prefix, entry = found
    loop: list[Edge] = []
    here, missing = entry, all_marks
    while missing:
        found = _path(succ, here, lambda u, e, m=missing: bool(e[1] & m) and e[0] in comp,
                      comp)
        assert found is not None  # comp carries every mark internally
        edges, here = found
        loop += edges
        for e in edges:
            missing &= ~e[1]
    if here != entry or not loop:
        found = _path(succ, here, lambda u, e: e[0] == entry, comp)
        assert found is not None  # comp is strongly connected and non-trivial
        loop += found[0]
    return [e[2] for e in prefix], [e[2] for e in loop]
