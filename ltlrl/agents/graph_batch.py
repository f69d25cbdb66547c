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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ltlcore.formula import Formula, binary_children

from .vocabulary import Vocabulary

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
        src.append(me)
        dst.append(me)
        etype.append(SELF)
        if parent >= 0:
            src.append(me)
            dst.append(parent)
            etype.append(rel)
        kids = binary_children(node, vocab.nesting)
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

    def to(self, device: torch.device | str) -> UnionGraph:
        """The same graph with its index tensors on ``device``."""
        return UnionGraph(*(t.to(device) for t in
                            (self.tokens, self.unary, self.left, self.right, self.roots)))


def forest_as_gather(forest: TreeGraph, roots: torch.Tensor) -> UnionGraph:
    """An expanded forest in :class:`UnionGraph`'s gather layout (no sharing; for benchmarks)."""
    n = int(forest.tokens.shape[0])
    slots = [torch.full((n,), n, dtype=torch.long) for _ in range(3)]
    for slot, rel in zip(slots, (UNARY, LEFT, RIGHT)):
        mask = forest.edge_type == rel
        slot[forest.edge_dst[mask]] = forest.edge_src[mask]
    unary, left, right = slots
    return UnionGraph(forest.tokens, unary, left, right, roots)


_MASK63 = (1 << 63) - 1


def _height(kids: tuple[int, ...], arrays: np.ndarray) -> int:
    """Height in the *binarized* tree (1 + the children's), so children sort before parents."""
    return 1 + max((int(arrays[4, k]) for k in kids), default=0)


class UnionGraphBuilder:
    """Builds :class:`UnionGraph` batches from a persistent table of distinct subformulas.

    Every binarized subformula seen so far gets a global node id, assigned children first, with
    its token and child ids in numpy arrays; every requested formula caches the sorted ids of its
    distinct subformulas. A batch's union DAG is then a handful of numpy index operations (no
    per-node Python work for formulas seen before, e.g. during the PPO epochs over one rollout).
    The table is keyed by the (interned) formula node and cleared when it reaches ``max_nodes``
    (entries are cheap to recompute, and clearing keeps memory flat over long runs).
    """

    def __init__(self, vocab: Vocabulary, max_nodes: int = 200_000) -> None:
        self.vocab = vocab
        self.max_nodes = max_nodes
        self.clear()

    def clear(self) -> None:
        """Drop the subformula table and the per-formula caches."""
        self._ids: dict[Formula, int] = {}
        self._desc: dict[Formula, np.ndarray] = {}
        self._size = 0
        # rows: token, unary, left, right child ids, height, 63 bits of the digest
        self._arrays = np.zeros((6, 1024), dtype=np.int64)

    def _append(self, node: Formula, kids: tuple[int, ...]) -> int:
        if self._size == self._arrays.shape[1]:
            grown = np.zeros((6, 2 * self._size), dtype=np.int64)
            grown[:, : self._size] = self._arrays
            self._arrays = grown
        v = self._size
        slots = [-1, -1, -1]  # unary, left, right; -1 = no such child
        if len(kids) == 1:
            slots[0] = kids[0]
        elif len(kids) == 2:
            slots[1], slots[2] = kids
        self._arrays[:, v] = (self.vocab.token_id(node), *slots, _height(kids, self._arrays),
                              node.digest & _MASK63)
        self._size += 1
        return v

    def _register(self, root: Formula) -> int:
        """Global id of ``root``, adding it and its unseen subformulas (iterative post-order)."""
        ids = self._ids
        stack: list[tuple[Formula, bool]] = [(root, False)]
        while stack:
            node, expanded = stack.pop()
            if node in ids:
                continue
            kids = binary_children(node, self.vocab.nesting)
            if expanded or not kids:
                ids[node] = self._append(node, tuple(ids[k] for k in kids))
            else:
                stack.append((node, True))
                stack.extend((k, False) for k in reversed(kids) if k not in ids)
        return ids[root]

    def _descendants(self, root: Formula) -> np.ndarray:
        """Sorted global ids of the distinct subformulas of ``root`` (itself included)."""
        desc = self._desc.get(root)
        if desc is None:
            seen = {self._register(root)}
            todo = list(seen)
            kids = self._arrays[1:4]
            while todo:
                v = todo.pop()
                for k in kids[:, v].tolist():
                    if k >= 0 and k not in seen:
                        seen.add(k)
                        todo.append(k)
            desc = self._desc[root] = np.fromiter(sorted(seen), dtype=np.int64, count=len(seen))
        return desc

    def build(self, formulas: Sequence[Formula]) -> UnionGraph:
        """Union DAG of all distinct binarized subformulas of ``formulas``, children first."""
        distinct = list(dict.fromkeys(formulas))
        if self._size + sum(f.size for f in distinct if f not in self._desc) > self.max_nodes:
            self.clear()
        parts = [self._descendants(f) for f in distinct]
        nodes = np.unique(np.concatenate(parts)) if parts else np.zeros(0, dtype=np.int64)
        # an order that depends on the batch only, not on what the table saw before (so results
        # are reproducible bit for bit, e.g. after a resume), children before parents
        nodes = nodes[np.lexsort((self._arrays[5, nodes], self._arrays[4, nodes]))]
        n = len(nodes)
        remap = np.full(self._size + 1, n, dtype=np.int64)  # global id -> batch id; -1 -> n
        remap[nodes] = np.arange(n)
        sub = self._arrays[:4, nodes]
        kids = remap[sub[1:]]  # -1 indexes the last entry, which is n ("no such child")
        roots = remap[[self._ids[f] for f in formulas]]
        as_tensor = torch.from_numpy
        return UnionGraph(as_tensor(sub[0].copy()), as_tensor(kids[0]), as_tensor(kids[1]),
                          as_tensor(kids[2]), as_tensor(roots))
