"""The README's main job, end to end, on a tiny budget; the README quotes what it writes."""

import json
import re
from pathlib import Path

import pytest

from ltlrl.cli import main


def test_demo_pretrains_trains_evaluates_and_plots(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--pretrain-frames", "8192", "--train-frames",
                 "2048", "--episodes", "4", "--no-progress"]) == 0
    text = capsys.readouterr().out
    for split in ("iid", "depth", "conjuncts"):
        assert f"{split} (avoidance tasks)" in text
    assert "GNN_prog^pre" in text and "random policy" in text
    assert (out / "pretrain" / "ltl_module.pt").is_file()
    assert (out / "gnn-pre" / "model.pt").is_file()
    assert (out / "curves.png").stat().st_size > 0
    written = (out / "results.md").read_text()  # the tables it printed, as it says
    blocks = re.findall(r"```\n(.*?)\n```", written, re.S)
    assert len(blocks) == 3 and all(block in text for block in blocks)
    rates = json.loads((out / "results.json").read_text())["success_rate"]
    assert set(rates) == {"iid", "depth", "conjuncts"}


def test_demo_replaces_its_own_output_but_not_other_folders(tmp_path, capsys):
    args = ["demo", "--pretrain-frames", "8192", "--train-frames", "2048", "--episodes", "2",
            "--no-progress"]
    out = tmp_path / "demo"
    assert main([*args, "--out", str(out)]) == 0
    assert main([*args, "--out", str(out)]) == 0
    assert "replacing the previous demo output" in capsys.readouterr().out
    other = tmp_path / "mine"
    other.mkdir()
    (other / "notes.txt").write_text("keep")
    assert main([*args, "--out", str(other)]) == 2
    assert "was not made by `ltlrl demo`" in capsys.readouterr().err
    assert (other / "notes.txt").read_text() == "keep"


ROOT = Path(__file__).resolve().parent.parent
COMMITTED = ROOT / "docs" / "demo" / "results.json"


def _readme_rates() -> list[int]:
    """The six success rates the README quotes, in its order (agent, random; iid, depth,
    conjuncts)."""
    text = " ".join((ROOT / "README.md").read_text().split())
    found = re.search(r"solved (\d+)% of i\.i\.d\. tasks \(random policy: (\d+)%\), (\d+)% of "
                      r"the deeper ones \((\d+)%\) and (\d+)% of the wider ones \((\d+)%\)", text)
    assert found is not None, "the README no longer quotes the demo's success rates"
    return [int(g) for g in found.groups()]


def test_the_readme_quotes_the_demo_tables_it_points_to():
    rates = json.loads(COMMITTED.read_text())["success_rate"]
    table = [round(100 * rates[split][row]) for split in ("iid", "depth", "conjuncts")
             for row in ("GNN_prog^pre", "random policy")]
    assert _readme_rates() == table


@pytest.mark.slow
def test_the_deterministic_demo_gives_the_committed_tables(tmp_path):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--no-progress"]) == 0
    assert json.loads((out / "results.json").read_text()) == json.loads(COMMITTED.read_text())
    assert (out / "results.md").read_text() == (ROOT / "docs" / "demo" / "results.md").read_text()
