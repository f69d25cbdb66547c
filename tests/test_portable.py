"""Committed results carry no machine path: config.json's paths are relative on write and when
results are recorded or adopted, and every committed file under results/ is free of them."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest

from ltlrl.experiments.portable import below_clone, committed_text, rewrite
from ltlrl.training.config import make_config
from ltlrl.training.runfiles import read_config, relative_paths, write_config

RESULTS = Path(__file__).resolve().parents[1] / "results"
# an absolute POSIX path in text: a slash after a quote, a space or the start of a line
ABSOLUTE = re.compile(r"""(?:^|[\s"'=(])/(?:[\w.-]+/)+""", re.MULTILINE)


def _strings(value: object) -> list[str]:
    """Every string in parsed JSON, keys included."""
    if isinstance(value, str):
        return [value]
    if isinstance(value, list):
        return [s for v in value for s in _strings(v)]
    if isinstance(value, dict):
        return [s for k, v in value.items() for s in (k, *_strings(v))]
    return []


def test_no_committed_result_holds_an_absolute_path() -> None:
    found = []
    for path in sorted(RESULTS.rglob("*")):
        if path.suffix == ".json":
            found += [f"{path}: {s}" for s in _strings(json.loads(path.read_text()))
                      if os.path.isabs(s)]
        elif path.suffix in (".csv", ".md", ".txt", ".toml"):
            found += [f"{path}: {m.group()}" for m in ABSOLUTE.finditer(path.read_text())]
    assert not found, "machine paths (python -m ltlrl.experiments.portable results/):\n" + \
        "\n".join(found[:10])


def test_no_committed_result_points_outside_the_working_copy() -> None:
    found = [f"{path}: {s}" for path in sorted(RESULTS.rglob("*.json"))
             for s in _strings(json.loads(path.read_text())) if s.startswith("../")]
    assert not found, "paths that leave the clone:\n" + "\n".join(found[:10])


@pytest.mark.parametrize("pretrained", [None, "pre/ltl_module.pt", "shipped:gnn-avoidance"])
def test_config_paths_are_relative_on_write_and_the_run_folder_on_read(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, pretrained: str | None) -> None:
    monkeypatch.chdir(tmp_path)
    run = Path("runs") / "exp" / "trial-s1"
    config = make_config("letterworld", "avoidance", "gnn-pre", out=str(run.resolve()),
                         pretrained=pretrained or "shipped:gnn-avoidance")
    if pretrained is None:
        config.pretrained = str((run / "pretrained_ltl_module.pt").resolve())
    write_config(config, run)
    stored = json.loads((run / "config.json").read_text())
    expected = {None: "trial-s1/pretrained_ltl_module.pt", "pre/ltl_module.pt":
                "../../pre/ltl_module.pt", "shipped:gnn-avoidance": "shipped:gnn-avoidance"}
    assert stored["out"] == "trial-s1" and stored["pretrained"] == expected[pretrained]
    read, _ = read_config(run)
    assert read.out == str(run)
    assert Path(read.pretrained).resolve() == Path(config.pretrained).resolve() \
        or read.pretrained == config.pretrained == "shipped:gnn-avoidance"


def test_a_shipped_policy_keeps_its_name(tmp_path: Path) -> None:
    config = make_config("letterworld", "avoidance", "gnn", out="shipped:some-policy")
    write_config(config, tmp_path / "some-policy")
    assert read_config(tmp_path / "some-policy")[0].out == "shipped:some-policy"


def test_recorded_config_loses_an_older_runs_machine_path() -> None:
    old = {"out": "/home/x/runs/exp/t-s1", "pretrained": "/home/x/runs/exp/t-s1/m.pt", "seed": 1}
    text = committed_text("config.json", json.dumps(old))
    assert json.loads(text) == {"out": "t-s1", "pretrained": "t-s1/m.pt", "seed": 1}
    assert relative_paths(json.loads(text)) == json.loads(text)        # idempotent
    assert committed_text("log.csv", "/x/y") == "/x/y"


def test_rewrite_of_older_results_keeps_everything_else(tmp_path: Path) -> None:
    folder = tmp_path / "results" / "exp" / "t-s1"
    folder.mkdir(parents=True)
    (folder / "trial.json").write_text(json.dumps(
        {"frames": 3, "adopted_from": "/work/a/runs/exp/t-s1", "seconds": 0.5}, indent=2) + "\n")
    (folder / "eval-iid-fresh.json").write_text(json.dumps(
        {"per_run": {"/work/a/runs/exp/t-s1": {"episodes": 2}}}, indent=2))
    (folder / "log.csv").write_text("frames\n1\n")
    assert sorted(p.name for p in rewrite(tmp_path / "results")) == \
        ["eval-iid-fresh.json", "trial.json"]
    assert (folder / "trial.json").read_text() == json.dumps(
        {"frames": 3, "adopted_from": "runs/exp/t-s1", "seconds": 0.5}, indent=2) + "\n"
    assert json.loads((folder / "eval-iid-fresh.json").read_text()) == \
        {"per_run": {"runs/exp/t-s1": {"episodes": 2}}}
    assert rewrite(tmp_path / "results") == []
    assert below_clone("/somewhere/else.pt") == "else.pt"
