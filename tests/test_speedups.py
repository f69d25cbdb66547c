"""bench/speedups.py's baselines compute what the code they stand in for computes."""

import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from speedups import _messages_then_gather  # noqa: E402

from ltlcore import parse  # noqa: E402
from ltlrl.agents.encoders import RGCNEncoder  # noqa: E402
from ltlrl.agents.vocabulary import Vocabulary  # noqa: E402


def test_the_old_rgcn_step_gives_the_gathered_step_s_embeddings_to_float_rounding():
    torch.manual_seed(0)
    enc = RGCNEncoder(Vocabulary(list("abcdef")))
    with torch.no_grad():
        enc.bias.normal_()
    formulas = [parse(f) for f in ("a", "!a U (b & F c)", "G(!d) & F(e | f)",
                                   "F(a & F(b & F c)) & G !d", "(a U b) U (c U !d)")]
    graph = enc.builder.build(formulas)
    new, old = enc.encode_union(graph), _messages_then_gather(enc, graph)
    assert new.shape == (len(formulas), enc.hidden)
    assert torch.allclose(new, old, atol=1e-6, rtol=0)
    assert not torch.allclose(new, torch.zeros_like(new))
