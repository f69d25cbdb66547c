"""Formulas -> R-GCN graph tensors.

Two constructions of the same graph ``G_phi`` (Section 4.1): the binarized syntax tree with
self-loops and edges child -> parent typed ``self``, ``unary``, ``binary_left``,
``binary_right``.

* :func:`tree_graph` expands one formula into its full tree (shared subterms duplicated): the
  reference, encoded tree by tree.
* :class:`UnionGraphBuilder` builds, for a whole batch, the DAG of the *distinct* binarized
  subformulas (formulas are hash-consed, so a subterm is one object wherever it occurs). A node's
  R-GCN embedding depends only on its subformula, so encoding this DAG gives every root exactly
  the embedding of its own tree, while each shared subterm is computed once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import torch

from ltlcore.formula import Formula

from .vocabulary import Vocabulary, binary_children

EDGE_TYPES: tuple[str, ...] = ("self", "unary", "binary_left", "binary_right")
SELF, UNARY, LEFT, RIGHT = range(4)


@dataclass
class TreeGraph:
    """One formula's expanded syntax tree: node tokens and typed child -> parent edges."""

    tokens: torch.Tensor  # (n,) vocabulary ids; node 0 is the root
    edge_src: torch.Tensor  # (e,) child (message sender)
    edge_dst: torch.Tensor  # (e,) parent (message receiver)
    edge_type: torch.Tensor  # (e,) in range(4), see EDGE_TYPES


def tree_graph(formula: Formula, vocab: Vocabulary) -> TreeGraph:
    """The expanded syntax tree of ``formula`` (reference construction, no sharing)."""
    tokens: list[int] = []
    src: list[int] = []
    dst: list[int] = []
    etype: list[int] = []
    stack: list[tuple[Formula, int, int]] = [(formula, -1, -1)]
    while stack:
        node, parent, rel = stack.pop()
        me = len(tokens)
        tokens.append(vocab.token_id(node))
        src.append(me), dst.append(me), etype.append(SELF)
        if parent >= 0:
            src.append(me), dst.append(parent), etype.append(rel)
        kids = binary_children(node)
        if len(kids) == 1:
            stack.append((kids[0], me, UNARY))
        elif len(kids) == 2:
            stack.append((kids[1], me, RIGHT))
            stack.append((kids[0], me, LEFT))
    as_long = lambda xs: torch.tensor(xs, dtype=torch.long)  # noqa: E731
    return TreeGraph(as_long(tokens), as_long(src), as_long(dst), as_long(etype))


def concat_trees(trees: Sequence[TreeGraph]) -> tuple[TreeGraph, torch.Tensor]:
    """Disjoint union of expanded trees (one big forest) and the index of each tree's root."""
    sizes = torch.tensor([int(t.tokens.shape[0]) for t in trees], dtype=torch.long)
    offsets = torch.cumsum(sizes, 0) - sizes
    edge_counts = torch.tensor([int(t.edge_src.shape[0]) for t in trees], dtype=torch.long)
    shift = torch.repeat_interleave(offsets, edge_counts)
    forest = TreeGraph(
        torch.cat([t.tokens for t in trees]),
        torch.cat([t.edge_src for t in trees]) + shift,
        torch.cat([t.edge_dst for t in trees]) + shift,
        torch.cat([t.edge_type for t in trees]),
    )
    return forest, offsets


@dataclass
class UnionGraph:
    """The DAG of distinct subformulas of a batch, as gather indices.

    ``unary``/``left``/``right`` give, per node, the index of that child, or ``num_nodes`` (a
    zero row appended by the encoder) when the node has no such child. In a binarized tree each
    relation has at most one neighbour per node, so Eq. 2's normalization 1/|N_r(v)| is 1.
    """

    tokens: torch.Tensor  # (N,)
    unary: torch.Tensor  # (N,)
    left: torch.Tensor  # (N,)
    right: torch.Tensor  # (N,)
    roots: torch.Tensor  # (B,) node index of each requested formula

    @property
    def num_nodes(self) -> int:
        return int(self.tokens.shape[0])

    def to(self, device: torch.device | str) -> "UnionGraph":
        """The same graph with its index tensors on ``device``."""
        return UnionGraph(*(t.to(device) for t in
                            (self.tokens, self.unary, self.left, self.right, self.roots)))


def forest_as_gather(forest: TreeGraph, roots: torch.Tensor) -> UnionGraph:
    """An expanded forest in the gather layout of :class:`UnionGraph` (no sharing; for benchmarks)."""
    n = int(forest.tokens.shape[0])
    slots = [torch.full((n,), n, dtype=torch.long) for _ in range(3)]
    for slot, rel in zip(slots, (UNARY, LEFT, RIGHT)):
        mask = forest.edge_type == rel
        slot[forest.edge_dst[mask]] = forest.edge_src[mask]
    return UnionGraph(forest.tokens, *slots, roots)


class UnionGraphBuilder:
    """Builds :class:`UnionGraph` batches; caches each subformula's token and binarized children.

    The cache is keyed by the (interned) formula node and bounded by ``max_nodes`` (cleared when
    full: entries are cheap to recompute, and clearing keeps memory flat over long runs).
    """

    def __init__(self, vocab: Vocabulary, max_nodes: int = 200_000) -> None:
        self.vocab = vocab
        self.max_nodes = max_nodes
        self._node_info: dict[Formula, tuple[int, tuple[Formula, ...]]] = {}

    def _info(self, node: Formula) -> tuple[int, tuple[Formula, ...]]:
        info = self._node_info.get(node)
        if info is None:
            if len(self._node_info) >= self.max_nodes:
                self._node_info.clear()
            info = (self.vocab.token_id(node), binary_children(node))
            self._node_info[node] = info
        return info

    def build(self, formulas: Sequence[Formula]) -> UnionGraph:
        """Union DAG of all distinct binarized subformulas of ``formulas``, children first."""
        index: dict[Formula, int] = {}
        tokens: list[int] = []
        kids_of: list[tuple[int, ...]] = []
        for root in formulas:
            if root in index:
                continue
            stack: list[tuple[Formula, bool]] = [(root, False)]
            while stack:  # iterative post-order that stops at already-indexed subterms
                node, expanded = stack.pop()
                if node in index:
                    continue
                tok, kids = self._info(node)
                if expanded or not kids:
                    index[node] = len(tokens)
                    tokens.append(tok)
                    kids_of.append(tuple(index[k] for k in kids))
                else:
                    stack.append((node, True))
                    for k in reversed(kids):
                        if k not in index:
                            stack.append((k, False))
        n = len(tokens)
        unary, left, right = [n] * n, [n] * n, [n] * n
        for v, kids in enumerate(kids_of):
            if len(kids) == 1:
                unary[v] = kids[0]
            elif len(kids) == 2:
                left[v], right[v] = kids
        as_long = lambda xs: torch.tensor(xs, dtype=torch.long)  # noqa: E731
        roots = [index[f] for f in formulas]
        return UnionGraph(as_long(tokens), as_long(unary), as_long(left), as_long(right),
                          as_long(roots))

    def clear(self) -> None:
        """Drop the per-subformula cache."""
        self._node_info.clear()
