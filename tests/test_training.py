"""Presets, config, run directory layout, load_run, recurrent state handling, pretrain → train."""

import argparse
import json

import numpy as np
import pytest
import torch

from ltlrl.cli import main as cli_main
from ltlrl.commands.train import add_common_arguments
from ltlrl.training import METHODS, TrainConfig, load_run, make_config, preset, train
from ltlrl.training import factories as F
from ltlrl.training import rollout as R
from ltlrl.training import trainer as T
from ltlrl.training.logging import COLUMNS, read_log


def tiny(tmp_path, method="gnn", env="letterworld", tasks="avoidance", frames=128, **kw):
    ppo = {"steps_per_update": 64, "epochs": 1, "minibatch_size": 32}
    ppo.update(kw.pop("ppo", {}))
    return make_config(env, tasks, method, ppo_overrides=ppo, frames=frames, num_envs=4,
                       out=str(tmp_path / f"{env}-{method}"), progress_bar=False,
                       tensorboard=kw.pop("tensorboard", False), **kw)


# --------------------------------------------------------------------------- presets

def test_letterworld_presets_match_table_3():
    expect = {
        "gnn-pre": (4, 256, 3e-4),
        "gru-pre": (8, 256, 3e-4),
        "gnn": (4, 256, 3e-4),
        "gru": (8, 256, 3e-4),
        "lstm": (8, 256, 3e-4),
        "myopic": (8, 256, 1e-3),  # the authors' Myopic command
        "gru-noprog": (4, 1024, 3e-4),
        "no-ltl": (4, 1024, 3e-4),
        "seq": (8, 256, 3e-4),  # not in Table 3: DeepLTL's LetterWorld settings
    }
    assert set(expect) == set(METHODS)
    for tasks in ("avoidance", "partially-ordered"):
        for method, (epochs, mb, lr) in expect.items():
            p, _ = preset("letterworld", tasks, method)
            assert (p.epochs, p.minibatch_size, p.lr) == (epochs, mb, lr)
            assert (p.steps_per_update, p.discount, p.gae_lambda, p.entropy_coef, p.value_coef,
                    p.max_grad_norm, p.clip) == (2048, 0.94, 0.95, 0.01, 0.5, 0.5, 0.2)
            assert p.recurrence == (4 if method in ("gru-noprog", "no-ltl") else 1)


def test_zone_and_bootcamp_presets_match_tables_4_and_5():
    z, _ = preset("zones", "avoidance", "myopic")
    assert (z.steps_per_update, z.epochs, z.minibatch_size, z.discount, z.entropy_coef) == \
        (65536, 10, 1024, 0.998, 0.003)
    assert preset("zones", "avoidance", "gnn")[0].minibatch_size == 2048
    a, _ = preset("bootcamp", "avoidance", "gru")
    assert (a.steps_per_update, a.epochs, a.minibatch_size, a.discount, a.lr, a.gae_lambda,
            a.clip) == (8192, 2, 1024, 0.9, 1e-3, 0.5, 0.1)
    b, src = preset("bootcamp", "partially-ordered", "gru")
    assert (b.epochs, b.lr, b.gae_lambda, b.clip) == (4, 3e-3, 0.95, 0.2)
    assert "(b) Partially-Ordered" in src
    g, _ = preset("bootcamp", "partially-ordered", "gnn")
    assert (g.epochs, g.lr, g.gae_lambda, g.clip) == (2, 1e-3, 0.5, 0.1)


def test_task_streams_are_shared_by_default_and_old_configs_read_as_independent(tmp_path):
    from ltlrl.training.factories import make_envs
    shared = tiny(tmp_path)
    assert shared.task_streams == "shared"
    assert len(set(make_envs(shared, 5).reset()[0]["task"])) == 1
    independent = tiny(tmp_path, task_streams="independent")
    assert len(set(make_envs(independent, 5).reset()[0]["task"])) > 1
    old = shared.to_dict()
    del old["task_streams"]  # written before the option existed: the runs had one stream per env
    assert TrainConfig.from_dict(old).task_streams == "independent"
    with pytest.raises(ValueError, match="unknown task_streams 'mixed'"):
        tiny(tmp_path, task_streams="mixed")


def test_old_configs_read_with_right_nesting_and_model_overrides_come_from_the_cli(capsys):
    cfg = make_config("letterworld", "avoidance", "gnn")
    assert cfg.config_version == 6 and cfg.model == {}  # the ModelConfig defaults of today
    zones = {**make_config("zones", "avoidance", "gnn").to_dict(), "config_version": 4}
    assert TrainConfig.from_dict(zones).model == {"gaussian_head": "independent"}
    assert TrainConfig.from_dict(zones).env_kwargs == {"robot": "simple"}  # before calibration
    zones_v5 = {**zones, "config_version": 5, "env_kwargs": {"lidar_bins": 8}}
    assert TrainConfig.from_dict(zones_v5).env_kwargs == {"robot": "simple", "lidar_bins": 8}
    assert TrainConfig.from_dict({**zones, "config_version": 6}).env_kwargs == {}
    assert TrainConfig.from_dict({**cfg.to_dict(), "config_version": 5}).env_kwargs == {}
    assert TrainConfig.from_dict({**cfg.to_dict(), "config_version": 4}).model == {}
    noprog = {**make_config("letterworld", "avoidance", "gru-noprog").to_dict(),
              "config_version": 3}  # before the memory was as wide as the env features
    assert TrainConfig.from_dict(noprog).model == {"memory_size": 128}
    assert TrainConfig.from_dict({**cfg.to_dict(), "config_version": 3}).model == {}
    old = cfg.to_dict()
    old["config_version"] = 2  # before RNN minibatches were padded to the rollout's length
    assert TrainConfig.from_dict(old).model == {}             # ... which a GNN never was
    gru = {**make_config("letterworld", "avoidance", "gru").to_dict(), "config_version": 2}
    assert TrainConfig.from_dict(gru).model == {"rnn_padding": "minibatch"}
    del old["config_version"], gru["config_version"]  # from before n-ary nesting was recorded
    assert TrainConfig.from_dict(old).model == {"nesting": "right"}
    assert TrainConfig.from_dict(gru).model == {"nesting": "right", "rnn_padding": "minibatch"}
    from ltlrl.commands.train import config_from_args
    parser = argparse.ArgumentParser()
    add_common_arguments(parser, 1000)
    args = parser.parse_args(["--model", "nesting=right", "--model", "gnn_steps=4"])
    assert config_from_args(args, "letterworld").model == {"nesting": "right", "gnn_steps": 4}
    assert cli_main(["train", "--model", "nesting=middle"]) == 2
    assert "nesting must be one of ('left', 'right')" in capsys.readouterr().err
    assert cli_main(["train", "--model", "wings=2"]) == 2
    assert "unknown ModelConfig fields ['wings']" in capsys.readouterr().err
    assert cli_main(["train", "--model", "encoder=gru"]) == 2
    assert "follow the method" in capsys.readouterr().err


def test_default_cli_config_is_the_paper_preset():
    cfg = make_config("letterworld", "avoidance", "gnn")
    assert cfg.num_envs * cfg.steps_per_env == 2048 and cfg.num_envs == 16
    assert not cfg.ppo.truncation_bootstrap and cfg.frames == 20_000_000  # time-outs terminal
    assert TrainConfig.from_dict(json.loads(cfg.to_json())) == cfg


@pytest.mark.parametrize("kind,value", [("env", "mars"), ("method", "gnn2")])
def test_unknown_names_list_valid_ones(kind, value):
    args = {"env": "letterworld", "tasks": "avoidance", "method": "gnn", kind: value}
    with pytest.raises(ValueError, match="valid: .*letterworld|valid: .*gru-noprog"):
        make_config(**args)


def test_bad_configs_are_refused(tmp_path):
    with pytest.raises(ValueError, match="needs --pretrained"):  # no shipped module fits
        make_config("zones", "avoidance", "gnn-pre")
    with pytest.raises(ValueError, match="multiple of num_envs"):
        make_config(ppo_overrides={"steps_per_update": 100})
    with pytest.raises(ValueError, match="unknown PPO field"):
        make_config(ppo_overrides={"gamma": 0.9})


def test_cli_bad_input_exits_2(capsys):
    assert cli_main(["train", "--method", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "gru-noprog" in err[0]
    assert cli_main(["train", "--ppo", "lr=fast"]) == 2


# --------------------------------------------------------------------------- runs

def test_run_directory_layout_and_load_run_gives_identical_actions(tmp_path):
    cfg = tiny(tmp_path, tensorboard=True)
    run = train(cfg)
    out = tmp_path / "letterworld-gnn"
    for name in ("config.json", "log.csv", "checkpoint.pt", "model.pt"):
        assert (out / name).is_file(), name
    assert any((out / "tb").iterdir())
    rows = read_log(out)
    assert [r["update"] for r in rows] == [1, 2] and rows[-1]["frames"] == 128
    with open(out / "log.csv") as fh:
        assert fh.readline().strip().split(",")[:len(COLUMNS)] == list(COLUMNS)
    loaded = load_run(out)
    assert loaded.config == cfg and loaded.frames == 128
    envs = F.make_envs(cfg, 123)
    obs, _ = envs.reset(seed=123)
    run.model.eval()
    a = run.model.act(obs, None, None, deterministic=True)
    b = loaded.model.act(obs, None, None, deterministic=True)
    np.testing.assert_array_equal(a.actions, b.actions)
    np.testing.assert_allclose(a.values, b.values, atol=0, rtol=0)


@pytest.mark.parametrize("method", ["gru-noprog", "no-ltl", "myopic", "lstm"])
def test_every_method_trains(tmp_path, method):
    run = train(tiny(tmp_path, method, ppo={"minibatch_size": 32}, frames=64))
    assert run.updates == 1 and np.isfinite(run.log[-1]["policy_loss"])


def test_bootcamp_runs(tmp_path):
    run = train(tiny(tmp_path, "gnn", env="bootcamp", frames=64))
    assert run.log[-1]["episodes"] > 0


def test_recurrent_state_is_reset_at_episode_boundaries(tmp_path):
    cfg = tiny(tmp_path, "no-ltl", ppo={"steps_per_update": 400, "minibatch_size": 32})
    F.seed_everything(0)
    envs = F.make_envs(cfg, 0)
    model = F.make_model(cfg, envs)
    live = R.fresh_live(envs, model, cfg.num_envs, 0)
    stats = {"return": [], "disc": [], "len": [], "sat": []}
    ro = R.collect_rollout(model, live, 100, cfg.ppo, stats)
    starts = ro.episode_start.numpy()
    assert starts[:4].all()                           # the first step starts every episode
    assert starts[4:].sum() == len(stats["return"]) - live.episode_start.sum()
    rows = np.flatnonzero(starts[4:]) + 4
    assert len(rows) > 0, "some episode must end within 100 steps (time-out is 75)"
    # a row that starts an episode carries the old episode's memory, but the model must ignore it
    sel = {
        k: (v[rows] if isinstance(v, np.ndarray) else [v[i] for i in rows])
        for k, v in ro.obs.items()
    }
    with torch.no_grad():
        carried = model.act(sel, ro.states[rows], np.ones(len(rows), bool), deterministic=True)
        fresh = model.act(sel, model.initial_state(len(rows)), None, deterministic=True)
    assert ro.states[rows].abs().sum() > 0
    np.testing.assert_allclose(carried.values, fresh.values, atol=1e-6)


def test_final_obs_rows_handles_gymnasium_and_batched_forms():
    per_env = np.array(
        [None, {"obs": np.ones(2), "task": "f1"}, {"obs": np.zeros(2), "task": "f2"}], dtype=object
    )
    got = R.final_obs_rows({"final_obs": per_env}, np.array([1, 2]))
    assert got["task"] == ("f1", "f2") and got["obs"].shape == (2, 2)
    batched = {"obs": np.arange(6).reshape(3, 2), "task": ("a", "b", "c")}
    got = R.final_obs_rows({"final_obs": batched}, np.array([2]))
    assert got["task"] == ("c",) and got["obs"].tolist() == [[4, 5]]


def test_pretrain_then_train_with_pretrained_changes_only_the_ltl_module(tmp_path):
    from ltlrl.agents import transfer
    pre_cfg = tiny(tmp_path, "gnn", env="bootcamp", frames=64)
    _, path = T.pretrain(pre_cfg)
    assert path.is_file()
    saved = torch.load(path, weights_only=False)
    cfg = tiny(tmp_path, "gnn-pre", pretrained=str(path), freeze_ltl=True, frames=64)
    plain = tiny(tmp_path, "gnn", frames=64)
    envs = F.make_envs(cfg, 0)
    torch.manual_seed(5); with_pre = F.make_model(cfg, envs)
    torch.manual_seed(5); without = F.make_model(plain, envs)
    ltl_names = {"ltl_module." + k for k in with_pre.ltl_module.state_dict()}
    a, b = with_pre.state_dict(), without.state_dict()
    changed = {k for k in a if not torch.equal(a[k], b[k])}
    assert changed and changed <= ltl_names
    before = {k: v.clone() for k, v in with_pre.ltl_module.state_dict().items()}
    run = train(cfg)   # frozen: the LTL module must come out unchanged
    after = run.model.ltl_module.state_dict()
    assert all(torch.equal(before[k], after[k]) for k in before)
    assert isinstance(saved, dict) and transfer is not None


# --------------------------------------------------------------------------- devices

def test_device_option_is_checked_and_applied(tmp_path):
    assert F.resolve_device("cpu") == torch.device("cpu")
    with pytest.raises(ValueError, match="unknown device 'gpu0'"):
        F.resolve_device("gpu0")
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match="CUDA is not available"):
            train(tiny(tmp_path, device="cuda"))
        assert not (tmp_path / "letterworld-gnn").exists()  # refused before writing anything
    run = train(tiny(tmp_path, method="gru", device="cpu"))
    assert all(p.device.type == "cpu" for p in run.model.parameters())
