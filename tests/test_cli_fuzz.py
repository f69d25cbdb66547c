"""Fuzzing the command lines: hundreds of generated bad argument lists and damaged run
directories for ``ltlrl`` and ``ltl``, run in-process through their ``main`` functions.

Every case must exit with status 2 and print one error line on stderr, never a traceback. The
one allowed extension is the caret excerpt of a formula syntax error (two indented lines under
the error line, as everywhere in the project). Every generated case is bad by construction:
formulas are kept only if the parser rejects them, config corruptions only break types or
ranges, so a case that exits 0 is a real failure.
"""

from __future__ import annotations

import contextlib
import io
import json
import random
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest
import torch

from ltlcore import ParseError, parse
from ltlcore.cli import main as ltl_main
from ltlrl.cli import main as ltlrl_main
from ltlrl.runformat import RUN_FORMAT
from ltlrl.training import make_config, train

SEED = 11
GOOD_FORMULAS = ["F(a & F b)", "G !c", "!a U (b & F c)", "a R b", "X[!] a", "G(a -> F b)",
                 "(a | b) W c", "F a <-> G b", "a M (b xor c)", "true U false"]
NOISE = list("()&|!-><=~@#%^*[]{}:;,'\"\\ ") + ["U", "X", "G", "F", "->", "<->", "xor", "W"]


def run_in_process(main: Callable, argv: list[str]) -> tuple[int, str]:
    """``main(argv)``'s exit code and stderr (stdin empty, stdout discarded)."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = main(argv)
        except AssertionError as exc:
            raise AssertionError(f"{argv!r}: {exc}") from None
    return code, err.getvalue()


def check_user_error(prog: str, argv: list[str], code: int, err: str) -> None:
    """Exit 2 and one ``PROG ...: error: ...`` line (plus a caret excerpt for syntax errors)."""
    shown = f"{prog} {argv!r}"
    assert code == 2, f"{shown} exited {code}; stderr: {err!r}"
    assert "Traceback" not in err, f"{shown} printed a traceback: {err}"
    lines = err.splitlines()
    assert lines and lines[0].startswith(prog) and ": error: " in lines[0], f"{shown}: {err!r}"
    extra = lines[1:]
    if extra:
        caret = len(extra) == 2 and all(x.startswith("  ") for x in extra) and "^" in extra[1]
        assert caret and "column" in lines[0], f"{shown}: more than one line: {err!r}"


# --------------------------------------------------------------------------- generators


def bad_formulas(rng: random.Random, n: int) -> list[str]:
    """``n`` strings the parser rejects: mutations of good formulas, and a few fixed ones."""
    out = ["", " ", "(", ")", "a U", "F", "a &", "& a", "a b", "G (a", "a -> -> b", "X[!", "!"]
    while len(out) < n:
        chars = list(rng.choice(GOOD_FORMULAS))
        for _ in range(rng.randint(1, 3)):
            i = rng.randrange(len(chars) + 1)
            if rng.random() < 0.5 and chars:
                del chars[min(i, len(chars) - 1)]
            else:
                chars.insert(i, rng.choice(NOISE))
        text = "".join(chars)
        try:
            parse(text)
        except ParseError:
            out.append(text)
        except RecursionError:  # pragma: no cover - not generated at these sizes
            pass
    return out[:n]


def ltl_cases(rng: random.Random) -> list[list[str]]:
    """Bad argument lists for ``ltl``."""
    cases: list[list[str]] = [[], ["frobnicate"], ["--bogus"], ["parse"], ["eval", "a"],
                              ["eval", "a", "--trace", "a"], ["eval", "a", "--finite"],
                              ["eval", "a", "--finite", "--trace", "a", "--loop", "b"],
                              ["sample"], ["count", "nope"], ["class"]]
    for text in bad_formulas(rng, 110):
        cmd = rng.choice(["parse", "simplify", "tree", "class", "progress", "eval"])
        argv = [cmd, text]
        if cmd == "eval":
            argv += ["--loop", "a"]
        if cmd == "simplify" and rng.random() < 0.5:
            argv.append("--finite")
        cases.append(argv)
    for step in ["a,,b", ",a", "a,", " , "]:
        cases.append(["progress", "F a", "b", step])
        cases.append(["eval", "F a", "--loop", f"a;{step}"])
        cases.append(["eval", "F a", "--finite", "--trace", step])
    for _ in range(40):
        name = "".join(rng.choice("abcdxyz_-0123") for _ in range(rng.randint(1, 12)))
        cases.append([rng.choice(["sample", "count"]), f"nope-{name}"])
    for n in ["-1", "-7", "x", "1.5", ""]:
        cases.append(["sample", "avoidance", "-n", n])
    for props in [",", "a,a,b", "a,b", " , ,", "a"]:
        cases.append(["sample", "avoidance", "--propositions", props])
    for _ in range(30):
        cmd = rng.choice(["parse", "simplify", "progress", "eval", "tree", "sample", "count",
                          "class"])
        opt = rng.choice(["--nope", "-z", "--loop-forever", "--finite=yes", "--seed"])
        cases.append([cmd, "a"] + [opt] if opt != "--seed" else [cmd, "a", opt, "x"])
    return cases


# the run-config fields whose values can be broken, with values of a wrong type or range
WRONG_VALUES = {
    "env": [5, None, [], "mars"], "tasks": [3, None], "method": [True, "nope", None],
    "frames": ["many", 1.5, True, 0, -3, None], "seed": ["one", 1.5, None, []],
    "num_envs": [0, -1, "4", 2.0], "threads": [0, "1"], "checkpoint_every": [0, "x"],
    "log_every": [0, []], "pretrained": [5, True], "freeze_ltl": ["no", 1, None],
    "device": [0, None], "progress_bar": ["x", 0], "tensorboard": [None, 2],
    "task_streams": ["both", 3], "env_kwargs": ["x", [], 5], "model": ["gnn", [], 1],
    "ppo": ["fast", [], 3], "preset": [5, None], "out": [5, None],
}
WRONG_PPO = {"lr": ["fast", None, True, -1], "epochs": [1.5, "4", 0], "discount": [2, "x"],
             "minibatch_size": [0, "x"], "clip_value": ["yes", None], "steps_per_update": [3]}


def damaged_runs(good: Path, base: Path, rng: random.Random) -> list[Path]:
    """Copies of a good run, each damaged in one way that loading must refuse."""
    made: list[Path] = []

    def copy(*more: str) -> Path:
        """A copy of the files evaluation reads (checkpoints only when asked: they are big)."""
        dest = base / f"d{len(made)}"
        dest.mkdir()
        for name in ("config.json", "model.pt", "log.csv", *more):
            shutil.copyfile(good / name, dest / name)
        made.append(dest)
        return dest

    def config_of(run: Path) -> dict:
        return json.loads((run / "config.json").read_text())

    model = (good / "model.pt").read_bytes()
    for _ in range(12):
        copy().joinpath("model.pt").write_bytes(model[:rng.randrange(len(model) - 1)])
    for blob in [b"", b"junk", bytes(rng.randrange(256) for _ in range(300)), b"PK\x03\x04"]:
        copy().joinpath("model.pt").write_bytes(blob)
    payload = torch.load(good / "model.pt", weights_only=False)
    foreign = [[1, 2], {"weights": 1}, "model", {**payload, "format": "something-else"},
               {**payload, "run_format": RUN_FORMAT + 1}, {**payload, "run_format": "2"},
               {**payload, "frames": "many"}, {**payload, "model": {"w": 1}}]
    foreign += [{k: v for k, v in payload.items() if k != key}
                for key in ("model", "frames", "updates", "format")]
    state = dict(payload["model"])
    first = next(iter(state))
    foreign.append({**payload, "model": {k: v for k, v in state.items() if k != first}})
    foreign.append({**payload, "model": {**state, "extra.weight": torch.zeros(2)}})
    for item in foreign:
        torch.save(item, copy() / "model.pt")
    text = (good / "config.json").read_text()
    for _ in range(15):
        copy().joinpath("config.json").write_text(text[:rng.randrange(1, len(text) - 3)])
    for field, values in WRONG_VALUES.items():
        for value in values:
            run = copy()
            (run / "config.json").write_text(json.dumps({**config_of(run), field: value}))
    for field, values in WRONG_PPO.items():
        for value in values:
            run = copy()
            data = config_of(run)
            data["ppo"] = {**data["ppo"], field: value}
            (run / "config.json").write_text(json.dumps(data))
    for extra in [{"colour": "blue"}, {"run_format": RUN_FORMAT + 3}, {"run_format": 0},
                  {"ppo": {"lr": 0.1, "momentum": 0.9}}]:
        run = copy()
        data = config_of(run)
        data.update(extra)
        (run / "config.json").write_text(json.dumps(data))
    for body in ["[]", "null", "3", '"config"', "{", "\x00\x01", "{}"]:
        copy().joinpath("config.json").write_text(body)
    copy().joinpath("config.json").write_bytes(b"\xff\xfe\xfa")
    (copy() / "config.json").unlink()
    (copy() / "model.pt").unlink()
    run = copy("checkpoint.pt")
    (run / "model.pt").unlink()
    (run / "checkpoint.pt").write_bytes((good / "checkpoint.pt").read_bytes()[:5000])
    run = copy()
    shutil.rmtree(run)
    run.write_text("not a folder")
    made.append(base / "never-existed")
    return made


def ltlrl_argument_cases(rng: random.Random, good: Path, tmp: Path) -> list[list[str]]:
    """Bad argument lists for ``ltlrl`` (each fails before any training or long work)."""
    fixed = [[], ["--bogus"], ["frobnicate"], ["evaluate"], ["plot", str(good)], ["render"],
             ["render", "mars", "--out", "x.gif"], ["play"], ["play", "mars"],
             ["plot", str(good), "--out", "x.png", "--metric", "fps"],
             ["render", "zones", "--out", str(tmp / "x.txt")],
             ["render", "letterworld", "--policy", "scripted", "--out", str(tmp / "x.gif")],
             ["evaluate", str(good), "--maps", "elsewhere"],
             ["evaluate", str(good), "--episodes", "0"],
             ["evaluate", str(good), "--tasks", "no-such-split"],
             ["evaluate", str(good), "--formula", "F zz"],
             ["evaluate", str(good), "--formula", "F("],
             ["play", "bootcamp", "--task", "F zz"], ["play", "doors", "--task", "G ("],
             ["render", "zones", "--task", "F purple", "--out", str(tmp / "y.gif")],
             ["render", "zones", "--task", "F (", "--out", str(tmp / "y.gif")],
             ["demo", "--out", str(good)], ["demo", "--train-frames", "x"],
             ["pretrain", "--method", "myopic", "--out", str(tmp / "p")],
             ["train", "--env", "doors", "--method", "gnn-pre", "--out", str(tmp / "q")],
             ["play", "--agent", "shipped:nope"], ["play", "--agent", str(tmp / "nope")],
             ["train", "--method", "gnn-pre", "--pretrained", str(tmp / "none.pt"),
              "--out", str(tmp / "q2"), "--no-progress"],
             ["train", "--freeze-ltl", "--out", str(tmp / "q3")],
             ["train", "--out", str(good), "--no-progress"]]
    for option in ["--frames", "--num-envs", "--seed", "--threads", "--checkpoint-every"]:
        for value in ["x", "1.5", ""]:
            fixed.append([rng.choice(["train", "pretrain"]), option, value])
    for option, value in [("--episodes", "many"), ("--seed", "x"), ("--maps", "nope")]:
        fixed.append(["evaluate", str(good), option, value])
    for option, value in [("--steps", "0"), ("--every", "-1"), ("--fps", "x"),
                          ("--size", "0"), ("--policy", "greedy")]:
        fixed.append(["render", "zones", "--out", str(tmp / "z.gif"), option, value])
    poisons = [["--method", "nope"], ["--env", "mars"], ["--frames", "0"], ["--frames", "-5"],
               ["--num-envs", "0"], ["--num-envs", "3"], ["--threads", "0"],
               ["--checkpoint-every", "0"], ["--ppo", "lr=fast"], ["--ppo", "nokey=1"],
               ["--ppo", "lr"], ["--ppo", "=3"], ["--ppo", "epochs=1.5"],
               ["--ppo", "discount=2"], ["--env-option", "novalue"], ["--device", "quantum"],
               ["--device", "cuda:7"], ["--tasks", "F("], ["--tasks", "F zz"],
               ["--tasks", "nonexistent preset"], ["--task-streams", "both"]]
    # valid options that no poison can be overridden by
    extras = [["--seed", "3"], ["--no-progress"], ["--no-tensorboard"], ["--resume"],
              ["--task-streams", "independent"]]
    cases = list(fixed)
    for i in range(120):
        cmd = "pretrain" if i % 4 == 0 else "train"
        parts = [rng.choice(poisons)] + rng.sample(extras, rng.randint(0, 3))
        if cmd == "pretrain" and parts[0][0] == "--env":
            parts[0] = ["--method", "no-ltl"]
        rng.shuffle(parts)
        argv = [cmd, "--out", str(tmp / f"t{i}")] + [x for p in parts for x in p]
        cases.append(argv)
    return cases


# --------------------------------------------------------------------------- the tests


@pytest.fixture(autouse=True)
def no_long_work(monkeypatch):
    """A case that gets as far as a rollout, an evaluation episode or a rendered episode was
    not rejected: fail it at once instead of training for hours."""
    import ltlrl.commands.render as render
    import ltlrl.evaluation as evaluation
    import ltlrl.training.trainer as trainer

    def refuse(*args, **kwargs):
        raise AssertionError("a bad argument list reached the long work")
    monkeypatch.setattr(trainer, "collect_rollout", refuse)
    monkeypatch.setattr(evaluation, "_play", refuse)
    monkeypatch.setattr(render, "record_episode", refuse)


def test_ltl_rejects_every_generated_bad_argument_list():
    cases = ltl_cases(random.Random(SEED))
    assert len(cases) >= 200
    for argv in cases:
        check_user_error("ltl", argv, *run_in_process(ltl_main, argv))


@pytest.fixture(scope="module")
def good_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("fuzz") / "good"
    train(make_config("letterworld", "avoidance", "gnn", frames=64, num_envs=4, out=str(out),
                      ppo_overrides={"steps_per_update": 64, "epochs": 1, "minibatch_size": 32},
                      checkpoint_every=1, progress_bar=False, tensorboard=False))
    return out


def test_ltlrl_rejects_every_generated_bad_argument_list(good_run, tmp_path):
    cases = ltlrl_argument_cases(random.Random(SEED), good_run, tmp_path)
    assert len(cases) >= 150
    for argv in cases:
        check_user_error("ltlrl", argv, *run_in_process(ltlrl_main, argv))


def test_ltlrl_rejects_every_damaged_run_directory(good_run, tmp_path):
    rng = random.Random(SEED)
    runs = damaged_runs(good_run, tmp_path, rng)
    assert len(runs) >= 120
    extras = [[], ["--episodes", "2"], ["--json"], ["--deterministic"], ["--seed", "4"]]
    for i, run in enumerate(runs):
        argv = ["evaluate", str(run), *rng.choice(extras)]
        if i % 5 == 0:  # plot reads only config.json and log.csv: damage the log as well
            argv = ["plot", str(run), "--out", str(tmp_path / f"p{i}.png")]
            if run.is_dir():
                (run / "log.csv").write_text("update,frames\n1,x\n")
        check_user_error("ltlrl", argv, *run_in_process(ltlrl_main, argv))
