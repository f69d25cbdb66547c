"""The shipped sequence agent acts on published formulas of every shape (the corpus, its atoms
renamed to LetterWorld's letters): the planner finds a sequence or falls back, and each episode
ends as the reward rule says, satisfied, violated or at the time limit."""

from __future__ import annotations

from functools import cache

import pytest
from corpus import CORPUS, needs_corpus

from ltlcore import Atom, ParseError, parse
from ltlcore.formula import Formula
from ltlrl.envs.registry import WORLDS
from ltlrl.evaluation import evaluate
from ltlrl.training.checkpoint import load_run

LETTERS = "abcdefghijkl"
TIME_LIMIT = WORLDS["letterworld"].timeout


@cache
def corpus_tasks() -> list[Formula]:
    """Every corpus formula that parses and has at most 12 atoms, over the letters a, b, ..."""
    tasks = []
    for line in (CORPUS / "formulas.tsv").read_text(encoding="utf-8").splitlines():
        try:
            f = parse(line.split("\t")[1])
        except ParseError:
            continue  # the parser tests' malformed inputs
        atoms = sorted(f.atoms)
        if len(atoms) <= len(LETTERS):
            tasks.append(f.substitute({Atom(a): Atom(x) for a, x in zip(atoms, LETTERS)}))
    return tasks


@cache
def seq_run():
    return load_run("shipped:letterworld-seq-1m")


def play_one_episode(task: Formula) -> None:
    stats = evaluate(seq_run(), episodes=1, seed=1, formula=task, maps="fresh", num_envs=1)
    (length,), (won,), (lost,) = stats.lengths, stats.satisfied, stats.falsified
    assert not (won and lost), task
    assert 1 <= length <= TIME_LIMIT, task
    if not (won or lost):
        assert length == TIME_LIMIT, task


@needs_corpus
def test_the_corpus_holds_what_these_tests_play():
    assert len(corpus_tasks()) >= 330


@needs_corpus
@pytest.mark.parametrize("k", range(0, 330, 10))
def test_the_shipped_sequence_agent_acts_on_a_spread_of_corpus_formulas(k: int):
    play_one_episode(corpus_tasks()[k])


@pytest.mark.slow
@needs_corpus
def test_the_shipped_sequence_agent_acts_on_every_corpus_formula():
    for task in corpus_tasks():
        play_one_episode(task)
