"""``ltlrl evaluate --formulas FILE``: per formula and pooled, finite and infinite metrics."""

from __future__ import annotations

import json

import pytest

from ltlrl.cli import main
from ltlrl.evaluation import evaluate_formulas
from ltlrl.training.config import make_config
from ltlrl.training.trainer import train

SUITE = "# one of each kind\nF (a & F b)\nG F a & G !b\n"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A LetterWorld GNN trained for two updates on recurrence tasks, automaton-tracked."""
    out = tmp_path_factory.mktemp("runs") / "rec"
    config = make_config("letterworld", "recurrence", "gnn", frames=4096, out=str(out),
                         env_kwargs={"automaton": True, "map_mode": "fresh"},
                         progress_bar=False, tensorboard=False,
                         ppo_overrides={"steps_per_update": 2048})
    return train(config)


def test_finite_formulas_get_success_and_infinite_ones_accepting_visits(run, tmp_path):
    path = tmp_path / "suite.ltl"
    path.write_text(SUITE)
    (finite_line, finite), (infinite_line, infinite) = evaluate_formulas(run, path, episodes=4,
                                                                         maps="fresh")
    assert (finite_line.line, infinite_line.line) == (2, 3)
    assert not finite.visits and "accepting_visits" not in finite.summary()
    assert len(infinite.visits) == 4 and not any(infinite.satisfied)
    summary = infinite.summary()
    assert summary["accepting_visits"] == sum(infinite.visits) / 4
    assert summary["never_violated"] == 1 - summary["violation_rate"]
    # +1 per accepting visit, -1 for a violation: the episode's reward says the same
    assert infinite.rewards == [v - f for v, f in zip(infinite.visits, infinite.falsified)]


def test_the_cli_prints_per_formula_rows_and_pooled_means_as_json(run, tmp_path, capsys):
    path = tmp_path / "suite.ltl"
    path.write_text(SUITE)
    assert main(["evaluate", str(run.path), "--formulas", str(path), "--episodes", "3",
                 "--maps", "fresh", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    kinds = [(row["line"], row["kind"]) for row in out["per_formula"]]
    assert kinds == [(2, "finite"), (3, "infinite")]
    assert set(out["pooled"]) == {"finite", "infinite"}
    assert set(out["pooled"]["infinite"]) == {"accepting_visits", "never_violated"}
    assert main(["evaluate", str(run.path), "--formulas", str(path), "--episodes", "2",
                 "--maps", "fresh"]) == 0
    text = capsys.readouterr().out
    assert "mean over finite formulas" in text and "G F a & G !b" in text


def test_a_bad_formula_file_is_a_clear_error_naming_file_and_line(run, tmp_path, capsys):
    path = tmp_path / "bad.ltl"
    path.write_text("F a\nG F (a &\n")
    assert main(["evaluate", str(run.path), "--formulas", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:2: not a formula" in err and "Traceback" not in err


def test_random_plays_a_uniform_policy_in_the_run_s_env(run, tmp_path, capsys):
    path = tmp_path / "suite.ltl"
    path.write_text(SUITE)
    assert main(["evaluate", str(run.path), "--formulas", str(path), "--episodes", "3",
                 "--maps", "fresh", "--json", "--random"]) == 0
    out = json.loads(capsys.readouterr().out)
    from ltlrl.evaluation import random_run
    expected = evaluate_formulas(random_run(run), path, episodes=3, maps="fresh")
    for row, (_, stats) in zip(out["per_formula"], expected):
        assert row["per_run"][str(run.path)]["total_reward"] == stats.summary()["total_reward"]


def test_random_needs_only_the_run_s_config(run, tmp_path, capsys):
    import shutil
    committed = tmp_path / "committed"
    committed.mkdir()
    shutil.copy(run.path / "config.json", committed / "config.json")   # no weights
    args = ["evaluate", None, "--formula", "F a", "--episodes", "3", "--maps", "fresh",
            "--json", "--random"]
    outputs = []
    for where in (run.path, committed):
        args[1] = str(where)
        assert main(args) == 0
        outputs.append(json.loads(capsys.readouterr().out))
    per_run = [next(iter(o["per_run"].values())) for o in outputs]
    assert per_run[0] == per_run[1]
    args.remove("--random")
    args[1] = str(committed)
    assert main(args) == 2 and "neither model.pt nor checkpoint.pt" in capsys.readouterr().err


def test_a_run_without_epsilon_actions_is_scored_with_eager_jumps(tmp_path, monkeypatch):
    from ltlrl.evaluation import evaluate, random_run
    from ltlrl.training import factories
    config = make_config("letterworld", "avoidance", "gnn", frames=1024, out=str(tmp_path / "r"),
                         progress_bar=False, tensorboard=False, num_envs=4,
                         ppo_overrides={"steps_per_update": 1024})
    finite = train(config)                        # trained on co-safe tasks: no ε-actions
    seen = []
    real = factories.make_envs
    monkeypatch.setattr(factories, "make_envs",
                        lambda c, s: seen.append(c.env_kwargs.get("automaton")) or real(c, s))
    task = "G (a -> F b) & G F a"                 # its accepting part lies behind a jump
    stats = evaluate(random_run(finite), formula=task, episodes=8, maps="fresh")
    assert seen[-1] == {"eager_epsilon": True} and sum(stats.visits) > 0
