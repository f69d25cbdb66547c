"""Checkpoints: atomic writes, resume after a simulated kill = uninterrupted run, clear errors."""

import os

import numpy as np
import pytest
import torch

from ltlrl import shipped
from ltlrl.errors import UserError
from ltlrl.training import make_config, train
from ltlrl.training.checkpoint import CheckpointError, atomic_save, load_checkpoint
from ltlrl.training.logging import TIMING_COLUMNS, read_log


def cfg_for(out, method="gnn", frames=256):
    return make_config("letterworld", "avoidance", method, frames=frames, num_envs=4, out=str(out),
                       ppo_overrides={"steps_per_update": 64, "epochs": 2, "minibatch_size": 32},
                       checkpoint_every=1, progress_bar=False, tensorboard=False)


def _strip(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]


@pytest.mark.parametrize("method", ["gnn", "no-ltl"])
def test_resume_after_kill_equals_uninterrupted_run(tmp_path, method):
    full = train(cfg_for(tmp_path / "full", method))
    cfg = cfg_for(tmp_path / "killed", method)
    train(cfg, max_updates=2)                       # "killed" after two updates
    assert not (tmp_path / "killed" / "model.pt").exists()
    resumed = train(cfg, resume=True)
    assert resumed.updates == full.updates == 4
    for (name, a), b in zip(full.model.state_dict().items(), resumed.model.state_dict().values()):
        assert torch.equal(a, b), name
    np.testing.assert_equal(_strip(full.log), _strip(resumed.log))


def test_resume_drops_log_rows_written_after_the_checkpoint(tmp_path):
    cfg = cfg_for(tmp_path / "r")
    cfg.checkpoint_every = 2
    train(cfg, max_updates=3)  # checkpoint at 2, log row 3 written, then killed
    assert len(read_log(tmp_path / "r")) == 3
    run = train(cfg, resume=True)
    assert [r["update"] for r in run.log] == [1, 2, 3, 4]


def test_missing_checkpoint_is_a_clear_error(tmp_path):
    with pytest.raises(CheckpointError, match="no checkpoint"):
        train(cfg_for(tmp_path / "none"), resume=True)


def test_corrupt_checkpoint_is_refused_and_left_alone(tmp_path):
    out = tmp_path / "bad"
    out.mkdir()
    (out / "checkpoint.pt").write_bytes(b"not a checkpoint")
    (out / "log.csv").write_text("update,frames\n1,64\n")
    with pytest.raises(CheckpointError, match="corrupt"):
        train(cfg_for(out), resume=True)
    assert (out / "checkpoint.pt").read_bytes() == b"not a checkpoint"
    assert (out / "log.csv").read_text() == "update,frames\n1,64\n"
    torch.save({"something": "else"}, out / "checkpoint.pt")
    with pytest.raises(CheckpointError, match="not an ltlrl training checkpoint"):
        load_checkpoint(out / "checkpoint.pt")


def test_resume_with_a_different_config_is_refused(tmp_path):
    train(cfg_for(tmp_path / "x", frames=64))
    other = cfg_for(tmp_path / "x", frames=64)
    other.seed = 99
    with pytest.raises(ValueError, match="seed"):
        train(other, resume=True)


def test_resume_finds_its_pretrained_module_at_another_path_if_it_is_the_same(tmp_path):
    first, moved = tmp_path / "first.pt", tmp_path / "moved.pt"
    first.write_bytes(shipped.resolve("shipped:gnn-avoidance").read_bytes())
    cfg = cfg_for(tmp_path / "r", "gnn-pre")
    cfg.pretrained = str(first)
    train(cfg, max_updates=1)
    first.rename(moved)                             # e.g. adopted into a sweep's folder
    cfg.pretrained = str(moved)
    assert train(cfg, resume=True).updates == 4
    cfg.pretrained = str(shipped.resolve("shipped:gnn-partially-ordered"))
    with pytest.raises(UserError, match="trained from the LTL module .*moved.pt.* is not the "
                                        "same file"):
        train(cfg, resume=True)


def test_atomic_save_leaves_no_temp_files(tmp_path):
    atomic_save({"a": 1}, tmp_path / "c.pt")
    atomic_save({"a": 2}, tmp_path / "c.pt")
    assert os.listdir(tmp_path) == ["c.pt"]
    assert torch.load(tmp_path / "c.pt")["a"] == 2
