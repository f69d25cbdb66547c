"""Adopting finished runs into a sweep (``ltlrl sweep --adopt``): only runs of the very same
settings, each trained no further than its trial, and never trained twice."""

import json
import os
import shutil

import pytest
from sweep_fixtures import log_updates, tiny_experiment

from ltlrl.experiments.files import expand
from ltlrl.experiments.sweep import LocalExecutor, run_sweep


def sweep(experiment, root, adopt=()):
    lines = []
    summary = run_sweep(experiment, LocalExecutor(), root=root, progress=False,
                        write=lines.append, adopt=adopt)
    return summary, lines


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    """The runs of a finished tiny sweep: a pretraining, its gnn-pre trial and a myopic one."""
    tmp = tmp_path_factory.mktemp("source")
    sweep(tiny_experiment(tmp, methods=("gnn-pre", "myopic"), seeds=1, frames=512), tmp)
    return tmp / "runs" / "tiny"


def test_finished_runs_of_the_same_settings_are_adopted_not_trained_again(tmp_path, source):
    other = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), seeds=1, frames=512,
                            name="other")
    summary, lines = sweep(other, tmp_path / "b", adopt=[source])
    names = [t.name for t in expand(other)]
    assert summary.finished == names and not summary.failed
    assert sum(line.startswith("adopted ") for line in lines) == 3
    assert not any(line.startswith("start") for line in lines)      # nothing trained
    results = tmp_path / "b" / "results" / "other"
    for name in names:
        record = json.loads((results / name / "trial.json").read_text())
        assert record["adopted_from"] == os.path.relpath((source / name).resolve(),
                                                         (tmp_path / "b").resolve())
        assert (results / name / "log.csv").read_text() == (source / name / "log.csv").read_text()


def test_a_shorter_run_resumes_to_the_trial_even_a_pre_run_from_the_same_module(tmp_path,
                                                                               source):
    longer = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), seeds=1, frames=768,
                             name="longer")
    summary, lines = sweep(longer, tmp_path / "b", adopt=[source])
    assert not summary.failed
    adopted = {line.split(" as ")[1] for line in lines if line.startswith("adopted ")}
    assert adopted == {"bootcamp-avoidance-gnn-s1", "letterworld-avoidance-myopic-s1",
                       "letterworld-avoidance-gnn-pre-s1"}
    results = tmp_path / "b" / "results" / "longer"
    for name in ("letterworld-avoidance-myopic-s1", "letterworld-avoidance-gnn-pre-s1"):
        assert log_updates(results / name / "log.csv") == [1, 2, 3]   # 1-2 adopted, 3 trained
        assert json.loads((results / name / "trial.json").read_text())["resumed_from"] == 512


def test_a_pre_run_waits_for_its_pretraining_and_must_share_its_module(tmp_path, source):
    other = tiny_experiment(tmp_path, methods=("gnn-pre",), seeds=1, frames=512, name="o",
                            overrides={"pretraining": {"frames": 768}})
    summary, lines = sweep(other, tmp_path / "b", adopt=[source])
    assert not summary.failed
    assert any("not adopting letterworld-avoidance-gnn-pre-s1 yet: its pretraining "
               "bootcamp-avoidance-gnn-s1 is not trained" in line for line in lines)
    adopted = [line for line in lines if line.startswith("adopted ")]
    assert adopted == [f"adopted {source / 'bootcamp-avoidance-gnn-s1'} as "
                       "bootcamp-avoidance-gnn-s1"]           # then resumed to 768 frames
    runs = tmp_path / "b" / "runs" / "o"
    module = (runs / "bootcamp-avoidance-gnn-s1" / "ltl_module.pt").read_bytes()
    assert (runs / "letterworld-avoidance-gnn-pre-s1" / "pretrained_ltl_module.pt"
            ).read_bytes() == module
    # a sweep whose 768-frame pretraining is done refuses the run of the 512-frame module
    shutil.copytree(runs / "bootcamp-avoidance-gnn-s1",
                    tmp_path / "c" / "runs" / "o" / "bootcamp-avoidance-gnn-s1")
    _, lines = sweep(other, tmp_path / "c", adopt=[source])
    assert any("gnn-pre-s1: did not start from the module of the sweep's bootcamp-avoidance-"
               "gnn-s1" in line for line in lines)
    assert not any(line.startswith("adopted ") for line in lines)


def test_a_pre_run_is_adopted_with_a_pretraining_that_ended_past_its_frames(tmp_path):
    """Training stops at the first whole update past the frames asked (600 -> 768 here)."""
    overrides = {"pretraining": {"frames": 600}}
    first = tiny_experiment(tmp_path, methods=("gnn-pre",), seeds=1, frames=512, name="p",
                            overrides=overrides)
    sweep(first, tmp_path / "a")
    again = tiny_experiment(tmp_path, methods=("gnn-pre",), seeds=1, frames=512, name="q",
                            overrides=overrides)
    summary, lines = sweep(again, tmp_path / "b", adopt=[tmp_path / "a" / "runs" / "p"])
    assert not summary.failed
    assert len([line for line in lines if line.startswith("adopted ")]) == 2
    assert not any(line.startswith("start") for line in lines)


def test_runs_of_other_settings_are_left_with_the_reason(tmp_path, source):
    changed = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=512, name="lr",
                              overrides={"ppo": {"lr": 0.002}})
    summary, lines = sweep(changed, tmp_path / "b", adopt=[source])
    assert not summary.failed and summary.finished == ["letterworld-avoidance-myopic-s1"]
    assert any("settings differ in ['ppo']" in line for line in lines)
    assert not any(line.startswith("adopted ") for line in lines)
    shorter = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=256, name="short")
    _, lines = sweep(shorter, tmp_path / "c", adopt=[source])
    assert any("more than the trial's 256" in line for line in lines)


def test_a_run_stopped_short_of_longer_frames_is_judged_by_what_it_trained(tmp_path, source):
    """A run resumed toward more frames and stopped before its first new update (its config
    asks for 1,024, its model and checkpoint hold 512) stands for a 512-frame trial; one whose
    checkpoint went on past its model.pt does not."""
    name = "letterworld-avoidance-myopic-s1"
    stopped = tmp_path / "stopped"
    shutil.copytree(source / name, stopped / name)
    config = json.loads((stopped / name / "config.json").read_text())
    (stopped / name / "config.json").write_text(json.dumps({**config, "frames": 1024}))
    trial = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=512, name="s")
    summary, lines = sweep(trial, tmp_path / "b", adopt=[stopped])
    assert summary.finished == [name] and f"adopted {stopped / name} as {name}" in lines
    assert not any(line.startswith("start") for line in lines)

    longer = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=768, name="l")
    sweep(longer, tmp_path / "c", adopt=[source])
    went_on = tmp_path / "c" / "runs" / "l"
    shutil.copyfile(source / name / "model.pt", went_on / name / "model.pt")   # 512 frames
    _, lines = sweep(trial, tmp_path / "d", adopt=[went_on])
    assert any("trained 768 frames, more than the trial's 512" in line for line in lines)
    assert not any(line.startswith("adopted ") for line in lines)


def test_recorded_results_of_the_same_trials_are_adopted_without_their_runs(tmp_path, source):
    """Another sweep's results/ (what a fresh clone has): the same trials' records and files
    are copied, nothing is trained; a *-pre trial's results are refused (its module cannot be
    checked), so it trains, after its pretraining (adopted from results) trains again."""
    recorded = source.parent.parent / "results" / "tiny"
    other = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), seeds=1, frames=512,
                            name="other")
    summary, lines = sweep(other, tmp_path / "b", adopt=[recorded])
    assert not summary.failed
    adopted = sorted(line.split(" as ")[1] for line in lines if line.startswith("adopted "))
    assert adopted == ["bootcamp-avoidance-gnn-s1", "letterworld-avoidance-myopic-s1"]
    assert any("gnn-pre-s1: the results of a *-pre trial come only with its run" in line
               for line in lines)
    started = [line.split()[1] for line in lines if line.startswith("start")]
    assert started == ["bootcamp-avoidance-gnn-s1", "letterworld-avoidance-gnn-pre-s1"]
    results = tmp_path / "b" / "results" / "other"
    myopic = "letterworld-avoidance-myopic-s1"
    record = json.loads((results / myopic / "trial.json").read_text())
    assert record["adopted_from"] == os.path.relpath((recorded / myopic).resolve(),
                                                     (tmp_path / "b").resolve())
    assert (results / myopic / "log.csv").read_text() == (recorded / myopic / "log.csv").read_text()
    assert not (tmp_path / "b" / "runs" / "other" / myopic).exists()    # no run came with it

    longer = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=768, name="longer")
    _, lines = sweep(longer, tmp_path / "c", adopt=[recorded])
    assert any(f"not adopting {recorded / myopic}: recorded for other settings" in line
               for line in lines)
    assert not any(line.startswith("adopted ") for line in lines)


def test_a_pretraining_offered_as_results_and_as_a_run_comes_with_its_run(tmp_path, source):
    """Both folders of another sweep, its results/ named first: the runs are adopted before
    the records, so the pretraining brings its module and nothing trains again."""
    recorded = source.parent.parent / "results" / "tiny"
    other = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), seeds=1, frames=512,
                            name="other")
    summary, lines = sweep(other, tmp_path / "b", adopt=[recorded, source])
    assert not summary.failed and sorted(summary.finished) == sorted(t.name for t in expand(other))
    adopted = {line.split(" as ")[0].split()[-1] for line in lines if line.startswith("adopted ")}
    assert adopted == {str(source / t.name) for t in expand(other)}
    assert not any(line.startswith("start") for line in lines)
    assert not any(line.startswith("not adopting") for line in lines)   # no noise either
