"""Evaluation (Table 1 metrics, confidence intervals), plotting, videos and their commands."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from ltlrl.cli import main
from ltlrl.evaluation import (
    EpisodeStats,
    _quotas,
    aggregate,
    evaluate,
    format_table,
    mean_ci,
    random_run,
    t_quantile_90,
    task_sampler,
)
from ltlrl.experiments.plotting import plot_runs, pooled_curves, smooth
from ltlrl.training import load_run, make_config, train


def _tiny_run(tmp_path, name="run", seed=1, env="letterworld"):
    cfg = make_config(env, "avoidance", "gnn", frames=128, num_envs=4, seed=seed,
                      out=str(tmp_path / name), progress_bar=False, tensorboard=False,
                      ppo_overrides={"steps_per_update": 64, "epochs": 1, "minibatch_size": 32})
    train(cfg)
    return load_run(tmp_path / name)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("runs")
    return [_tiny_run(base, f"s{seed}", seed) for seed in (1, 2)]


def test_quotas_split_episodes_evenly():
    assert _quotas(10, 4).tolist() == [3, 3, 2, 2]
    assert _quotas(3, 3).sum() == 3


def test_mean_ci_matches_student_t():
    values = [1.0, 2.0, 3.0, 4.0]
    mean, half = mean_ci(values)
    assert mean == 2.5
    assert half == pytest.approx(2.353 * np.std(values, ddof=1) / 2)
    assert math.isnan(mean_ci([1.0])[1])
    assert t_quantile_90(1000) == 1.645


def test_summary_and_aggregate():
    a = EpisodeStats("a", "iid", [1, -1], [0.5, -0.9], [3, 5], [True, False], [False, True])
    b = EpisodeStats("b", "iid", [1, 1], [0.7, 0.3], [2, 4], [True, True], [False, False])
    assert a.summary()["mean_steps_to_success"] == 3
    assert a.summary()["violation_rate"] == 0.5
    table = aggregate([a, b])
    assert table["total_reward"]["mean"] == pytest.approx(0.5)
    assert table["success_rate"]["mean"] == pytest.approx(0.75)
    assert table["runs"]["mean"] == 2
    text = format_table({"method": table})
    assert "total reward" in text and "0.500 ±" in text


def test_task_splits_map_to_the_papers_presets():
    props = tuple("abcdefghijkl")
    avoid = make_config("letterworld", "avoidance", "gnn")
    assert task_sampler(avoid, "iid", props).max_depth == 3
    assert task_sampler(avoid, "depth", props).max_depth == 6
    po = make_config("letterworld", "partially-ordered", "gnn")
    assert task_sampler(po, "conjuncts", props).max_conjuncts == 12
    zones = make_config("zones", "avoidance", "gnn")
    assert task_sampler(zones, "iid", ("blue", "green", "yellow", "magenta")).max_conjuncts == 1
    assert task_sampler(make_config("doors", "avoidance", "gnn"), "iid", props) is None
    with pytest.raises(ValueError, match="unknown evaluation split 'sideways'"):
        task_sampler(avoid, "sideways", props)


def test_evaluate_plays_exactly_the_requested_episodes_reproducibly(runs):
    first = evaluate(runs[0], "iid", episodes=10, num_envs=4)
    again = evaluate(runs[0], "iid", episodes=10, num_envs=4)
    assert len(first.rewards) == 10
    assert first.rewards == again.rewards and first.discounted == again.discounted
    for r, sat, fal in zip(first.rewards, first.satisfied, first.falsified):
        assert r == (1 if sat else -1 if fal else 0)


def test_evaluate_one_formula_and_random_policy(runs):
    stats = evaluate(runs[0], formula="F a", episodes=6)
    assert stats.split == "F a"
    assert not any(stats.falsified)  # F a can never be violated
    rnd = evaluate(random_run(runs[0]), "iid", episodes=6)
    assert len(rnd.rewards) == 6


def test_evaluate_command_text_and_json(runs, capsys):
    paths = [str(r.path) for r in runs]
    assert main(["evaluate", *paths, "--episodes", "4", "--tasks", "depth"]) == 0
    out = capsys.readouterr().out
    assert "tasks: depth" in out and "gnn (letterworld, avoidance): 2 runs" in out
    assert main(["evaluate", *paths, "--episodes", "4", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("total_reward", "discounted_return", "success_rate", "violation_rate",
                "mean_steps_to_success"):
        assert key in data
    assert set(data["per_run"]) == set(paths)


def test_evaluate_bad_input(tmp_path, capsys):
    assert main(["evaluate", str(tmp_path)]) == 2
    assert "not a run directory" in capsys.readouterr().err


def test_video_is_written(runs, tmp_path, capsys):
    out = tmp_path / "episodes.gif"
    assert main(["evaluate", str(runs[0].path), "--episodes", "2", "--formula", "F a",
                 "--video", str(out)]) == 0
    with Image.open(out) as gif:
        assert gif.n_frames > 1


def test_doors_and_zones_train_and_evaluate_on_their_own_tasks(tmp_path):
    for env in ("doors", "zones"):
        cfg = make_config(env, "avoidance", "gnn", frames=64, num_envs=2, out=str(tmp_path / env),
                          progress_bar=False, tensorboard=False,
                          ppo_overrides={"steps_per_update": 64, "minibatch_size": 32,
                                         "epochs": 1})
        run = train(cfg)
        stats = evaluate(run, "iid", episodes=2, num_envs=2)
        assert len(stats.rewards) == 2


def test_smoothing_and_pooling(runs):
    assert smooth(np.array([0.0, 2.0, 4.0]), 2).tolist() == [0.0, 1.0, 3.0]
    pooled = pooled_curves([r.path for r in runs], "discounted_return_mean", smoothing=1)
    (grid, mean, half, n), = pooled.values()
    assert (n == 2).all() and grid.shape == mean.shape == half.shape == n.shape


def _log(folder: Path, frames: list[int], values: list[float]) -> Path:
    folder.mkdir(parents=True)
    rows = "".join(f"{f},{v}\n" for f, v in zip(frames, values))
    (folder / "log.csv").write_text("frames,discounted_return_mean\n" + rows)
    return folder


def test_pooling_runs_to_the_longest_seed_with_the_seeds_that_got_there(tmp_path):
    short = _log(tmp_path / "a", [0, 100], [0.0, 1.0])
    long = _log(tmp_path / "b", [0, 100, 200], [1.0, 2.0, 5.0])
    other = _log(tmp_path / "c", [0, 200], [3.0, 3.0])
    pooled = pooled_curves([short, long, other], "discounted_return_mean", smoothing=1,
                           points=3, labels=["x", "x", "y"])
    grid, mean, half, n = pooled["x"]
    assert grid.tolist() == [0, 100, 200] and n.tolist() == [2, 2, 1]
    assert mean.tolist() == [0.5, 1.5, 5.0]          # past 100 only the longer seed
    assert half[0] == pytest.approx(6.314 * np.std([0.0, 1.0], ddof=1) / np.sqrt(2), rel=1e-3)
    assert half[2] == 0.0
    assert pooled["y"][3].tolist() == [1, 1, 1]
    out = plot_runs([short, long], tmp_path / "curves.png", labels=["x", "x"], smoothing=1)
    assert out.is_file()


def test_plot_command(runs, tmp_path, capsys):
    out = tmp_path / "curves.png"
    assert main(["plot", *[str(r.path) for r in runs], "--out", str(out)]) == 0
    with Image.open(out) as img:
        assert img.size[0] > 100
    assert main(["plot", str(tmp_path / "missing"), "--out", str(out)]) == 2
    assert "no such run directory" in capsys.readouterr().err


def test_plot_rejects_unknown_metric(runs, tmp_path):
    with pytest.raises(ValueError, match="unknown metric"):
        plot_runs([runs[0].path], tmp_path / "x.png", metric="loss")


def test_evaluation_plays_on_the_training_map_and_fresh_maps_avoid_it(runs):
    from ltlrl.training.factories import make_envs
    run = runs[0]
    train_envs = make_envs(run.config, run.config.seed)
    train_envs.reset()
    train_map = train_envs.maps()[0]
    seen: dict[str, list[np.ndarray]] = {"train": [], "fresh": []}
    for maps in seen:
        def record(envs, infos, maps=maps):
            seen[maps].extend(envs.maps())
        evaluate(run, episodes=8, num_envs=4, seed=99, maps=maps, recorder=record)
    assert seen["train"] and all(np.array_equal(m, train_map) for m in seen["train"])
    assert seen["fresh"] and not any(np.array_equal(m, train_map) for m in seen["fresh"])
    assert len({m.tobytes() for m in seen["fresh"]}) > 1
    with pytest.raises(ValueError, match="unknown map split 'moon'"):
        evaluate(run, episodes=2, maps="moon")


def test_evaluation_draws_independent_tasks_for_a_shared_stream_run(runs):
    assert runs[0].config.task_streams == "shared"
    tasks: list = []
    evaluate(
        runs[0], episodes=8, num_envs=4, recorder=lambda envs, infos: tasks.append(infos["task"])
    )
    assert len(set(tasks[0])) > 1


def test_the_training_map_comes_from_the_checkpoint_not_from_todays_generator(runs):
    import dataclasses

    from ltlrl.evaluation import training_maps
    from ltlrl.training.factories import make_envs
    run = runs[0]
    envs = make_envs(run.config, run.config.seed)
    envs.reset()
    trained_on = envs.maps()[0]
    # a run whose seed would now draw another map (as after a change of the map generator)
    moved = dataclasses.replace(
        run, config=dataclasses.replace(run.config, seed=run.config.seed + 1)
    )
    assert np.array_equal(training_maps(moved)[0], trained_on)
    elsewhere = dataclasses.replace(moved, path=run.path.parent / "no-such-run")
    assert not np.array_equal(training_maps(elsewhere)[0], trained_on)  # no checkpoint: redrawn
