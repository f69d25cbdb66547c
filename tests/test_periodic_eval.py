"""Evaluation during training: eval.csv rows, TensorBoard scalars, best_model.pt, and resume."""

import dataclasses

import pytest

from ltlrl.cli import main
from ltlrl.errors import UserError
from ltlrl.training import make_config, train
from ltlrl.training.periodic_eval import read_eval_log
from ltlrl.training.runfiles import read_model_file

TINY = dict(ppo_overrides={"steps_per_update": 64}, num_envs=4, progress_bar=False,
            tensorboard=False)


def _config(out, **kwargs):
    settings = {"eval_every": 1, "eval_episodes": 4, "checkpoint_every": 2, **TINY, **kwargs}
    return make_config("bootcamp", frames=4 * 64, out=str(out), **settings)


def _best_update(rows) -> int:
    best = max(r["discounted_return"] for r in rows)
    return int(next(r["update"] for r in rows if r["discounted_return"] == best))


def test_every_evaluation_is_a_row_and_the_best_policy_is_kept(tmp_path) -> None:
    run = train(_config(tmp_path / "run"))
    rows = read_eval_log(run.path)
    assert [int(r["update"]) for r in rows] == [1, 2, 3, 4]
    assert [int(r["frames"]) for r in rows] == [64, 128, 192, 256]
    assert all(r["episodes"] == 4 and 0 <= r["success_rate"] <= 1 for r in rows)
    best, _ = read_model_file(run.path / "best_model.pt")
    assert best["updates"] == _best_update(rows)
    assert (run.path / "model.pt").is_file()


def test_a_resumed_run_ends_with_the_rows_and_best_of_an_uninterrupted_one(tmp_path) -> None:
    whole = train(_config(tmp_path / "whole"))
    config = _config(tmp_path / "cut")
    train(config, max_updates=3)  # killed after update 3; its last checkpoint is update 2
    assert len(read_eval_log(config.out)) == 3
    resumed = train(config, resume=True)
    assert read_eval_log(resumed.path) == read_eval_log(whole.path)
    assert read_model_file(resumed.path / "best_model.pt")[0]["updates"] == \
        read_model_file(whole.path / "best_model.pt")[0]["updates"]


def test_without_eval_every_there_is_no_evaluation(tmp_path) -> None:
    run = train(dataclasses.replace(_config(tmp_path / "run"), eval_every=0))
    assert not (run.path / "eval.csv").exists() and not (run.path / "best_model.pt").exists()


@pytest.mark.parametrize("kwargs,says", [
    ({"eval_tasks": "no-such-split"}, "unknown evaluation split 'no-such-split'"),
    ({"eval_maps": "fresh"}, "eval_maps 'fresh' is for LetterWorld"),
    ({"eval_every": -1}, "eval_every must be 0"),
])
def test_bad_evaluation_settings_fail_before_training(tmp_path, kwargs, says) -> None:
    with pytest.raises(UserError, match=says):
        train(_config(tmp_path / "run", **kwargs))
    assert not (tmp_path / "run" / "log.csv").exists()


def test_the_cli_options_write_rows_and_tensorboard_scalars(tmp_path) -> None:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    out = tmp_path / "run"
    assert main(["train", "--env", "bootcamp", "--frames", "128", "--num-envs", "4", "--ppo",
                 "steps_per_update=64", "--out", str(out), "--no-progress", "--eval-every", "2",
                 "--eval-tasks", "avoidance-depth", "--eval-episodes", "3"]) == 0
    assert [int(r["update"]) for r in read_eval_log(out)] == [2]
    events = EventAccumulator(str(out / "tb"))
    events.Reload()
    assert {"eval/success_rate", "eval/discounted_return"} <= set(events.Tags()["scalars"])
