"""``ltlrl report`` on a fixture of committed results: curve table, Table 1, doc section."""

import csv
import json
import shutil
from pathlib import Path

import pytest

from ltlrl.cli import main
from ltlrl.experiments.report import ReportBuilder, interpolate, replace_section

REFERENCE = Path(__file__).resolve().parents[1] / "results" / "reference"
CURVE = {"gnn": ((0.1, 0.4), (0.2, 0.5), (0.3, 0.6)),
         "myopic": ((0.3, 0.3), (0.3, 0.3), (0.3, 0.3))}
EVALS = {"gnn": {"iid": [(0.9, 0.6), (1.0, 0.7), (0.8, 0.5)], "depth": [(0.5, 0.2)] * 3,
                 "conjuncts": [(0.5, 0.2)] * 3},
         "myopic": {"iid": [(0.7, 0.4)] * 3, "depth": [(0.6, 0.1), (0.4, 0.1), (0.5, 0.1)]}}


def write_fixture(root: Path) -> Path:
    """results/fix: 3 seeds of gnn and myopic, logs at 1,000 and 2,000 frames, evaluations."""
    folder = root / "results" / "fix"
    for method, values in CURVE.items():
        for seed, (early, late) in enumerate(values, start=1):
            run = folder / f"letterworld-avoidance-{method}-s{seed}"
            run.mkdir(parents=True)
            (run / "config.json").write_text(json.dumps(
                {"env": "letterworld", "tasks": "avoidance", "method": method, "seed": seed}))
            with open(run / "log.csv", "w", newline="") as handle:
                writer = csv.writer(handle)
                writer.writerow(["update", "frames", "discounted_return_mean", "return_mean"])
                writer.writerow([1, 1000, early, early])
                writer.writerow([2, 2000, late, late])
            for split, outcomes in EVALS[method].items():
                reward, disc = outcomes[seed - 1]
                (run / f"eval-{split}-train.json").write_text(json.dumps(
                    {"tasks": split, "maps": "train", "total_reward": reward,
                     "discounted_return": disc}))
    (folder / "experiment.json").write_text(json.dumps({
        "name": "fix", "env": "letterworld", "methods": ["gnn", "myopic"],
        "source": "experiments/fix.toml", "scale": None, "evaluation": {"episodes": 100},
        "report": {"at": [0.001, 0.002], "smoothing": 1}}))
    ref = root / "results" / "reference"
    ref.mkdir()
    shutil.copy(REFERENCE / "ltl2action-table1.csv", ref)
    (ref / "ltl2action-learning-curves.csv").write_text(
        "figure,env,tasks,method,frames_millions,discounted_return\n"
        "fig3,letterworld,avoidance,gnn,0.001,0.15\nfig3,letterworld,avoidance,gnn,0.002,0.25\n"
        "fig4,letterworld,avoidance,gnn,0.001,0.99\n")
    return folder


def add_pretraining(folder: Path, tasks: str, rows: str) -> None:
    """A GNN LTLBootcamp trial (seed 1) on ``tasks`` with the log ``rows`` in ``folder``."""
    run = folder / f"bootcamp-{tasks}-gnn-s1"
    run.mkdir()
    (run / "config.json").write_text(json.dumps(
        {"env": "bootcamp", "tasks": tasks, "method": "gnn", "seed": 1}))
    (run / "log.csv").write_text("update,frames,discounted_return_mean,return_mean\n" + rows)


CURVE_TABLE = """\
| method | seeds | @0.001M | @0.002M |
|---|---:|---:|---:|
| GNN_prog (`gnn`), ours | 3 | 0.20 ± 0.17 | 0.50 ± 0.17 |
| GNN_prog (`gnn`), paper | 30 | 0.15 | 0.25 |
| Myopic (`myopic`), ours | 3 | 0.30 ± 0.00 | 0.30 ± 0.00 |"""

TABLE1 = """\
Evaluated on the training map:

| method | seeds | I.I.D. | ↑Depth | ↑Conjuncts |
|---|---:|---:|---:|---:|
| **(a) Avoidance Tasks** | | | | |
| GNN_prog (`gnn`), ours | 3 | 0.90 ± 0.17 (0.60 ± 0.17) | 0.50 ± 0.00 (0.20 ± 0.00) | 0.50 ± 0.00 (0.20 ± 0.00) |
| GNN_prog (`gnn`), paper | 30 | 0.98 (0.66) | 0.98 (0.33) | 0.57 (0.14) |
| Myopic (`myopic`), ours | 3 | 0.70 ± 0.00 (0.40 ± 0.00) | 0.50 ± 0.17 (0.10 ± 0.00) | – |
| Myopic (`myopic`), paper | 30 | 0.88 (0.50) | 0.71 (0.07) | 0.58 (0.11) |"""


def test_report_tables_from_a_fixture_of_results(tmp_path):
    builder = ReportBuilder(write_fixture(tmp_path))
    groups = builder.panels()[("letterworld", "avoidance")]
    assert list(groups) == ["gnn", "myopic"] and all(len(v) == 3 for v in groups.values())
    assert builder.curve_table("letterworld", "avoidance", groups) == CURVE_TABLE
    assert builder.table1() == TABLE1


def test_a_cell_that_some_seeds_do_not_reach_says_how_many_do(tmp_path):
    folder = write_fixture(tmp_path)
    log = folder / "letterworld-avoidance-gnn-s3" / "log.csv"
    log.write_text("\n".join(log.read_text().splitlines()[:2]) + "\n")   # seed 3 stops at 1,000
    builder = ReportBuilder(folder)
    table = builder.curve_table("letterworld", "avoidance",
                                builder.panels()[("letterworld", "avoidance")])
    assert "| GNN_prog (`gnn`), ours | 3 | 0.20 ± 0.17 | 0.45 ± 0.32 (n=2) |" in table
    assert "| Myopic (`myopic`), ours | 3 | 0.30 ± 0.00 | 0.30 ± 0.00 |" in table


def test_ltlrl_report_writes_report_figure_and_doc_section(tmp_path, capsys):
    folder = write_fixture(tmp_path)
    doc = tmp_path / "docs" / "results.md"
    doc.parent.mkdir()
    doc.write_text("# Results\n\nintro\n\n<!-- report:fix -->\nold\n<!-- /report:fix -->\n\nend\n")
    assert main(["report", str(folder), "--doc", str(doc), "--quiet"]) == 0
    assert "wrote" in capsys.readouterr().out
    report = (folder / "report.md").read_text()
    assert CURVE_TABLE in report and TABLE1 in report
    assert "![letterworld avoidance](fix-letterworld-avoidance.png)" in report
    assert (folder / "fix-letterworld-avoidance.png").stat().st_size > 1000
    text = doc.read_text()
    assert text.startswith("# Results\n\nintro\n\n<!-- report:fix -->\n### fix") and \
        text.endswith("<!-- /report:fix -->\n\nend\n") and "old" not in text
    assert "](../results/fix/fix-letterworld-avoidance.png)" in text
    assert "`ltlrl sweep experiments/fix.toml`, then `ltlrl report" in text
    main(["report", str(folder), "--doc", str(doc), "--quiet"])
    assert doc.read_text() == text                                  # rebuilt, not appended


def test_a_report_with_the_trials_still_training_goes_to_runs_not_to_results(tmp_path, capsys):
    folder = write_fixture(tmp_path)
    runs = tmp_path / "runs" / "fix"
    shutil.copytree(folder / "letterworld-avoidance-gnn-s1", runs / "letterworld-avoidance-gnn-s1")
    training = runs / "letterworld-avoidance-gnn-s4"     # a fourth seed, half-way
    shutil.copytree(folder / "letterworld-avoidance-gnn-s3", training)
    for stale in training.glob("eval-*.json"):
        stale.unlink()
    before = sorted(p.name for p in folder.iterdir())
    assert main(["report", str(folder), "--training", "--quiet"]) == 0
    report = (runs / "report.md").read_text()
    assert "| GNN_prog (`gnn`), ours | 4 (1 training) | 0.23 ± 0.11 | 0.53 ± 0.11 |" in report
    assert "| Myopic (`myopic`), ours | 3 |" in report                  # no myopic run training
    assert (runs / "fix-letterworld-avoidance.png").is_file()
    assert sorted(p.name for p in folder.iterdir()) == before       # results/ untouched
    assert main(["report", str(folder), "--training", "--doc", str(tmp_path / "d.md")]) == 2
    assert "not for a document" in capsys.readouterr().err
    shutil.rmtree(tmp_path / "runs")
    assert main(["report", str(folder), "--training"]) == 2
    assert "no runs folder" in capsys.readouterr().err


def test_report_errors_and_helpers(tmp_path, capsys):
    assert main(["report", str(tmp_path / "none")]) == 2
    assert "no results folder" in capsys.readouterr().err
    assert main(["report", str(tmp_path)]) == 2
    assert "holds no trial results" in capsys.readouterr().err
    assert interpolate([(0, 0.0), (2, 1.0)], 1.5) == pytest.approx(0.75)
    assert interpolate([(1, 0.5), (2, 1.0)], 3) != interpolate([(1, 0.5), (2, 1.0)], 3)  # NaN
    doc = tmp_path / "d.md"
    replace_section(doc, "x", "body")
    replace_section(doc, "x", "new body")
    assert doc.read_text() == "<!-- x -->\nnew body\n<!-- /x -->\n"


def test_a_pretraining_panel_is_read_at_the_reference_points_and_where_it_ended(tmp_path):
    """LTLBootcamp has no points of its own in the experiment: its table takes the figure's
    points and the frames at which the pretraining stopped (0.003M here)."""
    folder = write_fixture(tmp_path)
    add_pretraining(folder, "avoidance", "1,1000,0.1,0.1\n2,3000,0.7,0.7\n")
    with open(tmp_path / "results" / "reference" / "ltl2action-learning-curves.csv", "a") as f:
        f.write("fig7,bootcamp,avoidance,gnn,0.001,0.5\nfig7,bootcamp,avoidance,gnn,0.01,0.8\n")
    builder = ReportBuilder(folder)
    groups = builder.panels()[("bootcamp", "avoidance")]
    head, _, ours, paper = builder.curve_table("bootcamp", "avoidance", groups).splitlines()
    assert head == "| method | seeds | @0.001M | @0.003M |"
    assert ours == "| GNN_prog (`gnn`), ours | 1 | 0.10 | 0.70 |"
    assert paper.startswith("| GNN_prog (`gnn`), paper | 30 | 0.50 | 0.57 |")


def test_a_panel_without_a_reference_curve_names_no_reference_source(tmp_path):
    """A pretraining on tasks the authors drew no curve of: its panel says so, while the
    panel with a curve names the figure its points come from."""
    folder = write_fixture(tmp_path)
    add_pretraining(folder, "zones-avoidance", "1,1000,0.1,0.1\n")
    markdown = ReportBuilder(folder).build(tmp_path, tmp_path, draw=False).markdown
    lines = [line for line in markdown.splitlines() if "reference:" in line]
    assert len(lines) == 2
    assert "reference: ltl2action-learning-curves.csv, fig3" in lines[0]
    assert "reference: none (no curve of the authors' matches these trials)" in lines[1]


def test_a_total_reward_report_draws_no_discounted_reference_curve(tmp_path):
    folder = write_fixture(tmp_path)
    meta = json.loads((folder / "experiment.json").read_text())
    meta["report"]["metric"] = "return_mean"
    (folder / "experiment.json").write_text(json.dumps(meta))
    builder = ReportBuilder(folder)
    assert builder.reference("letterworld", "avoidance", "gnn") == []
    text = builder.build(tmp_path / "img", tmp_path, draw=False).markdown
    assert "paper | 30 | 0.15" not in text and "none (no curve of the authors' matches" in text
    meta["report"]["points"] = {"gnn": [[0.001, 0.5]]}     # the file's own points still count
    (folder / "experiment.json").write_text(json.dumps(meta))
    assert ReportBuilder(folder).reference("letterworld", "avoidance", "gnn") == [(0.001, 0.5)]
