"""A tiny sweep on a real local Ray (started once for this module: 2 CPUs, no dashboard)."""

import json

import pytest
from sweep_fixtures import log_updates, tiny_experiment

from ltlrl.experiment import expand
from ltlrl.sweep import RayExecutor, run_sweep, sweep_status

ray = pytest.importorskip("ray")


@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"OMP_NUM_THREADS": "1"}})
    yield
    ray.shutdown()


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
