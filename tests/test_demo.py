"""The README's main job, end to end, on a tiny budget."""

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
