"""The versioned run format and damaged run files: stamps on every file, migration of older
formats with a note, refusal of newer ones, one-line errors naming the file for damaged or
foreign files, architecture mismatches with the option that fits, and --resume on a damaged
checkpoint naming the last good one."""

from __future__ import annotations

import dataclasses
import json
import shutil
import warnings
from pathlib import Path

import pytest
import torch

from ltlrl.agents.transfer import save_ltl_module
from ltlrl.cli import main
from ltlrl.errors import RunFileError, RunMigrated
from ltlrl.runformat import RUN_FORMAT, package_version
from ltlrl.training import load_run, make_config, train
from ltlrl.training.checkpoint import PREVIOUS, CheckpointError, load_checkpoint
from ltlrl.training.factories import make_envs, make_model
from ltlrl.training.runfiles import read_config

ROOT = Path(__file__).resolve().parent.parent


def _config(out, frames=128, **model):
    return make_config("letterworld", "avoidance", "gnn", frames=frames, num_envs=4, out=str(out),
                       ppo_overrides={"steps_per_update": 64, "epochs": 1, "minibatch_size": 32},
                       checkpoint_every=1, progress_bar=False, tensorboard=False, model=model)


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "good"
    train(_config(out))
    return out


@pytest.fixture
def copy(good, tmp_path):
    def make(name="run"):
        dest = tmp_path / name
        shutil.copytree(good, dest)
        return dest
    return make


def _cli(capsys, *argv):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    return code, err


def _rewrite_config(run, **changes):
    data = json.loads((run / "config.json").read_text())
    for key, value in changes.items():
        if value is None:
            data.pop(key, None)
        else:
            data[key] = value
    (run / "config.json").write_text(json.dumps(data))


def _rewrite_model(run, **changes):
    data = torch.load(run / "model.pt", weights_only=False)
    for key, value in changes.items():
        if value is None:
            data.pop(key, None)
        else:
            data[key] = value
    torch.save(data, run / "model.pt")


# --------------------------------------------------------------------------- stamps


def test_every_run_file_records_run_format_and_package_version(good, tmp_path):
    stamp = {"run_format": RUN_FORMAT, "ltlrl_version": package_version()}
    config = json.loads((good / "config.json").read_text())
    assert {k: config[k] for k in stamp} == stamp
    for name in ("model.pt", "checkpoint.pt", PREVIOUS):
        data = torch.load(good / name, weights_only=False)
        assert {k: data[k] for k in stamp} == stamp, name
        assert data["model_config"]["encoder"] == "gnn"
    run = load_run(good)
    module = torch.load(save_ltl_module(run.model, tmp_path / "ltl.pt"), weights_only=True)
    assert {k: module[k] for k in stamp} == stamp


def test_previous_checkpoint_is_kept_until_the_new_one_is_complete(good):
    assert load_checkpoint(good / PREVIOUS)["updates"] == load_checkpoint(
        good / "checkpoint.pt")["updates"] - 1


# --------------------------------------------------------------------------- older formats


def test_config_without_a_stamp_is_migrated_with_a_note(copy, capsys):
    run = copy()
    _rewrite_config(run, run_format=None, ltlrl_version=None)
    _rewrite_model(run, run_format=None, ltlrl_version=None, model_config=None)
    with pytest.warns(RunMigrated, match=r"config.json, model.pt in run format 1"):
        load_run(run)
    assert "run_format" not in json.loads((run / "config.json").read_text())  # untouched
    code, err = _cli(capsys, "evaluate", run, "--episodes", "1")
    assert code == 0 and err.count("\n") == 1 and err.startswith("ltlrl evaluate: note:")


@pytest.mark.parametrize("path", sorted(ROOT.glob("results/**/config.json")),
                         ids=lambda p: p.parent.name)
def test_committed_results_configs_still_load(path):
    config, fmt = read_config(path.parent)
    assert fmt in (1, RUN_FORMAT) and config.env in ("letterworld", "bootcamp", "zones", "doors")


def test_a_newer_run_format_is_refused_naming_both_versions(copy):
    run = copy()
    _rewrite_config(run, run_format=RUN_FORMAT + 1, ltlrl_version="9.9.9")
    with pytest.raises(RunFileError, match=rf"config.json: written in run format {RUN_FORMAT + 1} "
                       rf"by ltlrl 9.9.9, but this ltlrl {package_version()} reads run formats "
                       rf"1..{RUN_FORMAT}; upgrade"):
        load_run(run)
    run = copy("model")
    _rewrite_model(run, run_format=RUN_FORMAT + 1)
    with pytest.raises(RunFileError, match=r"model.pt: written in run format"):
        load_run(run)


def test_a_nonsense_run_format_is_refused(copy):
    run = copy()
    _rewrite_config(run, run_format="two")
    with pytest.raises(RunFileError, match="run_format 'two' is not a run-format version"):
        load_run(run)


# --------------------------------------------------------------------------- damaged files


@pytest.mark.parametrize(
    "damage, message",
    [
        (
            lambda r: (r / "model.pt").write_bytes((r / "model.pt").read_bytes()[:4000]),
            r"model.pt: corrupt or truncated model file: torch cannot read it \(RuntimeError",
        ),
        (lambda r: (r / "model.pt").write_bytes(b""), r"model.pt: corrupt or truncated"),
        (
            lambda r: torch.save({"weights": 1}, r / "model.pt"),
            r"model.pt: not an ltlrl model file",
        ),
        (lambda r: _rewrite_model(r, frames=None), r"model.pt: incomplete ltlrl model file: lacks"),
        (lambda r: _rewrite_model(r, model={"a": 1}), r"model.pt: damaged ltlrl model file"),
        (
            lambda r: (r / "config.json").write_text('{"env": "letterworld"\n "x": 1}'),
            r"config.json: not valid JSON: Expecting ',' delimiter at line 2, column 2",
        ),
        (
            lambda r: (r / "config.json").write_bytes(b"\xff\xfe\x00"),
            r"config.json: not a text file",
        ),
        (lambda r: (r / "config.json").write_text("[1, 2]"), r"config.json: holds a JSON list"),
        (
            lambda r: _rewrite_config(r, num_envs="four"),
            r"config.json: invalid run config: config field 'num_envs' must be int, got 'four'",
        ),
        (
            lambda r: _rewrite_config(r, colour="blue"),
            r"config.json: invalid run config: unknown config field\(s\) \['colour'\]",
        ),
        (
            lambda r: _rewrite_config(r, method="nope"),
            r"config.json: invalid run config: unknown method",
        ),
        (lambda r: _rewrite_config(r, ppo={"lr": "fast"}), r"ppo field 'lr' must be int or float"),
        (lambda r: (r / "config.json").unlink(), r"run: not a run directory \(no config.json\)"),
        (
            lambda r: [(r / n).unlink() for n in ("model.pt", "checkpoint.pt")],
            r"run: has config.json but neither model.pt nor checkpoint.pt",
        ),
        (
            lambda r: [(r / "model.pt").unlink(), (r / "checkpoint.pt").write_bytes(b"junk")],
            r"checkpoint.pt: checkpoint is corrupt or truncated",
        ),
        (lambda r: shutil.rmtree(r), r"run: no such run directory"),
        (lambda r: [shutil.rmtree(r), r.write_text("x")], r"run: not a run directory \(a file"),
    ],
)
def test_damaged_runs_give_one_line_naming_the_file(copy, capsys, damage, message):
    run = copy()
    damage(run)
    with pytest.raises(RunFileError, match=message):
        load_run(run)
    code, err = _cli(capsys, "evaluate", run, "--episodes", "1")
    assert code == 2 and "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith(f"ltlrl evaluate: error: {run}")


def test_a_damaged_log_names_the_file_and_line(copy, capsys, tmp_path):
    run = copy()
    width = len((run / "log.csv").read_text().splitlines()[0].split(","))
    with open(run / "log.csv", "a") as handle:
        handle.write(",".join(["3", "x"] + [""] * (width - 2)) + "\n")
    code, err = _cli(capsys, "plot", run, "--out", tmp_path / "p.png")
    assert code == 2 and err.count("\n") == 1
    assert "log.csv: line 4, column 'frames': 'x' is not a number" in err


# --------------------------------------------------------------------------- architecture


def test_weights_of_another_architecture_name_the_parameters_and_the_option(copy, capsys):
    run = copy()
    config, _ = read_config(run)
    other = dataclasses.replace(config, model={"gnn_output": False})
    envs = make_envs(other, 1)
    state = make_model(other, envs).state_dict()
    envs.close()
    _rewrite_model(run, model=state, model_config=None, run_format=None)  # a format-1 file
    with pytest.warns(RunMigrated):
        with pytest.raises(RunFileError) as info:
            load_run(run)
    text = str(info.value)
    assert "model.pt: its weights do not fit the gnn model" in text
    assert (
        "missing parameters [ltl_module.output_layer.bias, ltl_module.output_layer.weight]" in text
    )
    assert 'it loads with the model option {"gnn_output": false}' in text
    code, err = _cli(capsys, "evaluate", run)
    assert code == 2 and err.splitlines()[-1].startswith("ltlrl evaluate: error:")


def test_a_recorded_model_config_rebuilds_the_architecture_it_was_saved_with(copy):
    run = copy()
    config, _ = read_config(run)
    other = dataclasses.replace(config, model={"gnn_output": False})
    envs = make_envs(other, 1)
    model = make_model(other, envs)
    envs.close()
    _rewrite_model(run, model=model.state_dict(), model_config=model.config.to_dict())
    assert load_run(run).model.config.gnn_output is False
    _rewrite_model(run, model_config={**model.config.to_dict(), "new_knob": 1})
    with pytest.raises(RunFileError, match=r"records model option\(s\) \['new_knob'\] that this "
                                           r"ltlrl .* does not know"):
        load_run(run)


# --------------------------------------------------------------------------- resume


def test_resume_on_a_damaged_checkpoint_names_the_last_good_one(tmp_path, capsys):
    out = tmp_path / "r"
    cfg = _config(out, frames=256)
    train(cfg, max_updates=2)
    prev = load_checkpoint(out / PREVIOUS)
    (out / "checkpoint.pt").write_bytes(b"torn")
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    with pytest.raises(CheckpointError, match=rf"checkpoint.pt: checkpoint is corrupt.*The last "
                       rf"good checkpoint is .*{PREVIOUS} \(update {prev['updates']}, 64 frames\)"):
        train(cfg, resume=True)
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    (out / PREVIOUS).write_bytes(b"torn too")
    with pytest.raises(CheckpointError, match="no earlier good checkpoint"):
        train(cfg, resume=True)
    code, err = _cli(capsys, "train", "--frames", "256", "--num-envs", "4", "--out", out,
                     "--resume", "--no-progress", "--no-tensorboard")
    assert code == 2 and err.count("\n") == 1 and "checkpoint.pt" in err


def test_bugs_keep_their_traceback(monkeypatch):
    import ltlrl.training.checkpoint as trainer

    def buggy(path, *args, **kwargs):
        raise ValueError("an internal invariant broke")
    monkeypatch.setattr(trainer, "load_run", buggy)
    with pytest.raises(ValueError, match="internal invariant"):
        main(["evaluate", "somewhere"])
    monkeypatch.setattr(trainer, "load_run", lambda *a, **k: {}["no such key"])
    with pytest.raises(KeyError):
        main(["evaluate", "somewhere"])


def test_warnings_do_not_leak_the_cli_format():
    with warnings.catch_warnings(record=True):
        assert main(["train", "--method", "nope"]) == 2
    assert warnings.showwarning.__module__ == "warnings"


def test_pretrained_modules_are_stamped_migrated_and_refused_like_run_files(good, tmp_path):
    from ltlrl.agents.transfer import load_ltl_module

    run = load_run(good)
    path = save_ltl_module(run.model, tmp_path / "ltl.pt")
    payload = torch.load(path, weights_only=True)
    old = {k: v for k, v in payload.items() if k not in ("run_format", "ltlrl_version")}
    torch.save(old, tmp_path / "old.pt")
    with pytest.warns(RunMigrated, match="old.pt: old.pt in run format 1"):
        load_ltl_module(run.model, tmp_path / "old.pt")
    torch.save({**payload, "run_format": RUN_FORMAT + 1}, tmp_path / "new.pt")
    with pytest.raises(RunFileError, match=r"new.pt: written in run format"):
        load_ltl_module(run.model, tmp_path / "new.pt")
    (tmp_path / "cut.pt").write_bytes(path.read_bytes()[:500])
    with pytest.raises(RunFileError, match=r"cut.pt: not a readable .* corrupt or truncated"):
        load_ltl_module(run.model, tmp_path / "cut.pt")
