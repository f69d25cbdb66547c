"""The trained artefacts that ship in the package: pretrained LTL modules and one policy."""

from __future__ import annotations

import hashlib
import io
import json

import pytest
import torch

from ltlcore import parse
from ltlrl import artefacts, shipped
from ltlrl.agents.encoders import RGCNEncoder, SequenceEncoder
from ltlrl.agents.transfer import read_ltl_module, save_ltl_module
from ltlrl.cli import main
from ltlrl.errors import UserError
from ltlrl.training.checkpoint import load_run
from ltlrl.training.config import make_config
from ltlrl.training.factories import make_envs, make_model

FORMULAS = [parse(f) for f in ("!a U (b & F c)", "F a", "(!c U d) & (!e U f)", "G !a & F b")]
POLICY = "shipped:letterworld-avoidance-gnn"


def test_the_avoidance_gnn_module_ships_with_a_card_that_remakes_it() -> None:
    path = shipped.resolve("shipped:gnn-avoidance")
    info = shipped.card("gnn-avoidance")
    assert info["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert info["remake"].startswith("ltlrl pretrain --tasks avoidance --method gnn")
    assert info["config"]["env"] == "bootcamp"
    assert info["final_discounted_return"] >= 0.7  # converged: Figure 7 has the GNN at 0.78


@pytest.mark.parametrize("name", sorted(shipped.shipped_modules()))
def test_load_pretrained_gives_an_encoder_that_embeds_formulas(name: str) -> None:
    encoder, family = name.split("-", 1)
    module = shipped.load_pretrained(encoder, family)
    assert isinstance(module, RGCNEncoder if encoder == "gnn" else SequenceEncoder)
    assert not module.training
    with torch.no_grad():
        out = module(FORMULAS)
    assert out.shape == (len(FORMULAS), 32) and torch.isfinite(out).all()
    assert not torch.allclose(out[0], out[1])
    assert module.vocab.nesting == "left"


def test_read_ltl_module_round_trips_a_saved_module(tmp_path) -> None:
    module = shipped.load_pretrained("gnn", "avoidance")
    again = read_ltl_module(save_ltl_module(module, tmp_path / "m.pt"))
    with torch.no_grad():
        assert torch.equal(module(FORMULAS), again(FORMULAS))


@pytest.mark.parametrize("name", sorted(shipped.shipped_modules()))
def test_pre_methods_without_a_path_start_from_the_shipped_module(name: str) -> None:
    encoder, family = name.split("-", 1)
    config = make_config("letterworld", family, f"{encoder}-pre", frames=2048)
    assert config.pretrained == f"shipped:{name}"
    envs = make_envs(config, config.seed)
    try:
        model = make_model(config, envs)
    finally:
        envs.close()
    expected = shipped.load_pretrained(encoder, family).state_dict()
    loaded = model.ltl_module.state_dict()
    assert expected.keys() == loaded.keys()
    assert all(torch.equal(expected[k], loaded[k]) for k in expected)


def test_gnn_pre_on_a_world_no_module_fits_asks_for_a_path() -> None:
    with pytest.raises(UserError, match="needs --pretrained PATH.*shipped: gnn-avoidance"):
        make_config("doors", "avoidance", "gnn-pre")


def test_unknown_shipped_names_list_what_ships() -> None:
    with pytest.raises(UserError, match="no shipped artefact 'gnn-mars'.*gnn-avoidance"):
        shipped.resolve("shipped:gnn-mars")
    assert shipped.resolve("runs/x") == shipped.Path("runs/x")


def test_the_shipped_policy_solves_training_map_tasks_better_than_chance() -> None:
    from ltlrl.evaluation import evaluate, random_run

    run = load_run(POLICY)
    assert run.config.env == "letterworld" and run.frames >= 2_000_000
    trained = evaluate(run, "iid", episodes=32).summary()
    chance = evaluate(random_run(run), "iid", episodes=32).summary()
    assert trained["success_rate"] >= 0.6
    assert trained["success_rate"] > chance["success_rate"] + 0.3


def test_evaluate_accepts_a_shipped_policy(capsys) -> None:
    assert main(["evaluate", POLICY, "--episodes", "4", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["tasks"] == "iid" and result["maps"] == "train"
    assert result["runs"] == 1 and result["episodes"] == 4


def test_play_agent_shows_the_shipped_policy_playing() -> None:
    from ltlrl.commands.play import watch

    out = io.StringIO()
    watch(load_run(POLICY), out, seed=5, task="F a", episodes=2)
    text = out.getvalue()
    assert text.count("=== episode") == 2
    assert "task F a" in text
    assert text.count("*** ") == 2


def test_the_shipped_sequence_agent_plans_on_finite_and_infinite_formulas(tmp_path,
                                                                        capsys) -> None:
    suite = tmp_path / "suite.ltl"
    suite.write_text("!c U (a & F b)\nG F a & G !b\nF G !a\n")
    assert main(["evaluate", "shipped:letterworld-seq-1m", "--formulas", str(suite),
                 "--maps", "fresh", "--episodes", "2", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert [f["kind"] for f in result["per_formula"]] == ["finite", "infinite", "infinite"]
    from ltlrl.commands.play import watch

    run = load_run("shipped:letterworld-seq-1m")
    assert run.config.method == "seq" and hasattr(run.model, "planner")
    out = io.StringIO()
    watch(run, out, seed=5, task="G F a & G !b", episodes=1)
    assert "accepting visit" in out.getvalue() and run.model.planner.replans >= 1


@pytest.mark.parametrize("name", ["zones-seq-5m", "zones-seq-adaptive-5m"])
def test_the_shipped_zoneenv_sequence_agent_reaches_a_zone_and_jumps_on_a_box_world(
        name: str, capsys) -> None:
    run = load_run(f"shipped:{name}")
    assert run.config.env == "zones" and run.config.method == "seq"
    from ltlrl.commands.play import watch

    out = io.StringIO()
    watch(run, out, seed=3, task="F blue", episodes=1)
    assert "*** task satisfied" in out.getvalue()   # the seed's layout: it reaches blue
    assert main(["evaluate", f"shipped:{name}", "--formula", "F G !blue",
                 "--episodes", "1", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    # it takes the ε-jump into the G !blue part and stays out of blue: a visit every step
    assert result["accepting_visits"] > 500 and result["never_violated"] == 1.0


def test_play_agent_refuses_another_world(capsys) -> None:
    assert main(["play", "bootcamp", "--agent", POLICY, "--delay", "0"]) == 2
    assert "trained on 'letterworld'" in capsys.readouterr().err


def test_ship_module_writes_the_module_and_its_card(tmp_path, monkeypatch) -> None:
    run = tmp_path / "bootcamp-run"
    run.mkdir()
    save_ltl_module(shipped.load_pretrained("gnn", "avoidance"), run / "ltl_module.pt")
    config = dict(shipped.card("gnn-avoidance")["config"], tasks="partially-ordered")
    (run / "config.json").write_text(json.dumps(config))
    (run / "log.csv").write_text("update,frames,discounted_return_mean\n1,8192,0.5\n2,16384,0.7\n")
    monkeypatch.setattr(artefacts, "MODULES", tmp_path / "pretrained")
    dest = shipped.ship_module(run)
    assert dest.name == "gnn-partially-ordered.pt"
    info = json.loads((tmp_path / "pretrained" / "gnn-partially-ordered.json").read_text())
    assert info["final_discounted_return"] == 0.6 and info["frames"] == 16384
    assert "--tasks partially-ordered --method gnn" in info["remake"]
    assert shipped.default_module("letterworld", "partially-ordered", "gnn") == \
        "shipped:gnn-partially-ordered"
