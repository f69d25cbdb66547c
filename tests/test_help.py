"""Every sub-command's ``--help`` tells the user what each option does and its default, in
the user's terms: no internal module names, no help that contradicts its own flag."""

import argparse
import importlib.util
import re

import pytest

from ltlrl.cli import build_parser, main

PARSER = build_parser()
SUBPARSERS = next(a for a in PARSER._actions if isinstance(a, argparse._SubParsersAction))
COMMANDS = sorted(SUBPARSERS.choices)
# words a "--no-X" switch's help may start with: it turns something off
OFF_WORDS = ("no", "hide", "skip", "do", "write no", "without", "turn")


def _options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions if a.option_strings and a.dest != "help"]


def _internal_modules(text: str) -> list[str]:
    """Dotted names in ``text`` that are modules of this project (``ltlrl.training`` ...)."""
    names = re.findall(r"\bltl(?:rl|core)(?:\.\w+)+", text)
    return [n for n in names if importlib.util.find_spec(n.rstrip(".")) is not None] + \
        re.findall(r"\b\w+\.py\b", text)


def test_every_command_is_checked() -> None:
    assert {"train", "evaluate", "play", "demo", "render", "sweep"} <= set(COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_help_names_no_internal_module(command: str, capsys) -> None:
    assert main([command, "--help"]) == 0
    text = capsys.readouterr().out
    assert not _internal_modules(text), text
    assert "the CLI's" not in text  # help speaks to the user, not about the code


@pytest.mark.parametrize("command", COMMANDS)
def test_every_off_switch_says_it_turns_something_off(command: str) -> None:
    for action in _options(SUBPARSERS.choices[command]):
        flag = action.option_strings[-1]
        if flag.startswith("--no-"):
            assert (action.help or "").lower().startswith(OFF_WORDS), (flag, action.help)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_option_with_a_value_says_what_it_does_and_its_default(command: str) -> None:
    for action in _options(SUBPARSERS.choices[command]):
        if action.nargs == 0 or action.required:
            continue  # a switch (off unless given) or an option that must be given
        text = action.help or ""
        assert len(text) > 10 and "default" in text, (command, action.option_strings, text)


@pytest.mark.parametrize("command", COMMANDS)
def test_descriptions_are_whole_sentences_without_markup(command: str) -> None:
    description = SUBPARSERS.choices[command].description or ""
    assert description.endswith((".", ")")) and "``" not in description, description


def test_the_two_contradictions_of_the_issue_are_gone() -> None:
    train = {a.option_strings[-1]: a.help for a in _options(SUBPARSERS.choices["train"])}
    assert not train["--no-progress"].lower().startswith("show")
    assert not train["--no-tensorboard"].lower().startswith("write tensorboard")


def test_the_top_level_help_and_version(capsys) -> None:
    assert main(["--version"]) == 0
    assert re.fullmatch(r"ltlrl \d+\.\d+\.\d+\n", capsys.readouterr().out)
    assert main(["--help"]) == 0
    text = capsys.readouterr().out
    assert "thin layer" not in text and not _internal_modules(text)


def test_train_states_its_frame_budget_before_it_starts(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    assert main(["train", "--env", "bootcamp", "--frames", "128", "--num-envs", "4", "--ppo",
                 "steps_per_update=64", "--out", str(out), "--no-progress",
                 "--no-tensorboard"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first == (f"training gnn on bootcamp (avoidance) for 128 frames (2 updates of 64 "
                     f"steps; --frames sets the budget) -> {out}")
