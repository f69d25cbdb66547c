"""A tiny sweep on a real local Ray (started once for this module: 2 CPUs, no dashboard)."""

import json

import pytest
from sweep_fixtures import log_updates, tiny_experiment

from ltlrl.experiments.files import expand
from ltlrl.experiments.sweep import RayExecutor, run_sweep, sweep_status

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
    yield
    ray.shutdown()


def assert_lines_in_causal_order(lines: list[str], cpus: int) -> None:
    """Each trial starts before it is done, and no more trials run at once than there are CPUs."""
    running: set[str] = set()
    for line in lines:
        kind, name = line.split()[:2]
        if kind == "start":
            running.add(name)
            assert len(running) <= cpus, f"{line!r} with {sorted(running)} running: {lines}"
        elif kind == "done":
            assert name in running, f"{line!r} before its start: {lines}"
            running.discard(name)


def test_two_methods_two_seeds_on_ray_with_pretraining_dependencies(tmp_path, local_ray):
    exp = tiny_experiment(tmp_path, methods=("gnn-pre", "myopic"), frames=512,
                          overrides={"pretraining": {"per_seed": False}})   # one module, 2 seeds
    lines = []
    summary = run_sweep(exp, RayExecutor(), root=tmp_path, progress=False, write=lines.append)
    names = [t.name for t in expand(exp)]
    assert sorted(summary.finished) == sorted(names) and not summary.failed
    assert ray.is_initialized()            # the sweep joined the running Ray and left it up
    results, runs = tmp_path / "results" / "tiny", tmp_path / "runs" / "tiny"
    for trial in expand(exp):
        record = json.loads((results / trial.name / "trial.json").read_text())
        assert record["threads"] == 1 and record["frames"] == trial.frames
        assert log_updates(results / trial.name / "log.csv") == [1, 2]
    assert len(names) == 5
    assert_lines_in_causal_order(lines, cpus=2)
    for seed in (1, 2):   # each gnn-pre trial received the pretraining's final module
        pre, dep = "bootcamp-avoidance-gnn-s1", f"letterworld-avoidance-gnn-pre-s{seed}"
        assert (runs / dep / "pretrained_ltl_module.pt").read_bytes() == \
            (runs / pre / "ltl_module.pt").read_bytes()

    bad = "\n[overrides.myopic]\nenv_options = { bogus_option = 1 }\n"
    failing = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, extra=bad, name="bad")
    summary = run_sweep(failing, RayExecutor(), root=tmp_path, progress=False,
                        write=lines.append)
    assert "bogus_option" in summary.failed["letterworld-avoidance-myopic-s1"]
    assert [s.state for s in sweep_status(failing, tmp_path)] == ["failed"]


@pytest.mark.slow
def test_sigterm_stops_a_ray_sweep_and_its_workers(tmp_path):
    """``kill`` (SIGTERM) on the sweep's driver: it shuts its local Ray down, no trial worker is
    left behind, it exits 143 saying how to resume, and the trial is partial, not failed."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=10**7)
    root = Path(__file__).resolve().parents[1]
    proc = subprocess.Popen(
        [sys.executable, "-m", "ltlrl.cli", "sweep", str(tmp_path / "tiny.toml"), "--root",
         str(tmp_path), "--cpus", "1", "--no-progress"],
        env={**os.environ, "PYTHONPATH": str(root)}, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)
    checkpoint = tmp_path / "runs" / "tiny" / "letterworld-avoidance-myopic-s1" / "checkpoint.pt"
    deadline = time.monotonic() + 300
    while not checkpoint.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert "ltlrl sweep: terminated; run the same command again" in err
    workers = subprocess.run(["pgrep", "-f", "ray::letterworld-avoidance-myopic-s1"],
                             capture_output=True, text=True)
    assert workers.stdout.strip() == ""
    exp = tiny_experiment(tmp_path, methods=("myopic",), seeds=1, frames=10**7)
    assert [s.state for s in sweep_status(exp, tmp_path)] == ["partial"]
