"""bench/findings.py: the verdict of one comparison between two sets of seed values."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

import findings  # noqa: E402
from findings import verdict, welch_ci  # noqa: E402


def test_welch_ci_uses_the_welch_satterthwaite_degrees_of_freedom():
    diff, half = welch_ci([1.0, 2.0, 3.0], [0.0, 0.0, 1.0])
    assert diff == pytest.approx(5 / 3)
    assert half == pytest.approx(2.353 * 2 / 3, abs=1e-3)   # df = 3.2 -> t(3), se = 2/3


@pytest.mark.parametrize("better, worse, word", [
    ([1.0, 2.0, 3.0], [0.0, 0.0, 1.0], "holds"),
    ([0.0, 0.0, 1.0], [1.0, 2.0, 3.0], "reversed"),
    ([0.0, 1.0, 2.0], [0.5, 1.0, 1.5], "not resolved"),
    ([1.0, 2.0], [0.0, 0.0, 1.0], "needs seeds (2 and 3; 3 each)"),
])
def test_a_finding_holds_only_when_the_difference_s_ci_lies_above_zero(better, worse, word):
    assert verdict(better, worse)[1] == word


def test_a_comparison_tied_to_a_results_folder_reads_only_its_trials(tmp_path, monkeypatch):
    for folder, value in (("fig5-calibrated", 0.4), ("fig5-local", 0.1)):
        for seed in (1, 2):
            run = tmp_path / folder / f"zones-avoidance-gnn-s{seed}"
            run.mkdir(parents=True)
            (run / "log.csv").write_text("frames,discounted_return_mean\n"
                                         f"4900000,{value}\n5000000,{value}\n")
    monkeypatch.setattr(findings, "RESULT_ROOT", tmp_path)
    assert findings.seed_values("zones", "avoidance", "gnn", 5.0, "discounted_return_mean",
                                "fig5-calibrated") == [0.4, 0.4]
    assert findings.seed_values("zones", "avoidance", "gnn", 5.0, "discounted_return_mean",
                                "fig5-local") == [0.1, 0.1]
