"""The ``ltl`` command line: every sub-command, error handling and the installed script."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import pytest

import ltlcore
from ltlcore import tasks
from ltlcore.cli import ascii_tree, main, parse_step, parse_trace
from ltlcore.parser import parse
from ltlcore.semantics import evaluate


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_parse_shows_measures(capsys):
    code, out, _ = run(capsys, "parse", "F(a & F b) & G !c")
    assert code == 0
    f = parse("F(a & F b) & G !c")
    assert parse(out.splitlines()[0].split(": ", 1)[1]) is f
    assert f"size: {f.size}" in out and "atoms: a, b, c" in out and "temporal depth: 2" in out


def test_simplify_prints_an_equivalent_formula(capsys):
    text = "F(a & F b) | (a & !a)"
    code, out, _ = run(capsys, "simplify", text)
    assert code == 0
    g, f = parse(out.strip()), parse(text)
    rng = random.Random(0)
    for _ in range(50):
        word = [frozenset(x for x in "ab" if rng.random() < 0.5) for _ in range(4)]
        assert evaluate(f, word[:2], word[2:]) == evaluate(g, word[:2], word[2:])
    assert run(capsys, "simplify", "--finite", "a")[1].strip() == "a"


def test_progress_prints_each_step(capsys):
    code, out, _ = run(capsys, "progress", "F(a & F b) & G !c", "a", "-", "", "b")
    assert code == 0
    lines = out.splitlines()
    assert len(lines) == 5
    f = parse("F(a & F b) & G !c")
    expected = [f]
    for step in ({"a"}, set(), set(), {"b"}):
        expected.append(ltlcore.progress(expected[-1], step))
    shown = [parse(line.split("  ")[-1].strip()) for line in lines]
    assert shown == expected
    assert "{a}" in lines[1] and "{b}" in lines[4]
    assert expected[-1] is parse("G !c")


def test_progress_to_true(capsys):
    code, out, _ = run(capsys, "progress", "!a U b", "b,c")
    assert code == 0 and out.splitlines()[-1].split()[-1] in ("1", "true")


@pytest.mark.parametrize(
    "formula, prefix, loop, expected",
    [("F(a & F b)", "a;", "b", "true"), ("F(a & F b)", "b", "a;-", "false"),
     ("G F a", None, "a;-", "true"), ("!a U b", "a", "b", "false")],
)
def test_eval_lasso(capsys, formula, prefix, loop, expected):
    argv = ["eval", formula, "--loop", loop] + (["--prefix", prefix] if prefix else [])
    code, out, _ = run(capsys, *argv)
    assert code == 0 and out.strip() == expected


def test_eval_finite(capsys):
    assert run(capsys, "eval", "F(a & F b)", "--finite", "--trace", "a;b")[1].strip() == "true"
    assert run(capsys, "eval", "F(a & F b)", "--finite", "--trace", "b;a")[1].strip() == "false"


def test_trace_syntax():
    assert parse_trace("a;b,c;-;") == [{"a"}, {"b", "c"}, set(), set()]
    assert parse_step(" a , b ") == {"a", "b"}
    with pytest.raises(ValueError, match="empty atom"):
        parse_step("a,,b")


def test_tree_ascii(capsys):
    code, out, _ = run(capsys, "tree", "!a U (b & (!c U d))")
    assert code == 0
    assert out.splitlines() == [
        "U", "├── !", "│   └── a", "└── &", "    ├── b", "    └── U",
        "        ├── !", "        │   └── c", "        └── d",
    ]


def test_tree_of_a_deep_formula_does_not_recurse():
    f = parse("a")
    for _ in range(3000):
        f = ltlcore.Next(f)
    assert len(ascii_tree(f).splitlines()) == 3001


def test_tree_image(capsys, tmp_path):
    pytest.importorskip("networkx")
    pytest.importorskip("matplotlib")
    target = tmp_path / "tree.png"
    code, out, err = run(capsys, "tree", "F(a & F b)", "--out", str(target))
    assert code == 0, err
    assert target.stat().st_size > 0


def test_tree_image_without_dependencies_exits_1(capsys, tmp_path, monkeypatch):
    graph = pytest.importorskip("ltlcore.graph")

    def missing(*_args, **_kwargs):
        raise ImportError("this function needs networkx: pip install networkx")

    monkeypatch.setattr(graph, "draw", missing)
    code, out, err = run(capsys, "tree", "F a", "--out", str(tmp_path / "t.png"))
    assert code == 2 and "networkx" in err and "Traceback" not in err
    assert out.startswith("F\n")  # the text tree is still printed


def test_sample_is_seeded(capsys):
    code, out, _ = run(capsys, "sample", "avoidance", "-n", "5", "--seed", "3")
    assert code == 0
    lines = out.splitlines()
    rng = random.Random(3)
    sampler = tasks.preset("avoidance")
    assert [parse(x) for x in lines] == [sampler(rng) for _ in range(5)]
    assert run(capsys, "sample", "avoidance", "-n", "5", "--seed", "3")[1] == out


def test_sample_custom_propositions(capsys):
    colours = "jet,white,R,W"  # R and W are also operators: the printer must quote them
    code, out, _ = run(capsys, "sample", "zones-avoidance", "-n", "20", "--propositions", colours)
    assert code == 0
    assert set().union(*(parse(x).atoms for x in out.splitlines())) == set(colours.split(","))


def test_count(capsys):
    code, out, _ = run(capsys, "count")
    assert code == 0
    for name in tasks.preset_names():
        assert name in out
    code, out, _ = run(capsys, "count", "avoidance")
    assert code == 0 and str(tasks.preset("avoidance").count()) in out
    assert len(out.splitlines()) == 2


@pytest.mark.parametrize(
    "argv, fragment",
    [(["parse", "F(a &"], "line 1, column"),
     (["sample", "nope"], "valid: partially-ordered"),
     (["eval", "a"], "--loop"),
     (["eval", "a", "--trace", "a"], "--finite"),
     (["progress", "a", "a,,b"], "empty atom"),
     (["sample", "avoidance", "--propositions", "a,b"], "only 2"),
     (["sample", "avoidance", "-n", "-1"], "-n"),
     (["count", "nope"], "unknown task preset")],
)
def test_bad_input_exits_2_with_a_message(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert fragment in err
    assert "Traceback" not in err and err.startswith("ltl: error:")


def test_parse_error_shows_caret(capsys):
    code, _, err = run(capsys, "parse", "F(a &")
    assert code == 2 and "^" in err and len(err.splitlines()) <= 4


def test_argparse_usage_errors_exit_2(capsys):
    assert run(capsys)[0] == 2
    assert run(capsys, "frobnicate")[0] == 2
    assert run(capsys, "sample", "avoidance", "-n", "x")[0] == 2


def test_installed_script():
    script = Path(sys.executable).parent / "ltl"
    if not script.exists():
        pytest.skip(f"no installed ltl script next to {sys.executable}")
    ok = subprocess.run([str(script), "progress", "F(a & F b)", "a", "b"],
                        capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and ok.stdout.splitlines()[-1].split()[-1] in ("1", "true")
    bad = subprocess.run([str(script), "parse", "a U"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "column" in bad.stderr
    piped = subprocess.run([str(script), "parse", "-"], input="G F a\n",
                           capture_output=True, text=True, timeout=60)
    assert piped.returncode == 0 and "size: 3" in piped.stdout


# --------------------------------------------------------------------------- automata commands
def _run_cli(argv):
    import contextlib
    import io

    from ltlcore.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def test_cli_dfa_formats():
    code, out, _ = _run_cli(["dfa", "F(a & F b)"])
    assert code == 0 and "3 states" in out and "*2: 1" in out
    code, out, _ = _run_cli(["dfa", "F a", "--finite", "--hoa"])
    assert code == 0 and out.startswith("HOA: v1") and "LTLf DFA" in out
    code, out, _ = _run_cli(["dfa", "F a", "--dot"])
    assert code == 0 and out.startswith("digraph")
    code, out, _ = _run_cli(["dfa", "F a", "--rm"])
    assert code == 0 and "ConstantRewardFunction(1)" in out


def test_cli_buchi_sat_equiv():
    code, out, _ = _run_cli(["buchi", "G F a", "--hoa"])
    assert code == 0 and "Acceptance: 1 Inf(0)" in out
    code, out, _ = _run_cli(["sat", "G a & F !a"])
    assert (code, out) == (1, "unsatisfiable\n")
    code, out, _ = _run_cli(["sat", "a U b"])
    assert code == 0 and out.splitlines() == ["satisfiable", "prefix: b", "loop: -"]
    code, out, _ = _run_cli(["equiv", "G F a", "F G a"])
    assert code == 1 and out.startswith("not equivalent: the first formula is true")
    code, out, _ = _run_cli(["equiv", "X a", "X[!] a", "--finite"])
    assert code == 1 and out.splitlines()[-1] == "trace: -"
    assert _run_cli(["equiv", "a W b", "(a U b) | G a"]) == (0, "equivalent\n", "")
    assert _run_cli(["sat", "X a", "--finite"])[0] == 0
    assert _run_cli(["sat", "a & !a", "--finite"])[0] == 1


def test_cli_ldba_table_hoa_and_dot():
    code, out, _ = _run_cli(["ldba", "F G a", "--letters", "one-hot"])
    lines = out.splitlines()
    assert code == 0 and lines[0].startswith("LDBA (breakpoint) of FG a: 4 states, 1 ε-jumps")
    assert any(line.strip().startswith("ε -> ") for line in lines)
    assert any(line.startswith("*") and "(rejecting sink)" in line for line in lines)
    code, out, _ = _run_cli(["ldba", "G F a & G F b & G !c", "--hoa"])
    assert code == 0 and out.startswith("HOA: v1") and "deterministic" in out
    code, out, _ = _run_cli(["ldba", "F G a", "--dot"])
    assert code == 0 and out.startswith("digraph") and "style=dashed" in out


def test_cli_reach_avoid_exit_codes_and_state():
    code, out, _ = _run_cli(["reach-avoid", "G F a & G F b & G !c", "--letters", "one-hot"])
    assert code == 0 and out.splitlines()[1].startswith("1. ") and "avoid {c}" in out
    code, out, _ = _run_cli(["reach-avoid", "G a & F !a"])
    assert code == 1 and "no reach-avoid sequence" in out
    code, out, _ = _run_cli(["reach-avoid", "F G a", "--state", "2"])
    assert code == 0 and out.startswith("state 2: G a")


@pytest.mark.parametrize("argv, message", [
    (["reach-avoid", "F G a", "--state", "9"], "--state 9: the LDBA has states 0..3"),
    (["reach-avoid", "G(a -> F b)", "--max-sequences", "1"], "raise --max-sequences"),
    (["ldba", "G F (a & (!b U c))", "--max-states", "2"], "raise --max-states"),
    (["ldba", "F a", "--letters", "two-hot"], "invalid choice"),
    (["progress", "F(a & F b)", "a b"], "separate a step's atoms with commas"),
    (["eval", "F a", "--loop", "a b"], "separate a step's atoms with commas"),
    (["rand", "--atoms", "a", "-n", "50", "--size", "1"], "--allow-trivial, --allow-duplicates"),
    (["rand", "--atoms", "a", "--size", "0"], "--size must be an int >= 1 or a range lo..hi"),
])
def test_cli_errors_name_flags(argv, message):
    code, out, err = _run_cli(argv)
    assert code == 2 and message in err and "Traceback" not in err, err
    assert "max_states" not in err and "allow_trivial" not in err and "unique=" not in err


def test_progress_accepts_a_quoted_atom_with_a_space():
    code, out, _ = _run_cli(["progress", '"a b" U c', "a b", "c"])
    assert code == 0 and out.splitlines()[-1].endswith("1")


def test_cli_rand():
    code, out, _ = _run_cli(["rand", "--atoms", "a,b,c", "-n", "4", "--seed", "1"])
    again = _run_cli(["rand", "--atoms", "a,b,c", "-n", "4", "--seed", "1"])[1]
    assert code == 0 and len(out.splitlines()) == 4 and out == again


@pytest.mark.parametrize("argv, message", [
    (["dfa", "F a", "--max-states", "1"], "more than 1 states"),
    (["sat", "G(a"], "cannot parse formula"),
    (["rand", "--atoms", "a", "-n", "3", "--size", "1"], "only 1 of 3"),
    (["rand", "--atoms", "a", "--weights", "U"], "OP=WEIGHT"),
    (["rand", "--atoms", "a", "--size", "x..y"], "5..15"),
])
def test_cli_automata_bad_input(argv, message):
    code, out, err = _run_cli(argv)
    assert code == 2 and message in err and "Traceback" not in err
    if argv[0] != "sat":
        assert len(err.strip().splitlines()) == 1
