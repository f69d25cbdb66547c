"""bench/temperature_probe.py on the shipped LetterWorld seq agent: T = 1 is the policy as
trained, a tiny T is its greedy policy, and the network is left as it was."""

import sys
from pathlib import Path

import pytest
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from temperature_probe import network, suite_at, tempered  # noqa: E402

from ltlrl.evaluation import evaluate_formulas  # noqa: E402
from ltlrl.training.checkpoint import load_run  # noqa: E402

SHIPPED = "shipped:letterworld-seq-1m"


@pytest.fixture(scope="module")
def run():
    return load_run(SHIPPED)


@pytest.fixture
def suite(tmp_path):
    path = tmp_path / "suite.ltl"
    path.write_text("F a\nF (b & F c)\n!d U e\n")
    return str(path)


def _plain(run, suite, deterministic=False):
    return [(s["success_rate"], s["mean_steps_to_success"])
            for _, st in evaluate_formulas(run, suite, episodes=16, seed=5, maps="fresh",
                                           deterministic=deterministic)
            for s in [st.summary()]]


def test_temperature_one_plays_exactly_what_evaluate_plays(run, suite):
    cells = suite_at(run, suite, 1.0, 16, "fresh", 5)
    assert [(w, s) for _, w, s in cells] == _plain(run, suite)


def test_a_lower_temperature_sharpens_the_policy_and_a_tiny_one_is_greedy(run):
    net = network(run)
    hidden = torch.randn(256, net.logits.in_features, generator=torch.Generator().manual_seed(0))
    with torch.no_grad():
        plain = net._distribution(hidden)
        with tempered(net, 0.5):
            half = net._distribution(hidden)
        with tempered(net, 1e-4):
            tiny = net._distribution(hidden).sample()
    assert bool((half.entropy() < plain.entropy()).all())
    assert torch.equal(tiny, plain.probs.argmax(dim=-1))


def test_the_network_samples_as_before_after_the_block(run, suite):
    before = _plain(run, suite)
    with tempered(network(run), 0.3):
        pass
    assert "_distribution" not in vars(network(run))
    assert _plain(run, suite) == before


def test_a_temperature_that_is_not_positive_is_refused(run):
    with pytest.raises(ValueError, match="temperature must be positive"):
        with tempered(network(run), 0.0):
            pass
