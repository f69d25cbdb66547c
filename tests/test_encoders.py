"""Vocabulary, graph construction and the LTL modules (R-GCN, GRU, LSTM)."""

from __future__ import annotations

import gymnasium as gym
import pytest
import torch
from hypothesis import given
from hypothesis import strategies as st
from strategies import formulas

from ltlcore.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Next,
    Not,
    Or,
    Release,
    Until,
)
from ltlrl.agents.encoders import (
    RGCNEncoder,
    SequenceEncoder,
    build_encoder,
    count_parameters,
)
from ltlrl.agents.graph_batch import (
    LEFT,
    RIGHT,
    SELF,
    UNARY,
    UnionGraphBuilder,
    tree_graph,
)
from ltlrl.agents.model import ModelConfig, build_model
from ltlrl.agents.vocabulary import OPERATOR_TOKENS, Vocabulary, binary_children
from ltlrl.envs.spaces import FormulaSpace

LETTERS = tuple("abcdefghijkl")
a, b, c, d, j, k, p, r = (Atom(x) for x in "abcdjkpr")


def paper_batch() -> list:
    """Formulas shaped like the paper's tasks, with shared subterms and constants."""
    seq = lambda *xs: Eventually(And(xs[0], seq(*xs[1:]))) if len(xs) > 1 else Eventually(xs[0])  # noqa: E731
    avoid = Until(Not(a), And(b, Until(Not(c), d)))
    return [
        avoid, seq(a, b, c), And(seq(a, b), seq(c, d)), And(avoid, seq(a, b, c, d)),
        Or(a, b, c, d), And(a, a), TRUE, FALSE, a, seq(a, b, c), Next(Next(a)),
    ]


# --- vocabulary ---------------------------------------------------------------------------

def test_vocabulary_tokens_and_features() -> None:
    vocab = Vocabulary(LETTERS)
    assert len(vocab) == len(OPERATOR_TOKENS) + 12 == 28
    assert vocab.feature_matrix().shape == (28, 28)
    assert torch.equal(vocab.feature_matrix(), torch.eye(28))
    assert vocab.token_id(a) == 16 and vocab.token_id(Atom("l")) == 27
    assert vocab.tokens[vocab.token_id(TRUE)] == "true"
    assert vocab.tokens[vocab.token_id(Until(a, b))] == "until"


def test_authors_token_set_is_their_22_entry_one_hot() -> None:
    vocab = Vocabulary(LETTERS, token_set="authors")
    feats = vocab.feature_matrix()
    assert vocab.feature_dim == 22 and feats.shape == (28, 22)  # 7 + 2 + 12 + one dummy
    used = [Until(a, b), And(a, b), Or(a, b), Not(a), Next(a), Eventually(a), Always(a),
            TRUE, FALSE, *(Atom(x) for x in LETTERS)]
    rows = feats[[vocab.token_id(f) for f in used]]
    assert torch.equal(rows.sum(1), torch.ones(21))  # one-hot rows ...
    assert torch.equal(rows.sum(0), torch.eye(22)[:21].sum(0))  # in distinct columns; a dummy
    with pytest.raises(ValueError, match="operator 'release' has no column.*token_set='ltlcore'"):
        vocab.token_id(Release(a, b))
    assert Vocabulary(("a", "b"), token_set="authors").feature_dim == 7 + 15
    with pytest.raises(ValueError, match="token_set must be one of"):
        Vocabulary(LETTERS, token_set="spot")
    space = gym.spaces.Dict({"task": FormulaSpace(LETTERS)})
    model = build_model(space, gym.spaces.Discrete(4), LETTERS, ModelConfig(token_set="authors"))
    x0 = model.ltl_module.input_layer
    # the unit-row init spreads each row over 22 columns: a token's x^0 has norm sqrt(32/22)
    assert x0.in_features == 22
    assert torch.allclose(x0.weight[:, :21].norm(dim=0).mean(), torch.tensor((32 / 22) ** 0.5),
                          atol=0.1)


def test_vocabulary_rejects_unknown_proposition_naming_allowed() -> None:
    vocab = Vocabulary(("a", "b"))
    with pytest.raises(ValueError, match=r"'z' is not in the vocabulary; allowed: a, b"):
        vocab.token_id(Atom("z"))
    with pytest.raises(ValueError, match="not in the vocabulary"):
        vocab.token_id(Atom("not"))  # an atom named like an operator token is not the operator
    with pytest.raises(ValueError, match="distinct"):
        Vocabulary(("a", "a"))
    with pytest.raises(ValueError, match="proposition_encoding"):
        Vocabulary(("a",), encoding="binary")


def test_random_encoding_unit_vectors_depend_on_name_only() -> None:
    v1 = Vocabulary(("a", "b", "c"), encoding="random", random_dim=3)
    v2 = Vocabulary(("x", "c", "a"), encoding="random", random_dim=3)
    m1, m2 = v1.proposition_matrix(), v2.proposition_matrix()
    assert m1.shape == (3, 3) and v1.feature_dim == 16 + 3
    assert torch.allclose(m1.norm(dim=1), torch.ones(3))
    assert torch.equal(m1[0], m2[2]) and torch.equal(m1[2], m2[1])
    assert not torch.equal(m1[0], m1[1])
    other_seed = Vocabulary(("a",), encoding="random", seed=1).proposition_matrix()
    assert not torch.equal(other_seed[0], m1[0])


def test_binarization_nests_to_the_left_by_default_as_the_authors_spot_output() -> None:
    # Spot prints a | b | !c in prefix form as "| | a b ! c", which their parser read back as
    # ((a | b) | !c): the first n-1 operands form the left child
    assert binary_children(And(a, b, c)) == (And(a, b), c)
    assert binary_children(And(b, c)) == (b, c)
    vocab = Vocabulary(LETTERS)
    names = [vocab.tokens[i] for i in vocab.prefix_ids(Or(a, b, Not(c)))]
    assert names == ["or", "or", "a", "b", "not", "c"]
    names = [vocab.tokens[i] for i in vocab.prefix_ids(Until(Not(a), And(b, c, d)))]
    assert names == ["until", "not", "a", "and", "and", "b", "c", "d"]


def test_right_nesting_is_an_option() -> None:
    assert binary_children(And(a, b, c), "right") == (a, And(b, c))
    vocab = Vocabulary(LETTERS, nesting="right")
    names = [vocab.tokens[i] for i in vocab.prefix_ids(Or(a, b, Not(c)))]
    assert names == ["or", "a", "or", "b", "not", "c"]
    right = tree_graph(Or(a, b, c), vocab)
    left = tree_graph(Or(a, b, c), Vocabulary(LETTERS))
    # the same five nodes; the inner "or" hangs off the root's left (1) or right (2) slot
    assert right.tokens.tolist() == [vocab.index[t] for t in ("or", "a", "or", "b", "c")]
    assert left.tokens.tolist() == [vocab.index[t] for t in ("or", "or", "a", "b", "c")]
    with pytest.raises(ValueError, match="nesting must be one of"):
        Vocabulary(LETTERS, nesting="middle")


# --- graphs -----------------------------------------------------------------------------------

def test_tree_graph_edge_types_of_paper_example() -> None:
    # Figure 1(b): !r U (j & (!p U k))
    f = Until(Not(r), And(j, Until(Not(p), k)))
    vocab = Vocabulary(("j", "k", "p", "r"))
    g = tree_graph(f, vocab)
    n = 9
    assert g.tokens.shape == (n,)
    types = g.edge_type.tolist()
    assert types.count(SELF) == n
    assert types.count(UNARY) == 2  # r -> !r, p -> !p
    assert types.count(LEFT) == 3 and types.count(RIGHT) == 3
    for s, t, e in zip(g.edge_src.tolist(), g.edge_dst.tolist(), types):
        if e == SELF:
            assert s == t
        else:  # child -> parent: children are discovered after (numbered above) their parent
            assert s > t
    root_in = {e for s, t, e in zip(g.edge_src.tolist(), g.edge_dst.tolist(), types) if t == 0}
    assert root_in == {SELF, LEFT, RIGHT}


def test_union_graph_shares_subformulas() -> None:
    vocab = Vocabulary(LETTERS)
    shared = Until(Not(a), b)
    batch = [And(shared, c), shared, Or(shared, Not(a)), And(shared, c)]
    g = UnionGraphBuilder(vocab).build(batch)
    distinct = {shared, a, Not(a), b, c, And(shared, c), Or(shared, Not(a))}
    assert g.num_nodes == len(distinct)
    assert g.roots[0] == g.roots[3] and len(set(g.roots.tolist())) == 3
    for v in range(g.num_nodes):  # children come before parents
        for idx in (g.unary[v], g.left[v], g.right[v]):
            assert idx == g.num_nodes or idx < v


# --- R-GCN ---------------------------------------------------------------------------------

def test_rgcn_parameter_count_and_shape() -> None:
    vocab = Vocabulary(LETTERS)
    enc = RGCNEncoder(vocab)
    # W_r for 4 edge types + its bias + linear input + output layer
    expected = 4 * (32 + 32) * 32 + 32 + (28 * 32 + 32) + (32 * 32 + 32)
    assert count_parameters(enc) == expected
    padded = RGCNEncoder(vocab, input_mode="pad", bias=False, output=False)
    assert count_parameters(padded) == 4 * 64 * 32
    print(f"\nR-GCN parameters (12 letters): linear input {expected}, padded input "
          f"{count_parameters(padded)}")
    assert enc(paper_batch()).shape == (len(paper_batch()), 32)
    with pytest.raises(ValueError, match="feature_dim <= hidden"):
        RGCNEncoder(Vocabulary([f"p{i}" for i in range(20)]), input_mode="pad")


def test_rgcn_init_is_dgl_xavier_with_relu_gain() -> None:
    torch.manual_seed(0)
    enc = RGCNEncoder(Vocabulary(LETTERS))
    # torch's fans of a (4, 64, 32) tensor: fan_in = 64 * 32, fan_out = 4 * 32
    bound = 2 ** 0.5 * (6 / (64 * 32 + 4 * 32)) ** 0.5
    assert enc.weight.abs().max() <= bound and enc.weight.abs().max() > 0.95 * bound
    assert torch.equal(enc.bias, torch.zeros(32))


def literal_rgcn(enc: RGCNEncoder, formula) -> torch.Tensor:
    """The authors' R-GCN written out node by node over the expanded syntax tree: x_v^{t+1} =
    tanh(b + sum over edges (u -> v, r) of [x_u^t; x_u^0] W_r), the edges being v's self-loop
    and one edge from each child (unary, or left and right); the embedding is Linear(x_root^T)."""
    nodes, edges = [], []

    def visit(f) -> int:
        v = len(nodes)
        nodes.append(f)
        edges.append((v, v, SELF))
        kids = binary_children(f)
        rels = [UNARY] if len(kids) == 1 else [LEFT, RIGHT]
        for rel, kid in zip(rels, kids):
            edges.append((visit(kid), v, rel))
        return v

    visit(formula)
    x0 = [enc.node_inputs(torch.tensor([enc.vocab.token_id(f)]))[0] for f in nodes]
    x = list(x0)
    for _ in range(enc.steps):
        total = [enc.bias.clone() for _ in nodes]
        for u, v, rel in edges:
            total[v] = total[v] + torch.cat([x[u], x0[u]]) @ enc.weight[rel]
        x = [torch.tanh(t) for t in total]
    return enc.output_layer(x[0])


def test_rgcn_equals_literal_per_tree_computation() -> None:
    torch.manual_seed(3)
    enc = RGCNEncoder(Vocabulary(LETTERS))
    with torch.no_grad():
        enc.bias.normal_()  # a non-zero bias, so that its place in the sum is tested
    batch = [Until(Not(a), And(b, Until(Not(c), d))), Eventually(And(a, Eventually(b))), a,
             And(Until(Not(a), b), Until(Not(c), d)), Or(Next(j), TRUE)]
    expected = torch.stack([literal_rgcn(enc, f) for f in batch])
    assert torch.allclose(enc(batch), expected, atol=1e-5)
    assert torch.allclose(enc.encode_tree_by_tree(batch), expected, atol=1e-5)


@pytest.mark.parametrize("mode", ["linear", "pad"])
def test_rgcn_union_equals_tree_by_tree(mode: str) -> None:
    torch.manual_seed(0)
    enc = RGCNEncoder(Vocabulary(LETTERS), input_mode=mode)
    with torch.no_grad():
        enc.bias.normal_()
    batch = paper_batch()
    union, trees = enc(batch), enc.encode_tree_by_tree(batch)
    assert torch.allclose(union, trees, atol=1e-5)
    assert torch.allclose(enc.encode_forest(batch), trees, atol=1e-5)
    enc64 = enc.double()
    enc64.features = enc64.features.double()
    assert torch.allclose(enc64(batch), enc64.encode_tree_by_tree(batch), atol=1e-10, rtol=0)


@given(st.lists(formulas(atoms=("a", "b", "c"), max_leaves=10), min_size=1, max_size=6))
def test_rgcn_union_equals_tree_by_tree_random(batch: list) -> None:
    enc = _shared_rgcn()
    assert torch.allclose(enc(batch), enc.encode_tree_by_tree(batch), atol=1e-9, rtol=0)


_RGCN64: list[RGCNEncoder] = []


def _shared_rgcn() -> RGCNEncoder:
    if not _RGCN64:
        torch.manual_seed(1)
        enc = RGCNEncoder(Vocabulary(("a", "b", "c"))).double()
        enc.features = enc.features.double()
        with torch.no_grad():
            enc.bias.normal_()
        _RGCN64.append(enc)
    return _RGCN64[0]


def test_rgcn_messages_flow_up_at_most_T_edges() -> None:
    torch.manual_seed(0)
    enc = RGCNEncoder(Vocabulary(LETTERS), steps=3)
    deep = lambda leaf, n: leaf if n == 0 else Next(deep(leaf, n - 1))  # noqa: E731
    # a leaf 3 edges below the root reaches it (its x^0 enters at step 1); 4 edges does not
    assert not torch.allclose(enc([deep(a, 3)]), enc([deep(b, 3)]))
    assert torch.equal(enc([deep(a, 4)]), enc([deep(b, 4)]))


def test_rgcn_distinguishes_left_and_right() -> None:
    enc = RGCNEncoder(Vocabulary(LETTERS))
    assert not torch.allclose(enc([Until(a, b)]), enc([Until(b, a)]))


def test_deep_formulas_do_not_recurse() -> None:
    f = a
    for _ in range(3000):
        f = Next(f)
    vocab = Vocabulary(LETTERS)
    for enc in (RGCNEncoder(vocab), SequenceEncoder(vocab, "gru")):
        assert enc([f, a]).shape == (2, 32)


def test_gradients_reach_all_rgcn_weights() -> None:
    enc = RGCNEncoder(Vocabulary(LETTERS))
    enc(paper_batch()).sum().backward()
    assert enc.weight.grad is not None and (enc.weight.grad.abs().sum(dim=(1, 2)) > 0).all()
    assert enc.input_layer.weight.grad.abs().sum() > 0
    assert enc.bias.grad.abs().sum() > 0 and enc.output_layer.weight.grad.abs().sum() > 0


# --- sequence encoders -----------------------------------------------------------------------

@pytest.mark.parametrize("cell,gates", [("gru", 3), ("lstm", 4)])
def test_sequence_encoder_shape_and_parameters(cell: str, gates: int) -> None:
    h = 16
    layer = lambda d_in: 2 * gates * (h * d_in + h * h + 2 * h)  # noqa: E731  two directions
    exact = build_encoder(cell, Vocabulary(LETTERS), variant="exact")
    assert count_parameters(exact) == layer(28) + layer(2 * h)
    paper = build_encoder(cell, Vocabulary(LETTERS))
    # embedding of 28 tokens + the padding id 0, 32 wide; the RNN; the output Linear(32, 32)
    assert count_parameters(paper) == 29 * 32 + layer(32) + layer(2 * h) + 32 * 32 + 32
    print(f"\n{cell.upper()} parameters (12 letters): {count_parameters(paper)}")
    for enc in (exact, paper):
        assert enc(paper_batch()).shape == (len(paper_batch()), 32)


@pytest.mark.parametrize("cell", ["gru", "lstm"])
def test_padded_last_reads_the_last_padded_position(cell: str) -> None:
    torch.manual_seed(0)
    enc = build_encoder(cell, Vocabulary(LETTERS))
    short, long_ = Until(Not(a), b), And(Until(Not(a), And(b, Until(Not(c), d))), Eventually(j))
    ids = [enc.token_ids(f) for f in (short, long_)]
    assert ids[0].tolist() == [i + 1 for i in enc.vocab.prefix_ids(short)] and min(ids[0]) >= 1
    padded = torch.zeros(2, len(ids[1]), dtype=torch.long)  # id 0 pads at the end
    padded[0, :len(ids[0])], padded[1] = ids[0], ids[1]
    out, _ = enc.rnn(enc.embedding(padded))
    expected = enc.output_layer(out[:, -1, :])
    assert torch.allclose(enc([short, long_]), expected, atol=1e-6)
    # the short formula's embedding depends on how far the batch pads it, as in the authors' code
    assert not torch.allclose(enc([short]), enc([short, long_])[:1])
    assert torch.allclose(enc.embed_formulas([short, long_]), expected, atol=1e-6)


@pytest.mark.parametrize("cell", ["gru", "lstm"])
def test_sequence_batching_equals_one_by_one(cell: str) -> None:
    torch.manual_seed(0)
    enc = build_encoder(cell, Vocabulary(LETTERS), variant="exact")
    batch = paper_batch()
    alone = torch.cat([enc([f]) for f in batch])
    assert torch.allclose(enc(batch), alone, atol=1e-6)
    assert not torch.allclose(enc([Until(a, b)]), enc([Until(b, a)]))


# --- rollout cache ---------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["gnn", "gru", "lstm"])
def test_embedding_cache_follows_weight_changes(kind: str) -> None:
    torch.manual_seed(0)
    extra = {} if kind == "gnn" else {"variant": "exact"}
    enc = build_encoder(kind, Vocabulary(LETTERS), **extra)
    batch = paper_batch()
    cached = enc.embed_formulas(batch)
    assert not cached.requires_grad
    assert torch.allclose(cached, enc(batch), atol=1e-6)
    assert len(enc._cache) == len(set(batch))
    opt = torch.optim.SGD(enc.parameters(), lr=0.5)
    enc(batch).sum().backward()
    opt.step()  # in-place update: the cache must notice
    fresh = enc(batch).detach()
    assert not torch.allclose(cached, fresh)
    assert torch.allclose(enc.embed_formulas(batch), fresh, atol=1e-6)
    enc.clear_cache()
    assert not enc._cache


@pytest.mark.parametrize("cell", ["gru", "lstm"])
def test_padded_last_rollout_cache_gives_the_whole_batch_results(cell: str) -> None:
    torch.manual_seed(0)
    enc = build_encoder(cell, Vocabulary(LETTERS))
    pool = paper_batch()
    gen = torch.Generator().manual_seed(1)
    batches = [[pool[0]] * 3, [pool[3]], [pool[0], pool[3]], [pool[1], pool[0], pool[3]]]
    batches += [[pool[i] for i in torch.randint(len(pool), (n,), generator=gen).tolist()]
                for n in [1, 2, 16, 16, 5, 16, 1, 16]]
    computed: list[int] = []
    encode = enc._encode_padded
    for batch in batches:
        with torch.no_grad():
            whole = enc(batch)
        enc._encode_padded = lambda seqs, length: computed.append(len(seqs)) or encode(seqs, length)
        torch.testing.assert_close(enc.embed_formulas(batch), whole, rtol=0, atol=1e-6)
        del enc._encode_padded
    lengths = {len(enc.token_ids(f)) for f in pool}
    assert {key[1] for key in enc._cache} <= lengths  # keyed by (formula, padded length)
    assert len(enc._cache) < sum(len(b) for b in batches)
    assert sum(computed) == len(enc._cache)  # each (formula, length) pair computed once


def test_encoders_reject_non_formulas() -> None:
    enc = RGCNEncoder(Vocabulary(LETTERS))
    with pytest.raises(TypeError, match="ltlcore.Formula"):
        enc(["F a"])
    with pytest.raises(ValueError, match="'z' is not in the vocabulary"):
        enc([Eventually(Atom("z"))])


# --- padded (fast) bidirectional RNN == packed torch.nn RNN --------------------------------

@pytest.mark.parametrize("cell", ["gru", "lstm"])
@pytest.mark.parametrize("layers", [1, 2, 3])
def test_padded_rnn_equals_packed_rnn_with_gradients(cell: str, layers: int) -> None:
    from torch.nn.utils.rnn import pack_padded_sequence

    from ltlrl.agents.padded_rnn import bidirectional_final_states
    torch.manual_seed(layers)
    rnn_type = torch.nn.GRU if cell == "gru" else torch.nn.LSTM
    rnn = rnn_type(7, 5, num_layers=layers, bidirectional=True, batch_first=True)
    lengths = torch.tensor([1, 9, 4, 9, 2, 6])
    x = torch.randn(6, 9, 7, requires_grad=True)
    weights = torch.randn(6, 10)

    def run(fn) -> tuple[torch.Tensor, list[torch.Tensor]]:
        rnn.zero_grad()
        x.grad = None
        out = fn()
        (out * weights).sum().backward()
        return out.detach(), [p.grad.clone() for p in rnn.parameters()] + [x.grad.clone()]

    def packed() -> torch.Tensor:
        packed_x = pack_padded_sequence(x, lengths, batch_first=True, enforce_sorted=False)
        hn = rnn(packed_x)[1]
        hn = hn[0] if isinstance(hn, tuple) else hn
        last = hn.view(layers, 2, 6, 5)[-1]
        return torch.cat([last[0], last[1]], dim=1)

    ref, ref_grads = run(packed)
    out, grads = run(lambda: bidirectional_final_states(rnn, x, lengths))
    assert torch.allclose(out, ref, atol=1e-6, rtol=0)
    for g, r in zip(grads, ref_grads):
        assert torch.allclose(g, r, atol=1e-5, rtol=0)
    # right padding values never matter
    x2 = x.detach().clone()
    x2[0, 1:] = 100.0
    assert torch.allclose(bidirectional_final_states(rnn, x2, lengths), out, atol=1e-6, rtol=0)


@pytest.mark.parametrize("cell", ["gru", "lstm"])
def test_sequence_encoder_equals_packed_reference(cell: str) -> None:
    torch.manual_seed(0)
    enc = build_encoder(cell, Vocabulary(LETTERS), variant="exact")
    batch = paper_batch()
    assert torch.allclose(enc(batch), enc.encode_packed(batch), atol=1e-6, rtol=0)


def test_union_graph_does_not_depend_on_what_the_builder_saw_before() -> None:
    vocab = Vocabulary(LETTERS)
    batch = [And(Until(Not(a), b), c), Or(Next(a), c), Until(Not(a), b)]
    fresh = UnionGraphBuilder(vocab).build(batch)
    used = UnionGraphBuilder(vocab)
    used.build([Eventually(And(c, Next(b))), Or(Next(a), d)])  # other subterms get ids first
    again = used.build(batch)
    for field in ("tokens", "unary", "left", "right", "roots"):
        assert torch.equal(getattr(fresh, field), getattr(again, field)), field


@pytest.mark.parametrize("cell", ["gru", "lstm"])
def test_bidirectional_outputs_equal_torch_nn_with_gradients(cell: str) -> None:
    from ltlrl.agents.padded_rnn import bidirectional_outputs
    torch.manual_seed(2)
    rnn = (torch.nn.GRU if cell == "gru" else torch.nn.LSTM)(6, 4, num_layers=2, bidirectional=True,
                                                             batch_first=True)
    x = torch.randn(5, 7, 6, requires_grad=True)
    weights = torch.randn(5, 7, 8)
    grads = []
    for fn in (lambda: rnn(x)[0], lambda: bidirectional_outputs(rnn, x)):
        rnn.zero_grad()
        x.grad = None
        out = fn()
        (out * weights).sum().backward()
        grads.append((out.detach(), [p.grad.clone() for p in rnn.parameters()] + [x.grad.clone()]))
    (ref, ref_grads), (out, out_grads) = grads
    assert torch.allclose(out, ref, atol=1e-6, rtol=0)
    for g, r in zip(out_grads, ref_grads):
        assert torch.allclose(g, r, atol=1e-5, rtol=0)
