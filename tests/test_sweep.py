"""Sweeps in this process (LocalExecutor): end to end, skipping, resuming, failures, status.

The same driver runs on Ray in test_sweep_ray.py; here the executor runs the trials one after
another so that these tests need no Ray startup.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from sweep_fixtures import log_updates, tiny_experiment

from ltlrl.errors import UserError
from ltlrl.experiments.files import expand, load_experiment
from ltlrl.experiments.sweep import (
    LocalExecutor,
    SweepLocked,
    SweepPaths,
    execute_trial,
    format_status,
    run_sweep,
    sweep_lock,
    sweep_status,
)

ROOT = Path(__file__).resolve().parents[1]


class Counting:
    """A trial function that counts its calls per trial (and can stop one half-way)."""

    def __init__(self, stop_at: tuple[str, int] | None = None):
        self.calls: list[str] = []
        self.stop_at = stop_at

    def __call__(self, trial, run_dir, pretrained, board):
        self.calls.append(trial.name)
        if self.stop_at and trial.name == self.stop_at[0]:
            board = _Stopping(board, self.stop_at[1])
        return execute_trial(trial, run_dir, pretrained, board)


class _Stopping:
    """Passes events on; interrupts (like Ctrl-C) once the trial reports ``frames``."""

    def __init__(self, board, frames):
        self.board, self.frames = board, frames

    def post(self, event):
        self.board.post(event)
        if event[0] == "frames" and event[2] >= self.frames:
            raise KeyboardInterrupt


def sweep(experiment, root, trial_fn=execute_trial):
    lines = []
    summary = run_sweep(experiment, LocalExecutor(trial_fn), root=root, progress=False,
                        write=lines.append)
    return summary, lines


def test_sweep_runs_trials_records_results_and_a_rerun_skips_them(tmp_path):
    exp = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), frames=512)
    counting = Counting()
    summary, lines = sweep(exp, tmp_path, counting)
    names = [t.name for t in expand(exp)]
    assert summary.finished == names and not summary.failed and not summary.skipped
    assert counting.calls[:2] == ["bootcamp-avoidance-gnn-s1", "bootcamp-avoidance-gnn-s2"]
    assert sum(line.startswith("start  ") for line in lines) == 6
    assert sum(line.startswith("done   ") for line in lines) == 6
    results, runs = tmp_path / "results" / "tiny", tmp_path / "runs" / "tiny"
    assert json.loads((results / "experiment.json").read_text())["methods"] == ["gnn-pre", "myopic"]
    for trial in expand(exp):
        folder = results / trial.name
        wanted = {"log.csv", "config.json", "trial.json"} | (
            set() if trial.is_pretraining else {"eval-iid-train.json"})
        assert {p.name for p in folder.iterdir()} == wanted
        assert log_updates(folder / "log.csv") == list(range(1, trial.frames // 256 + 1))
        record = json.loads((folder / "trial.json").read_text())
        assert record["frames"] == trial.frames and record["threads"] == 1
        assert (runs / trial.name / "model.pt").is_file()        # checkpoints stay in runs/
        assert not (folder / "checkpoint.pt").exists()
        if not trial.is_pretraining:
            assert json.loads((folder / "eval-iid-train.json").read_text())["episodes"] == 2
    for seed in (1, 2):   # each gnn-pre trial trained from its own seed's pretraining
        module = (runs / f"bootcamp-avoidance-gnn-s{seed}" / "ltl_module.pt").read_bytes()
        copy = runs / f"letterworld-avoidance-gnn-pre-s{seed}" / "pretrained_ltl_module.pt"
        assert copy.read_bytes() == module
        config = json.loads((results / f"letterworld-avoidance-gnn-pre-s{seed}" /
                             "config.json").read_text())
        assert config["pretrained"] == f"{copy.parent.name}/{copy.name}"   # from runs/tiny/
    assert {s.state for s in sweep_status(exp, tmp_path)} == {"done"}

    again = Counting()
    summary, lines = sweep(exp, tmp_path, again)
    assert again.calls == [] and summary.skipped == names and not summary.finished
    assert lines == ["sweep tiny: 6 trials, 6 already done, 0 to run"]

    more = load_experiment(tmp_path / "tiny.toml", overrides={"evaluation": {"episodes": 3}})
    summary, lines = sweep(more, tmp_path)       # evaluated again, not trained again
    assert len(summary.finished) == 4 and len(summary.skipped) == 2
    assert not any(line.startswith("start") for line in lines)
    assert sum(line.endswith("(evaluated)") for line in lines) == 4
    for trial in expand(more)[2:]:
        record = json.loads((results / trial.name / "eval-iid-train.json").read_text())
        assert record["episodes"] == 3
        assert log_updates(results / trial.name / "log.csv") == [1, 2]


def test_interrupted_sweep_resumes_and_trains_each_trial_once(tmp_path):
    exp = tiny_experiment(tmp_path, seeds=1)          # gnn-s1, then myopic-s1
    first, second = [t.name for t in expand(exp)]
    with pytest.raises(KeyboardInterrupt):
        sweep(exp, tmp_path, Counting(stop_at=(second, 512)))
    states = {s.trial.name: s for s in sweep_status(exp, tmp_path)}
    assert states[first].state == "done"
    assert states[second].state == "partial" and states[second].frames == 512
    assert states[second].fps > 0 and "more at" in states[second].remaining()

    counting = Counting()
    summary, lines = sweep(exp, tmp_path, counting)
    assert counting.calls == [second] and summary.skipped == [first]
    assert f"start  {second} (resuming at 512 frames)" in lines
    results = tmp_path / "results" / "tiny"
    record = json.loads((results / second / "trial.json").read_text())
    assert record["resumed_from"] == 512 and record["frames"] == 1024
    for name in (first, second):           # every update logged (and trained) exactly once
        assert log_updates(results / name / "log.csv") == [1, 2, 3, 4]


def test_a_partial_trial_s_time_left_comes_from_its_recent_speed(tmp_path):
    from ltlrl.experiments.sweep import SweepPaths, TrialState, trial_state
    exp = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=10_000)
    trial = expand(exp)[0]
    run = SweepPaths.of(exp, tmp_path).run_dir(trial)
    run.mkdir(parents=True)
    speeds = [1000.0] * 9 + [10.0] * 3                     # the median of the last 10 rows
    rows = [f"{i + 1},{(i + 1) * 500},{fps},0.5" for i, fps in enumerate(speeds)]
    (run / "log.csv").write_text("update,frames,fps,time\n" + "\n".join(rows) + "\n")
    state = trial_state(trial, SweepPaths.of(exp, tmp_path))
    assert (state.state, state.frames, state.fps) == ("partial", 6000, 1000.0)
    assert state.remaining() == "under a minute more at 1,000 frames/s"
    slow = TrialState(trial, "partial", 1000, fps=1.0)
    assert slow.remaining() == "about 2.5 h more at 1 frames/s"
    assert TrialState(trial, "pending").remaining() == ""


def test_a_failing_trial_is_reported_and_the_others_finish(tmp_path):
    bad = "\n[overrides.myopic]\nenv_options = { bogus_option = 1 }\n"
    exp = tiny_experiment(tmp_path, methods=("myopic", "gnn"), seeds=1, extra=bad)
    summary, lines = sweep(exp, tmp_path)
    assert summary.finished == ["letterworld-avoidance-gnn-s1"]
    assert list(summary.failed) == ["letterworld-avoidance-myopic-s1"]
    assert "bogus_option" in summary.failed["letterworld-avoidance-myopic-s1"]
    failed = [line for line in lines if line.startswith("FAILED")]
    assert len(failed) == 1 and "bogus_option" in failed[0]
    error = tmp_path / "runs" / "tiny" / "letterworld-avoidance-myopic-s1" / "error.txt"
    assert "Traceback" in error.read_text()
    states = {s.trial.name: s for s in sweep_status(exp, tmp_path)}
    assert states["letterworld-avoidance-myopic-s1"].state == "failed"
    assert "bogus_option" in states["letterworld-avoidance-myopic-s1"].detail
    assert states["letterworld-avoidance-gnn-s1"].state == "done"


def test_a_failed_pretraining_fails_its_dependants_only(tmp_path):
    bad = "\n[pretraining.env_options]\nbogus_option = 1\n"
    exp = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), seeds=1, frames=512,
                          extra=bad)
    summary, _ = sweep(exp, tmp_path)
    assert summary.finished == ["letterworld-avoidance-myopic-s1"]
    assert set(summary.failed) == {"bootcamp-avoidance-gnn-s1", "letterworld-avoidance-gnn-pre-s1"}
    assert "its pretraining bootcamp-avoidance-gnn-s1 failed" in \
        summary.failed["letterworld-avoidance-gnn-pre-s1"]


def test_a_second_sweep_of_the_same_experiment_is_refused(tmp_path):
    exp = tiny_experiment(tmp_path)
    with sweep_lock(tmp_path / "runs" / "tiny"):
        message = f"another sweep is running tiny \\(pid {os.getpid()}"
        with pytest.raises(SweepLocked, match=message):
            sweep(exp, tmp_path)


def test_only_runs_the_matching_trials_and_their_pretraining(tmp_path):
    exp = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), frames=512)
    counting = Counting()
    lines = []
    summary = run_sweep(exp, LocalExecutor(counting), root=tmp_path, progress=False,
                        write=lines.append, only=["*-gnn-pre-s2"])
    assert counting.calls == ["bootcamp-avoidance-gnn-s2", "letterworld-avoidance-gnn-pre-s2"]
    assert summary.finished == counting.calls
    assert lines[0] == "sweep tiny: 2 trials (of 6, --only), 0 already done, 2 to run"
    recorded = json.loads((tmp_path / "results" / "tiny" / "experiment.json").read_text())
    assert recorded["methods"] == ["gnn-pre", "myopic"] and recorded["seeds"] == [1, 2]
    states = {s.trial.name: s.state for s in sweep_status(exp, tmp_path)}
    assert [n for n, state in states.items() if state == "done"] == counting.calls
    listed = sweep_status(exp, tmp_path, only=["*myopic*"])
    assert [s.trial.name for s in listed] == ["letterworld-avoidance-myopic-s1",
                                              "letterworld-avoidance-myopic-s2"]
    with pytest.raises(UserError, match=r"--only \*-gru-\*: no trial matches"):
        run_sweep(exp, LocalExecutor(counting), root=tmp_path, progress=False, only=["*-gru-*"])


def test_a_recorded_pretraining_without_its_module_uses_the_shipped_one_it_made(
        tmp_path, monkeypatch):
    """On a fresh clone runs/ is empty: a *-pre trial still to run takes the shipped module
    that its recorded pretraining made instead of training the pretraining again."""
    import shutil

    from ltlrl import artefacts, shipped

    exp = tiny_experiment(tmp_path, methods=("gnn-pre",), seeds=1, frames=512)
    pretraining, dependant = [t.name for t in expand(exp)]
    sweep(exp, tmp_path)
    results, runs = tmp_path / "results" / "tiny", tmp_path / "runs" / "tiny"
    monkeypatch.setattr(artefacts, "MODULES", tmp_path / "pretrained")
    module = shipped.ship_module(runs / pretraining)
    shutil.rmtree(runs)
    shutil.rmtree(results / dependant)

    counting = Counting()
    summary, lines = sweep(exp, tmp_path, counting)
    assert counting.calls == [dependant] and summary.skipped == [pretraining]
    assert f"{pretraining}: its module is not in runs/; using the shipped {module.stem}, " \
           "which that run made" in lines
    assert (runs / dependant / "pretrained_ltl_module.pt").read_bytes() == module.read_bytes()

    other = dict(json.loads((results / pretraining / "config.json").read_text()), seed=9)
    (results / pretraining / "config.json").write_text(json.dumps(other))
    shutil.rmtree(runs)
    shutil.rmtree(results / dependant)
    counting = Counting()
    sweep(exp, tmp_path, counting)                   # no shipped module made that run
    assert counting.calls == [pretraining, dependant]


def _cli(*args, **kwargs):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "ltlrl.cli", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killed_sweep_restarts_without_losing_finished_work(tmp_path, sig):
    """Kill the ``ltlrl sweep`` process while its second trial trains, then run it again;
    SIGTERM unwinds like Ctrl-C (exit status 143, a line saying how to resume)."""
    exp = tiny_experiment(tmp_path, methods=("myopic",), frames=1024)
    first, second = [t.name for t in expand(exp)]
    args = ("sweep", str(tmp_path / "tiny.toml"), "--executor", "local", "--root", str(tmp_path),
            "--no-progress")
    proc = _cli(*args)
    checkpoint = tmp_path / "runs" / "tiny" / second / "checkpoint.pt"
    deadline = time.monotonic() + 300        # only reached on a stuck or very busy machine
    while not checkpoint.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(sig)
    _, err = proc.communicate()
    if sig == signal.SIGTERM:
        assert proc.returncode == 143, err
        assert "ltlrl sweep: terminated; run the same command again" in err
    states = {s.trial.name: s.state for s in sweep_status(exp, tmp_path)}
    assert states == {first: "done", second: "partial"}
    finished = (tmp_path / "results" / "tiny" / first / "trial.json").read_text()

    proc = _cli(*args)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert f"start  {second} (resuming at " in out and first not in out.split("\n", 1)[1]
    assert "tiny: 1 finished, 1 already done, 0 failed" in out
    assert (tmp_path / "results" / "tiny" / first / "trial.json").read_text() == finished
    for name in (first, second):
        assert log_updates(tmp_path / "results" / "tiny" / name / "log.csv") == [1, 2, 3, 4]


def test_cli_status_and_user_errors(tmp_path, capsys):
    from ltlrl.cli import main
    tiny_experiment(tmp_path)
    assert main(["sweep", str(tmp_path / "tiny.toml"), "--status", "--root", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "tiny: no sweep running"
    assert out[-1] == "0 done, 0 partial, 0 failed, 4 pending"
    assert out[1].split()[:2] == ["letterworld-avoidance-gnn-s1", "pending"]
    assert main(["sweep", str(tmp_path / "none.toml")]) == 2
    assert "no experiment file" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "tiny.toml"), "--set", "framez=3", "--status"]) == 2
    assert "unknown key(s) ['framez']" in capsys.readouterr().err


def test_formula_suites_are_evaluated_recorded_reported_and_redone_when_changed(tmp_path):
    (tmp_path / "suites").mkdir()
    suite = tmp_path / "suites" / "mine.ltl"
    suite.write_text("# two finite tasks and an infinite one\nF a\n\nF (a & F b)\nG F a\n")
    exp = tiny_experiment(tmp_path, methods=("gnn", "myopic"), seeds=1, frames=256,
                          overrides={"evaluation": {"suites": ["suites/mine.ltl"]}})
    assert exp.evaluation.suites == (("mine", ((2, "F a"), (4, "F (a & F b)"), (5, "G F a"))),)
    summary, _ = sweep(exp, tmp_path)
    assert not summary.failed
    results = tmp_path / "results" / "tiny"
    for trial in expand(exp):
        record = json.loads((results / trial.name / "suite-mine-train.json").read_text())
        assert [(f["line"], f["formula"]) for f in record["formulas"]] == \
            [(2, "F a"), (4, "F (a & F b)"), (5, "G F a")]
        assert record["episodes"] == 2 and all(f["episodes"] == 2 for f in record["formulas"])
        assert "accepting_visits" in record["formulas"][2]
        assert "accepting_visits" not in record["formulas"][0]

    from ltlrl.experiments.report import ReportBuilder
    text = ReportBuilder(results).build(tmp_path / "img", tmp_path, draw=False).markdown
    assert "#### Formula suites" in text and "| 5 | `G F a` | visits |" in text
    assert "mean over the finite formulas | success" in text and "random" not in text
    trials = [str(results / t.name) for t in expand(exp)]     # committed results: no weights
    out = subprocess.run([sys.executable, "-m", "ltlrl.cli", "evaluate", *trials, "--formulas",
                          str(suite), "--episodes", "2", "--random", "--json"], cwd=tmp_path,
                         capture_output=True, text=True, check=True).stdout
    (results / "random").mkdir()
    (results / "random" / "suite-mine-train.json").write_text(out)
    text = ReportBuilder(results).build(tmp_path / "img", tmp_path, draw=False).markdown
    random = json.loads(out)["per_formula"][2]["accepting_visits"]
    assert "| random (2) |" in text
    last = text.split("| 5 | `G F a` | visits |")[1].split("\n")[0].split("|")[-2]
    assert last.strip().startswith(f"{random:.2f}")
    steps = [row["mean_steps_to_success"] for row in json.loads(out)["per_formula"]
             if row["kind"] == "finite" and row["mean_steps_to_success"] is not None]
    row = text.split("| | mean over the finite formulas | steps to success |")[1].split("\n")[0]
    if steps:     # the random policy's cell: its mean over the formulas it succeeded on
        assert row.split("|")[-2].strip() == f"{sum(steps) / len(steps):.2f}"

    suite.write_text("F b\n")                          # a changed suite: evaluated again
    changed = tiny_experiment(tmp_path, methods=("gnn", "myopic"), seeds=1, frames=256,
                              overrides={"evaluation": {"suites": ["suites/mine.ltl"]}})
    summary, lines = sweep(changed, tmp_path)
    assert len(summary.finished) == 2 and not any(line.startswith("start") for line in lines)
    record = json.loads((results / expand(changed)[0].name / "suite-mine-train.json").read_text())
    assert [f["formula"] for f in record["formulas"]] == ["F b"]


def test_greedy_suites_add_a_greedy_evaluation_without_retraining_and_the_report_names_it(
        tmp_path):
    (tmp_path / "suites").mkdir()
    (tmp_path / "suites" / "mine.ltl").write_text("F a\nG F a\n")
    plain = {"evaluation": {"suites": ["suites/mine.ltl"]}}
    exp = tiny_experiment(tmp_path, methods=("gnn",), seeds=1, frames=256, overrides=plain)
    assert not sweep(exp, tmp_path)[0].failed
    results = tmp_path / "results" / "tiny"
    trial = expand(exp)[0]
    assert not (results / trial.name / "suite-mine-train-greedy.json").exists()
    sampled = (results / trial.name / "suite-mine-train.json").read_text()
    trained = json.loads((results / trial.name / "trial.json").read_text())

    greedy = tiny_experiment(tmp_path, methods=("gnn",), seeds=1, frames=256, overrides={
        "evaluation": {"suites": ["suites/mine.ltl"], "greedy_suites": True}})
    assert greedy.evaluation.files()[-1] == "suite-mine-train-greedy.json"
    summary, lines = sweep(greedy, tmp_path)
    assert summary.finished == [trial.name] and not any(line.startswith("start") for line in lines)
    record = json.loads((results / trial.name / "suite-mine-train-greedy.json").read_text())
    assert record["deterministic"] is True and [f["formula"] for f in record["formulas"]] == \
        ["F a", "G F a"]
    assert (results / trial.name / "suite-mine-train.json").read_text() == sampled
    evaluated = json.loads((results / trial.name / "trial.json").read_text())
    for key in ("seconds", "resumed_from", "threads", "finished"):   # the training's, kept
        assert evaluated[key] == trained[key], key
    assert "evaluated" in evaluated and "evaluated" not in trained
    assert sweep(greedy, tmp_path)[0].skipped == [trial.name]

    from ltlrl.experiments.report import ReportBuilder
    text = ReportBuilder(results).build(tmp_path / "img", tmp_path, draw=False).markdown
    assert "Suite `mine`, maps `train`, sampled actions, 2 episodes" in text
    assert "Suite `mine`, maps `train`, greedy actions, 2 episodes" in text


def test_status_says_when_recorded_results_are_of_other_settings_and_the_run_is_gone(
        tmp_path):
    exp = tiny_experiment(tmp_path, methods=("gnn",), seeds=1, frames=256)
    assert not sweep(exp, tmp_path)[0].failed
    shutil.rmtree(SweepPaths.of(exp, tmp_path).runs)
    (state,) = sweep_status(exp, tmp_path)
    assert state.state == "done" and not state.detail
    longer = tiny_experiment(tmp_path, methods=("gnn",), seeds=1, frames=512)
    (state,) = sweep_status(longer, tmp_path)
    assert state.state == "pending" and "recorded results are of other settings" in state.detail
    assert "it trains again" in format_status(longer, [state], tmp_path)


def test_greedy_suites_need_suites_sampled_actions_and_a_boolean(tmp_path):
    with pytest.raises(UserError, match="greedy_suites .* needs suites"):
        tiny_experiment(tmp_path, overrides={"evaluation": {"greedy_suites": True}})
    (tmp_path / "mine.ltl").write_text("F a\n")
    with pytest.raises(UserError, match="deterministic = false"):
        tiny_experiment(tmp_path, overrides={"evaluation": {
            "suites": ["mine.ltl"], "greedy_suites": True, "deterministic": True}})
    with pytest.raises(UserError, match="evaluation.greedy_suites must be true or false"):
        tiny_experiment(tmp_path, overrides={"evaluation": {
            "suites": ["mine.ltl"], "greedy_suites": "yes"}})
    assert "greedy_suites" not in expand(tiny_experiment(tmp_path))[0].to_dict()["evaluation"]


def test_an_experiment_without_suites_records_its_trials_as_before(tmp_path):
    exp = tiny_experiment(tmp_path, seeds=1)
    assert "suites" not in expand(exp)[0].to_dict()["evaluation"]
    with pytest.raises(UserError, match="no formula file 'missing.ltl'"):
        tiny_experiment(tmp_path, overrides={"evaluation": {"suites": ["missing.ltl"]}})
    (tmp_path / "bad.ltl").write_text("F a\nF (a &\n")
    with pytest.raises(UserError, match="bad.ltl:2"):
        tiny_experiment(tmp_path, overrides={"evaluation": {"suites": ["bad.ltl"]}})


def test_evaluate_record_adds_a_suite_beside_a_trial_s_results_and_the_report_sets_the_published_figures_beside_it(  # noqa: E501
        tmp_path, capsys):
    from ltlrl.cli import main
    from ltlrl.experiments.report import ReportBuilder
    from ltlrl.experiments.sweep import SweepPaths, trial_state
    (tmp_path / "suites").mkdir()
    (tmp_path / "suites" / "mine.ltl").write_text("F a\n")
    exp = tiny_experiment(tmp_path, methods=("gnn",), seeds=1, frames=256,
                          overrides={"evaluation": {"suites": ["suites/mine.ltl"]}})
    assert not sweep(exp, tmp_path)[0].failed
    trial = expand(exp)[0]
    results, run = tmp_path / "results" / "tiny", tmp_path / "runs" / "tiny" / trial.name
    other = tmp_path / "other.ltl"
    other.write_text("# not in the experiment\nF (a & F b)\nG F b\n")

    args = ["evaluate", str(run), "--formulas", str(other), "--episodes", "2"]
    assert main(args + ["--record", str(results)]) == 2          # no --seed: refused
    assert "--seed" in capsys.readouterr().err
    assert main(args + ["--seed", "7", "--record", str(tmp_path)]) == 2   # not a trial folder
    assert "not a trial's results folder" in capsys.readouterr().err
    assert not (results / trial.name / "suite-other-train.json").exists()

    assert main(args + ["--seed", "7", "--record", str(results)]) == 0
    record = json.loads((results / trial.name / "suite-other-train.json").read_text())
    sweeps = json.loads((results / trial.name / "suite-mine-train.json").read_text())
    assert record.keys() == sweeps.keys()
    assert record["formulas"][0].keys() == sweeps["formulas"][0].keys()
    assert (record["suite"], record["seed"], record["episodes"], record["deterministic"]) == \
        ("other", 7, 2, False)
    assert [(f["line"], f["formula"]) for f in record["formulas"]] == \
        [(2, "F (a & F b)"), (3, "G F b")]
    assert trial_state(trial, SweepPaths.of(exp, tmp_path)).state == "done"   # record kept

    reference = tmp_path / "reference"
    reference.mkdir()
    (reference / "deepltl-benchmark.csv").write_text(
        "env,horizon,formula,method,seeds,metric,mean,sd,mean_steps\n"
        "letterworld,finite,F (a & F b),DeepLTL,5,success_rate,0.9,0.2,10.5\n"
        "letterworld,infinite,G F b,DeepLTL,5,accepting_visits,12.5,1.0,\n"
        "zones,finite,F (a & F b),GCRL-LTL,5,success_rate,0.1,0.0,3\n")   # another world's
    text = ReportBuilder(results, reference_dir=reference).build(
        tmp_path / "img", tmp_path, draw=False).markdown
    table = text.split("Suite `other`")[1].split("Suite `")[0]
    assert "| DeepLTL, published (5) |" in table and "GCRL-LTL" not in table
    assert "published: the figures that come with DeepLTL's code" in table
    row = table.split("| 2 | `F (a & F b)` | success |")[1].split("\n")[0]
    assert row.split("|")[-2].strip() == "0.90 ± 0.19"      # 2.132 * 0.2 / sqrt(5)
    means = {line.split("|")[2].strip() + " " + line.split("|")[3].strip():
             line.split("|")[-2].strip() for line in table.splitlines()
             if line.startswith("| | mean over")}
    assert means["mean over the finite formulas success"] == "0.90"
    assert means["mean over the finite formulas steps to success"] == "10.50"
    assert means["mean over the infinite formulas visits"] == "12.50"
    mine = text.split("Suite `mine`")[1].split("Suite `")[0]
    assert "published" not in mine                     # no published figure for its formula
