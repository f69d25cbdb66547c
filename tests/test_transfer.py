"""Transfer of a pretrained LTL module: only its weights change; misfits are refused clearly."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from ltlcore.formula import And, Atom, Eventually, Not, Until
from ltlrl.agents.model import ModelConfig, build_model
from ltlrl.agents.transfer import (
    TransferError,
    load_ltl_module,
    load_model,
    save_ltl_module,
    save_model,
)
from ltlrl.envs.spaces import FormulaSpace
from ltlrl.errors import RunFileError

LETTERS = tuple("abcdefghijkl")
a, b, c = (Atom(x) for x in "abc")
TASKS = (Until(Not(a), And(b, Eventually(c))), Eventually(a), Eventually(And(b, Eventually(c))))


def task_space() -> gym.Space:
    """The task space of a Taskable env over the twelve letters."""
    return FormulaSpace(LETTERS)


def bootcamp(props=LETTERS, **cfg):
    """A pretraining (LTLBootcamp-like) model: task only, linear heads."""
    space = gym.spaces.Dict({"task": task_space()})
    return build_model(space, gym.spaces.Discrete(len(props)), props, ModelConfig(**cfg))


def letterworld(props=LETTERS, **cfg):
    space = gym.spaces.Dict({"obs": gym.spaces.Box(0, 1, (7, 7, len(props) + 1), np.float32),
                             "task": task_space()})
    return build_model(space, gym.spaces.Discrete(4), props, ModelConfig(**cfg))


@pytest.mark.parametrize("kind", ["gnn", "gru", "lstm"])
def test_loading_changes_only_the_ltl_module(tmp_path, kind: str) -> None:
    torch.manual_seed(0)
    source = bootcamp(encoder=kind)
    torch.manual_seed(1)
    target = letterworld(encoder=kind)
    before = {k: v.clone() for k, v in target.state_dict().items()}
    path = save_ltl_module(source, tmp_path / "ltl.pt")
    load_ltl_module(target, path)
    after = target.state_dict()
    src = source.ltl_module.state_dict()
    changed = 0
    for key, value in after.items():
        if key.startswith("ltl_module."):
            assert torch.equal(value, src[key[len("ltl_module."):]])
            changed += not torch.equal(value, before[key])
        else:
            assert torch.equal(value, before[key]), f"{key} changed"
    # zero-initialised biases are equal before and after; every other tensor changes
    differs = sum(not torch.equal(v, before[f"ltl_module.{k}"]) for k, v in src.items())
    assert changed == differs >= len([k for k in src if "bias" not in k]) > 0
    assert torch.allclose(target.ltl_module(list(TASKS)), source.ltl_module(list(TASKS)))
    assert [p.name for p in tmp_path.iterdir()] == ["ltl.pt"]


def test_freeze_stops_ltl_updates_only(tmp_path) -> None:
    source, target = bootcamp(), letterworld()
    load_ltl_module(target, save_ltl_module(source, tmp_path / "ltl.pt"), freeze=True)
    assert not any(p.requires_grad for p in target.ltl_module.parameters())
    trainable = [p for p in target.parameters() if p.requires_grad]
    frozen_before = [p.clone() for p in target.ltl_module.parameters()]
    opt = torch.optim.Adam(trainable, lr=1e-2)
    obs = {"obs": np.zeros((3, 7, 7, 13), np.float32), "task": TASKS}
    ev = target.evaluate_actions(obs, np.array([0, 1, 2]))
    (-ev.log_probs.sum() + ev.values.sum()).backward()
    opt.step()
    for p, q in zip(target.ltl_module.parameters(), frozen_before):
        assert torch.equal(p, q)
    assert target.ltl_module._cache  # a frozen module reuses cached embeddings in training too


def test_mismatched_vocabulary_is_refused_with_differences(tmp_path) -> None:
    path = save_ltl_module(bootcamp(), tmp_path / "ltl.pt")
    other = tuple("abcdefghijkm")
    with pytest.raises(TransferError, match=r"propositions: saved \[.*'l'\], target \[.*'m'\]"):
        load_ltl_module(letterworld(other), path)
    with pytest.raises(
        TransferError, match="proposition encoding: saved 'onehot', target 'random'"
    ):
        load_ltl_module(letterworld(proposition_encoding="random"), path)


def test_modules_and_models_saved_before_nesting_was_recorded_load_right_nested(tmp_path):
    path = save_ltl_module(bootcamp(nesting="right"), tmp_path / "ltl.pt")
    payload = torch.load(path, weights_only=True)
    del payload["vocabulary"]["nesting"]  # as written before 2026-12-15
    torch.save(payload, path)
    with pytest.raises(
        TransferError, match="nesting: saved 'right', target 'left'.*--model nesting=right"
    ):
        load_ltl_module(letterworld(), path)
    assert load_ltl_module(letterworld(nesting="right"), path).vocab.nesting == "right"
    whole = save_model(letterworld(nesting="right"), tmp_path / "model.pt")
    payload = torch.load(whole, weights_only=True)
    del payload["config"]["nesting"]
    torch.save(payload, whole)
    space = letterworld().observation_space
    assert load_model(whole, space, gym.spaces.Discrete(4)).vocab.nesting == "right"


def test_a_module_loads_only_into_its_own_token_set(tmp_path) -> None:
    path = save_ltl_module(bootcamp(token_set="authors"), tmp_path / "ltl.pt")
    with pytest.raises(TransferError, match="token features: saved 'authors', target 'ltlcore'"):
        load_ltl_module(letterworld(), path)
    assert load_ltl_module(letterworld(token_set="authors"), path).vocab.token_set == "authors"
    old = save_ltl_module(bootcamp(), tmp_path / "old.pt")
    payload = torch.load(old, weights_only=True)
    del payload["vocabulary"]["token_set"]  # as written before the option existed
    torch.save(payload, old)
    assert load_ltl_module(letterworld(), old).vocab.token_set == "ltlcore"


def test_mismatched_sizes_are_refused_with_differences(tmp_path) -> None:
    path = save_ltl_module(bootcamp(), tmp_path / "ltl.pt")
    with pytest.raises(
        TransferError, match=r"hidden: saved 32, target 64.*steps: saved 8, target 4"
    ):
        load_ltl_module(letterworld(gnn_hidden=64, gnn_steps=4), path)
    with pytest.raises(TransferError, match="kind: saved 'gnn', target 'gru'"):
        load_ltl_module(letterworld(encoder="gru"), path)
    gru_path = save_ltl_module(bootcamp(encoder="gru"), tmp_path / "gru.pt")
    with pytest.raises(TransferError, match="hidden: saved 16, target 8"):
        load_ltl_module(letterworld(encoder="gru", rnn_hidden=8), gru_path)
    target = letterworld(gnn_hidden=64)
    before = {k: v.clone() for k, v in target.state_dict().items()}
    with pytest.raises(TransferError):
        load_ltl_module(target, path)
    assert all(torch.equal(v, before[k]) for k, v in target.state_dict().items())


def test_random_encoding_transfers_across_propositions(tmp_path) -> None:
    source = bootcamp(proposition_encoding="random")
    path = save_ltl_module(source, tmp_path / "ltl.pt")
    load_ltl_module(letterworld(tuple("mnopqrstuvwx"), proposition_encoding="random"), path)
    with pytest.raises(TransferError, match="random encoding random_dim: saved 3, target 4"):
        load_ltl_module(letterworld(proposition_encoding="random", random_dim=4), path)


def test_bad_files_and_models_are_refused(tmp_path) -> None:
    with pytest.raises(RunFileError, match="missing.pt: no such file"):
        load_ltl_module(letterworld(), tmp_path / "missing.pt")
    junk = tmp_path / "junk.pt"
    junk.write_text("not a checkpoint")
    with pytest.raises(TransferError, match="not a readable"):
        load_ltl_module(letterworld(), junk)
    whole = save_model(letterworld(), tmp_path / "model.pt")
    with pytest.raises(TransferError, match="not a ltl2action/ltl-module/v1 file"):
        load_ltl_module(letterworld(), whole)
    space = gym.spaces.Dict({"obs": gym.spaces.Box(0, 1, (7, 7, 13), np.float32)})
    no_ltl = build_model(space, gym.spaces.Discrete(4), LETTERS,
                         ModelConfig(encoder="none", recurrent=True))
    with pytest.raises(TransferError, match="no trainable formula encoder"):
        save_ltl_module(no_ltl, tmp_path / "x.pt")


COLOURS = ("blue", "green", "yellow", "magenta")
AUTHORS_COLUMNS = {"true": "always", "always": "c", "and": "d", "eventually": "l",
                   "blue": "true", "green": "a", "magenta": "and", "yellow": "b"}


def zones_like(**cfg):
    """A target over ZoneEnv's four colours (env features are a flat vector)."""
    space = gym.spaces.Dict({"obs": gym.spaces.Box(-1, 1, (8,), np.float32),
                             "task": FormulaSpace(COLOURS)})
    return build_model(space, gym.spaces.Box(-1, 1, (2,), np.float32), COLOURS,
                       ModelConfig(**cfg))


def _x0(model, token: str) -> torch.Tensor:
    module = model.ltl_module
    with torch.no_grad():
        return module.node_inputs(torch.tensor([module.vocab.index[token]]))[0]


def test_a_column_map_moves_a_module_to_other_propositions(tmp_path) -> None:
    torch.manual_seed(0)
    source = bootcamp()
    path = save_ltl_module(source, tmp_path / "ltl.pt")
    with pytest.raises(TransferError, match="propositions: saved"):
        load_ltl_module(zones_like(), path)  # by token, the colours have no columns
    target = zones_like()
    load_ltl_module(target, path, columns=AUTHORS_COLUMNS)
    for token in target.ltl_module.vocab.tokens:
        read = AUTHORS_COLUMNS.get(token, token)
        assert torch.equal(_x0(target, token), _x0(source, read)), token
    src = source.ltl_module.state_dict()
    for key, value in target.ltl_module.state_dict().items():
        if key != "input_layer.weight":
            assert torch.equal(value, src[key]), key


def test_a_column_map_names_what_it_cannot_place(tmp_path) -> None:
    path = save_ltl_module(bootcamp(), tmp_path / "ltl.pt")
    partial = {k: v for k, v in AUTHORS_COLUMNS.items() if k != "magenta"}
    with pytest.raises(TransferError, match=r"no column for \['magenta'\]"):
        load_ltl_module(zones_like(), path, columns=partial)
    with pytest.raises(TransferError, match=r"\['red'\] are not tokens of the target"):
        load_ltl_module(zones_like(), path, columns={**AUTHORS_COLUMNS, "red": "a"})
    with pytest.raises(TransferError, match="input layer"):
        load_ltl_module(zones_like(gnn_input="pad"), path, columns=AUTHORS_COLUMNS)
    with pytest.raises(TransferError, match="one-hot"):
        load_ltl_module(zones_like(proposition_encoding="random"), path, columns=AUTHORS_COLUMNS)


def _authors_sorted_tokens(props: list[str]) -> list[str]:
    """The authors' ASTBuilder categories: 7 operators and 15 terminals (True, False, the
    propositions, dummies), sorted as scikit-learn's OneHotEncoder sorts them."""
    terminals = ["True", "False", *props]
    terminals += [f"dummy_{i}" for i in range(15 - len(terminals))]
    return sorted(["next", "until", "and", "or", "eventually", "always", "not", *terminals])


def test_the_ablation_file_maps_each_colour_token_to_the_authors_sorted_column() -> None:
    from pathlib import Path

    from ltlrl.experiments.files import expand, load_experiment
    root = Path(__file__).resolve().parents[1]
    experiment = load_experiment(root / "experiments" / "zones-ablations.toml", scale="local")
    trial = next(t for t in expand(experiment)
                 if t.name == "zones-avoidance-gnn-pre-authors-columns-s1")
    columns = trial.train["pretrained_columns"]
    ours = {"True": "true", "False": "false", "J": "blue", "R": "green", "W": "magenta",
            "Y": "yellow"}
    for zone_token, letter_token in zip(_authors_sorted_tokens(list("JRWY")),
                                        _authors_sorted_tokens(list(LETTERS))):
        if zone_token.startswith("dummy"):
            continue
        target = ours.get(zone_token, zone_token)
        expected = {"True": "true", "False": "false"}.get(letter_token, letter_token)
        assert columns.get(target, target) == expected, zone_token
