"""The examples in the worlds' and TaskableEnv's docstrings run and print what they claim."""

import doctest

import pytest

from ltlrl.envs import bootcamp, doors, letterworld, taskable, zones


@pytest.mark.parametrize("module", [bootcamp, doors, letterworld, taskable, zones],
                         ids=lambda m: m.__name__)
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{module.__name__} has no examples"
    assert result.failed == 0
