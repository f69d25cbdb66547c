"""LTL modules: R-GCN (Section 4.1, Eq. 2) and 2-layer bidirectional GRU/LSTM over prefix tokens.

Every formula encoder maps a sequence of ``ltlcore.Formula`` to a (B, output_dim) tensor:

* ``encoder(formulas)`` computes with gradients (PPO updates);
* ``encoder.embed_formulas(formulas)`` computes without gradients and caches each formula's
  embedding, for rollouts. The cache is dropped automatically when any parameter of the encoder
  changes (optimizer steps, ``load_state_dict``, moving devices: tracked through the parameters'
  version counters and storage pointers) and explicitly with ``clear_cache()``.

Design decisions (see docs/models.md and docs/fidelity.md): n-ary ``&``/``|`` are binarized
right-nested. The R-GCN follows the authors' ``RGCN_8x32_ROOT_SHARED``: the node input x^0 is a
linear embedding (with bias) of the token's feature vector (``input_mode="linear"``, default;
``"pad"`` zero-pads the features instead); one W_r in R^{64x32} per edge type acting on [x^t; x^0],
shared over the T=8 steps, plus a bias after the sum over edges (``bias=True``); the root's
x^T goes through an output ``Linear(32, 32)`` (``output=True``). The sequence encoders come in
two variants: ``"padded-last"`` (the authors' code: token embeddings, a batch padded at the end
with id 0, the output layer applied at the last padded position) and ``"exact"`` (one-hot token
features, the final states of both directions at each formula's own length).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn
from torch.nn.utils.rnn import pack_padded_sequence, pad_sequence

from ltlcore.formula import Formula

from ..errors import UserError
from .graph_batch import (
    EDGE_TYPES,
    TreeGraph,
    UnionGraph,
    UnionGraphBuilder,
    concat_trees,
    tree_graph,
)
from .padded_rnn import bidirectional_final_states, bidirectional_outputs
from .vocabulary import Vocabulary


def count_parameters(module: nn.Module | None) -> int:
    """Number of trainable scalars in ``module`` (0 for None)."""
    if module is None:
        return 0
    return sum(p.numel() for p in module.parameters())


class FormulaEncoder(nn.Module):
    """Base class: formulas -> embeddings, with a rollout cache of per-formula embeddings."""

    kind: str = "base"
    features: torch.Tensor  # a buffer: the vocabulary's token features

    def __init__(self, vocab: Vocabulary, output_dim: int, cache_size: int = 100_000) -> None:
        super().__init__()
        self.vocab = vocab
        self.output_dim = output_dim
        self.cache_size = cache_size
        self.register_buffer("features", vocab.feature_matrix(), persistent=False)
        self._cache: dict = {}  # formula (or formula, padded length) -> embedding
        self._cache_key: tuple | None = None

    # --- to be provided by subclasses ------------------------------------------------------
    def encode_distinct(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """(B, output_dim) embeddings of ``formulas`` (a list without repeats)."""
        raise NotImplementedError

    def hyperparameters(self) -> dict:
        """Plain-data architecture description (compared when a pretrained module is loaded)."""
        raise NotImplementedError

    # --- shared machinery ------------------------------------------------------------------
    @property
    def device(self) -> torch.device:
        return self.features.device

    def forward(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """(B, output_dim) embeddings, one per input formula (repeats computed once)."""
        formulas = _check_formulas(formulas)
        if not formulas:
            return self.features.new_zeros(0, self.output_dim)
        slot: dict[Formula, int] = {}
        for f in formulas:
            slot.setdefault(f, len(slot))
        emb = self.encode_distinct(list(slot))
        if len(slot) == len(formulas):
            return emb
        pos = torch.tensor([slot[f] for f in formulas], dtype=torch.long, device=emb.device)
        return emb[pos]

    def embed_formulas(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """``forward`` without gradients, reusing cached embeddings while the weights are fixed."""
        formulas = _check_formulas(formulas)
        self._check_cache()
        missing = list(dict.fromkeys(f for f in formulas if f not in self._cache))
        if missing:
            if len(self._cache) + len(missing) > self.cache_size:
                self._cache.clear()
            with torch.no_grad():
                emb = self.encode_distinct(missing)
            for f, row in zip(missing, emb):
                self._cache[f] = row
        if not formulas:
            return self.features.new_zeros(0, self.output_dim)
        return torch.stack([self._cache[f] for f in formulas])

    def clear_cache(self) -> None:
        """Forget cached embeddings (call after each optimizer step if weights change in place)."""
        self._cache.clear()
        self._cache_key = None

    def _check_cache(self) -> None:
        weights = tuple((p.data_ptr(), p._version) for p in self.parameters())
        key = (*weights, self.features.data_ptr(), self.training)
        if key != self._cache_key:
            self._cache.clear()
            self._cache_key = key


def _check_formulas(formulas: Sequence[Formula]) -> list[Formula]:
    formulas = list(formulas)
    for f in formulas:
        if not isinstance(f, Formula):
            raise TypeError(f"LTL encoders take ltlcore.Formula objects, got {type(f).__name__}")
    return formulas


class RGCNEncoder(FormulaEncoder):
    r"""The R-GCN of LTL2Action (Section 4.2, Eq. 2) over a formula's syntax DAG.

    Every subformula is a node; edges of four types :math:`\mathcal{R}` (self, unary operand,
    left operand, right operand) run from children to parents, and :math:`T` rounds of

    .. math::
        \mathbf{x}^{(t+1)}_v = \tanh\Big(\mathbf{b} + \sum_{r \in \mathcal{R}}
            \sum_{u \in \mathcal{N}^r(v)} \frac{1}{|\mathcal{N}^r(v)|}
            \mathbf{W}_r \big[\mathbf{x}^{(t)}_u ; \mathbf{x}^{(0)}_u\big]\Big)

    carry information bottom-up; the root's :math:`\mathbf{x}^{(T)}` (through an output
    layer) embeds the formula. This is the paper's Eq. 2 with :math:`\sigma = \tanh`, the
    input features concatenated to every message and a bias after the sum, as the authors'
    ``RGCN_8x32_ROOT_SHARED`` code has it; in a syntax DAG each relation gives a node at most
    one neighbour, so the normalisation is 1. Shared subformulas are computed once.

    Args:
        vocab: the token vocabulary (operators, constants, propositions) and its features.
        hidden: width of the node states :math:`\mathbf{x}^{(t)}` (32 in the paper).
        steps: message-passing rounds :math:`T` (8 in the paper).
        input_mode: how token features become :math:`\mathbf{x}^{(0)}`: ``"linear"`` (a
            learned ``Linear`` with bias, the authors' code) or ``"pad"`` (zero padding).
        bias: add the bias :math:`\mathbf{b}` after the sum over edges (DGL's
            ``RelGraphConv``).
        output: pass the root's state through an output ``Linear(hidden, hidden)``.
        cache_size: formula embeddings and syntax trees kept between calls.
    """

    kind = "gnn"

    def __init__(
        self,
        vocab: Vocabulary,
        hidden: int = 32,
        steps: int = 8,
        input_mode: str = "linear",
        bias: bool = True,
        output: bool = True,
        cache_size: int = 100_000,
    ) -> None:
        super().__init__(vocab, hidden, cache_size)
        if input_mode not in ("linear", "pad"):
            raise UserError(f"gnn input must be 'linear' or 'pad', got {input_mode!r}")
        if input_mode == "pad" and vocab.feature_dim > hidden:
            raise UserError(
                f"gnn input='pad' needs feature_dim <= hidden ({vocab.feature_dim} > {hidden}); "
                f"use input='linear' or a larger hidden size"
            )
        if steps < 1 or hidden < 1:
            raise UserError(
                f"gnn steps and hidden must be >= 1, got steps={steps}, hidden={hidden}"
            )
        self.hidden, self.steps, self.input_mode = hidden, steps, input_mode
        self.input_layer = nn.Linear(vocab.feature_dim, hidden) if input_mode == "linear" else None
        # W_r for r in EDGE_TYPES, acting on [x^t; x^0] (2*hidden) -> hidden; initialised as DGL's
        # RelGraphConv does: Xavier-uniform, gain sqrt(2), fans as torch computes them in 3-d
        self.weight = nn.Parameter(torch.empty(len(EDGE_TYPES), 2 * hidden, hidden))
        nn.init.xavier_uniform_(self.weight, gain=nn.init.calculate_gain("relu"))
        self.bias = nn.Parameter(torch.zeros(hidden)) if bias else None
        self.output_layer = nn.Linear(hidden, hidden) if output else None
        self.builder = UnionGraphBuilder(vocab)
        self._trees: dict[Formula, TreeGraph] = {}

    def hyperparameters(self) -> dict:
        return {"kind": self.kind, "hidden": self.hidden, "steps": self.steps,
                "input": self.input_mode, "bias": self.bias is not None,
                "output": self.output_layer is not None}

    def node_inputs(self, tokens: torch.Tensor) -> torch.Tensor:
        """x^0 for nodes with the given token ids: (n, hidden)."""
        feats = self.features[tokens]
        if self.input_layer is not None:
            return self.input_layer(feats)
        return nn.functional.pad(feats, (0, self.hidden - feats.shape[1]))

    def encode_distinct(self, formulas: Sequence[Formula]) -> torch.Tensor:
        return self.readout(self.encode_union(self.builder.build(formulas).to(self.device)))

    def readout(self, roots: torch.Tensor) -> torch.Tensor:
        """The formula embeddings from the roots' x^T: the output layer, if there is one."""
        return roots if self.output_layer is None else self.output_layer(roots)

    def encode_union(self, graph: UnionGraph) -> torch.Tensor:
        """Eq. 2 over the DAG of distinct subformulas, T steps; returns the roots' x^T.

        Each step is one gather and one matmul: node v's row holds the states of its self,
        unary, left and right neighbours side by side, ``[x_v; x_u; x_l; x_r]`` (4 hidden
        wide), and the four W_r stacked make ``sum_r W_r x_r`` a single product. The x^0 half
        of the messages, and the bias, are the same at every step, so they are computed once.
        Row n is an all-zero "no such child" node: its x^0 is zero, its neighbours are itself
        and it gets no bias, so it stays zero at every step and a missing child sends nothing.
        """
        n, h = graph.num_nodes, self.hidden
        x0 = self.node_inputs(graph.tokens)
        x0 = torch.cat([x0, x0.new_zeros(1, h)])
        sentinel = graph.tokens.new_full((1,), n)
        neighbours = torch.stack([torch.arange(n + 1, device=x0.device),
                                  *(torch.cat([k, sentinel])
                                    for k in (graph.unary, graph.left, graph.right))],
                                 dim=1).reshape(-1)

        def side_by_side(x: torch.Tensor) -> torch.Tensor:
            return x.index_select(0, neighbours).view(n + 1, 4 * h)

        w_state = self.weight[:, :h, :].reshape(4 * h, h)
        const = side_by_side(x0) @ self.weight[:, h:, :].reshape(4 * h, h)
        if self.bias is not None:
            const = const + torch.cat([self.bias.expand(n, h), x0.new_zeros(1, h)])
        x = x0
        for _ in range(self.steps):
            x = torch.tanh(torch.addmm(const, side_by_side(x), w_state))
        return x[graph.roots]

    def encode_tree_by_tree(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """Reference: Eq. 2 literally (sums over typed edges), one expanded tree at a time."""
        root = torch.zeros(1, dtype=torch.long)
        out = [self.encode_trees(self.tree(f), root) for f in _check_formulas(formulas)]
        return self.readout(torch.cat(out)) if out else self.features.new_zeros(0, self.hidden)

    def encode_forest(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """Eq. 2 over the disjoint union of the expanded trees (batching without sharing)."""
        formulas = _check_formulas(formulas)
        if not formulas:
            return self.features.new_zeros(0, self.hidden)
        forest, roots = concat_trees([self.tree(f) for f in formulas])
        return self.readout(self.encode_trees(forest, roots))

    def tree(self, formula: Formula) -> TreeGraph:
        """Cached expanded tree of ``formula``."""
        tree = self._trees.get(formula)
        if tree is None:
            if len(self._trees) >= self.cache_size:
                self._trees.clear()
            tree = self._trees[formula] = tree_graph(formula, self.vocab)
        return tree

    def encode_trees(self, tree: TreeGraph, roots: torch.Tensor) -> torch.Tensor:
        """Eq. 2 literally: sums of W_r [x_u; x_u^0] over typed edges (+ bias); rows ``roots``.

        No 1/|N_r(v)| normalisation: in a syntax tree each node has at most one edge of each type.
        """
        dev = self.device
        src, dst, etype = tree.edge_src.to(dev), tree.edge_dst.to(dev), tree.edge_type.to(dev)
        x0 = self.node_inputs(tree.tokens.to(dev))
        x = x0
        for _ in range(self.steps):
            inp = torch.cat([x, x0], dim=1)
            msg = torch.bmm(inp[src].unsqueeze(1), self.weight[etype]).squeeze(1)
            total = torch.zeros_like(x).index_add_(0, dst, msg)
            x = torch.tanh(total if self.bias is None else total + self.bias)
        return x[roots.to(dev)]


RNN_VARIANTS = ("padded-last", "exact")


class SequenceEncoder(FormulaEncoder):
    """2-layer bidirectional GRU or LSTM over the formula's prefix tokens.

    ``variant="padded-last"`` (the authors' ``GRUModel``/``LSTMModel``): token ids start at 1 and
    go through ``nn.Embedding(len(vocab) + 1, embedding)``; the batch is padded at the end with id
    0 (a token with its own embedding row) to its longest formula, not packed, and the output
    ``Linear(2 * hidden, 2 * hidden)`` reads the RNN output at the last padded position. A
    formula's embedding then depends on the batch it is in, through the padded length only, so
    rollouts cache it per (formula, padded length).
    ``variant="exact"``: one-hot token features, and the embedding is the concatenated final
    states of both directions at each formula's own length (equal to a packed RNN).
    """

    def __init__(
        self,
        vocab: Vocabulary,
        cell: str = "gru",
        hidden: int = 16,
        layers: int = 2,
        variant: str = "padded-last",
        embedding: int = 32,
        cache_size: int = 100_000,
    ) -> None:
        super().__init__(vocab, 2 * hidden, cache_size)
        rnn_types = {"gru": nn.GRU, "lstm": nn.LSTM}
        if cell not in rnn_types:
            raise UserError(f"sequence encoder cell must be 'gru' or 'lstm', got {cell!r}")
        if variant not in RNN_VARIANTS:
            raise UserError(
                f"sequence encoder variant must be one of {RNN_VARIANTS}, got {variant!r}"
            )
        if hidden < 1 or layers < 1 or embedding < 1:
            raise UserError(f"rnn hidden, layers and embedding must be >= 1, got {hidden}, "
                             f"{layers}, {embedding}")
        self.kind, self.hidden, self.layers, self.variant = cell, hidden, layers, variant
        padded = variant == "padded-last"
        self.embedding_dim = embedding if padded else vocab.feature_dim
        self.embedding = nn.Embedding(len(vocab) + 1, embedding) if padded else None
        self.rnn = rnn_types[cell](self.embedding_dim, hidden, num_layers=layers,
                                   bidirectional=True, batch_first=True)
        self.output_layer = nn.Linear(2 * hidden, 2 * hidden) if padded else None
        self._ids: dict[Formula, torch.Tensor] = {}
        # padded-last: every batch is padded to at least this many tokens (the rollout's
        # longest formula during a PPO update, see ActorCritic.start_update; else 0)
        self.pad_floor = 0

    def hyperparameters(self) -> dict:
        hp = {"kind": self.kind, "hidden": self.hidden, "layers": self.layers}
        if self.variant != "exact":
            hp.update(variant=self.variant, embedding=self.embedding_dim)
        return hp

    def token_ids(self, formula: Formula) -> torch.Tensor:
        """Cached prefix token ids of ``formula`` (a CPU long tensor; from 1 when padded-last)."""
        ids = self._ids.get(formula)
        if ids is None:
            if len(self._ids) >= self.cache_size:
                self._ids.clear()
            shift = 1 if self.embedding is not None else 0
            ids = self._ids[formula] = torch.tensor(
                [i + shift for i in self.vocab.prefix_ids(formula)], dtype=torch.long)
        return ids

    def encode_distinct(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """The embeddings of ``formulas``, padded together (the batch's longest sets the length)."""
        seqs = [self.token_ids(f) for f in formulas]
        if self.embedding is not None:
            return self._encode_padded(seqs, max(self.pad_floor, *(len(s) for s in seqs)))
        padded = pad_sequence(seqs, batch_first=True).to(self.device)
        lengths = torch.tensor([len(s) for s in seqs], dtype=torch.long)
        return bidirectional_final_states(self.rnn, self.features[padded], lengths)

    def _encode_padded(self, seqs: list[torch.Tensor], length: int) -> torch.Tensor:
        """padded-last: the token id sequences padded with id 0 to ``length``, read there."""
        assert self.embedding is not None and self.output_layer is not None  # padded-last
        padded = torch.zeros(len(seqs), length, dtype=torch.long)
        for row, ids in zip(padded, seqs):
            row[: len(ids)] = ids
        out = bidirectional_outputs(self.rnn, self.embedding(padded.to(self.device)))
        return self.output_layer(out[:, -1, :])

    def embed_formulas(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """Without gradients, reusing cached embeddings while weights are fixed.

        padded-last: a formula's embedding depends on its batch only through the padded length
        (each row of the RNN is computed on its own), so the cache is keyed by (formula, length)
        and only the pairs not seen yet are computed, padded to the same length. The results
        equal those of encoding the whole batch to float rounding, not bit for bit: BLAS may
        round a row of a product differently with the number of rows (on some CPUs only a
        one-row product differs, on others any size).
        """
        if self.embedding is None:
            return super().embed_formulas(formulas)
        formulas = _check_formulas(formulas)
        if not formulas:
            return self.features.new_zeros(0, self.output_dim)
        self._check_cache()
        length = max(self.pad_floor, *(len(self.token_ids(f)) for f in formulas))
        keys = [(f, length) for f in formulas]
        missing = list(dict.fromkeys(k for k in keys if k not in self._cache))
        if missing:
            if len(self._cache) + len(missing) > self.cache_size:
                self._cache.clear()
            with torch.no_grad():
                emb = self._encode_padded([self.token_ids(f) for f, _ in missing], length)
            for key, row in zip(missing, emb):
                self._cache[key] = row
        return torch.stack([self._cache[k] for k in keys])

    def encode_packed(self, formulas: Sequence[Formula]) -> torch.Tensor:
        """Reference for the exact variant: ``torch.nn`` over packed sequences (slow on CPU)."""
        formulas = _check_formulas(formulas)
        if self.embedding is not None:
            raise ValueError("encode_packed is the reference of variant='exact'")
        if not formulas:
            return self.features.new_zeros(0, self.output_dim)
        seqs = [self.token_ids(f) for f in formulas]
        lengths = torch.tensor([len(s) for s in seqs], dtype=torch.long)
        x = self.features[pad_sequence(seqs, batch_first=True).to(self.device)]
        packed = pack_padded_sequence(x, lengths, batch_first=True, enforce_sorted=False)
        _, hn = self.rnn(packed)
        if isinstance(hn, tuple):  # LSTM: (h_n, c_n)
            hn = hn[0]
        last = hn.view(self.layers, 2, len(seqs), self.hidden)[-1]  # last layer, both directions
        return torch.cat([last[0], last[1]], dim=1)


class ProgressVectorEncoder(nn.Module):
    """Myopic baseline's task input: the per-proposition {1, 0, -1} vector.

    With ``hidden`` (the authors' code: ``(64, 32)``) it goes through Linear + tanh layers of
    those widths; with ``hidden=()`` it is used as is.
    """

    kind = "myopic"

    def __init__(self, num_propositions: int, hidden: Sequence[int] = (64, 32)) -> None:
        super().__init__()
        self.num_propositions = num_propositions
        self.hidden = tuple(int(h) for h in hidden)
        layers: list[nn.Module] = []
        width = num_propositions
        for out in self.hidden:
            layers += [nn.Linear(width, out), nn.Tanh()]
            width = out
        self.net = nn.Sequential(*layers)
        self.output_dim = width

    def forward(self, vectors: torch.Tensor) -> torch.Tensor:
        if vectors.dim() != 2 or vectors.shape[1] != self.num_propositions:
            raise ValueError(f"myopic task must have shape (N, {self.num_propositions}), "
                             f"got {tuple(vectors.shape)}")
        return self.net(vectors.float())

    def hyperparameters(self) -> dict:
        return {"kind": self.kind, "num_propositions": self.num_propositions,
                "hidden": list(self.hidden)}


def build_encoder(kind: str, vocab: Vocabulary, **kwargs) -> FormulaEncoder:
    """An LTL module by name: 'gnn', 'gru' or 'lstm'."""
    if kind == "gnn":
        return RGCNEncoder(vocab, **kwargs)
    if kind in ("gru", "lstm"):
        return SequenceEncoder(vocab, cell=kind, **kwargs)
    raise UserError(f"formula encoder must be one of 'gnn', 'gru', 'lstm', got {kind!r}")
