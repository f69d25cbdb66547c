"""FormulaSpace (contains, sample, seeding, vector batching) and the Graph / token adapters."""

import gymnasium as gym
import pytest
from gymnasium import spaces
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array, iterate

from ltlcore.formula import And, Atom, Eventually, Not, Until
from ltlcore.tasks import FixedTasks
from ltlrl.envs import FormulaSpace, GraphTaskObservation, TokenTaskObservation
from ltlrl.envs.spaces import TaskVocabulary, formula_to_graph, formula_to_tokens

a, b, c = Atom("a"), Atom("b"), Atom("c")


def test_contains_and_equality():
    space = FormulaSpace("abc", max_size=5)
    assert Eventually(And(a, b)) in space
    assert Eventually(Atom("z")) not in space and "F a" not in space
    assert And(a, b, c, Not(a), Not(b)) not in space  # size 8 > 5
    assert space == FormulaSpace("abc", max_size=5) and space != FormulaSpace("ab")


def test_sample_is_seeded_and_inside():
    s1, s2 = FormulaSpace("abc", seed=4), FormulaSpace("abc", seed=4)
    draws = [s1.sample() for _ in range(20)]
    assert draws == [s2.sample() for _ in range(20)] and all(d in s1 for d in draws)
    assert len(set(draws)) > 5
    chooser = FormulaSpace("ab", sampler=FixedTasks([Eventually(a)]), seed=0)
    assert chooser.sample() is Eventually(a)


def test_vector_utilities_batch_as_tuples():
    space = gym.spaces.Dict({"task": FormulaSpace("ab")})
    batched = batch_space(space, 3)
    assert isinstance(batched["task"], spaces.Tuple) and len(batched["task"]) == 3
    items = [{"task": a}, {"task": Eventually(b)}, {"task": b}]
    joined = concatenate(space, items, create_empty_array(space, 3))
    assert joined["task"] == (a, Eventually(b), b) and joined in batched
    assert [x["task"] for x in iterate(batched, joined)] == [a, Eventually(b), b]


def test_prefix_tokens_binarise_nary_and_as_the_encoders_do():
    vocab = TaskVocabulary("abc")
    ids = formula_to_tokens(And(a, b, Eventually(c)), vocab, 8)
    words = [vocab.tokens[i] for i in ids]
    assert words == ["&", "&", "a", "b", "F", "c", "<pad>", "<pad>"]  # (a & b) & F c
    right = TaskVocabulary("abc", nesting="right")
    words = [right.tokens[i] for i in formula_to_tokens(And(a, b, Eventually(c)), right, 8)]
    assert words == ["&", "a", "&", "b", "F", "c", "<pad>", "<pad>"]  # a & (b & F c)
    with pytest.raises(ValueError, match="nesting must be one of"):
        TaskVocabulary("abc", nesting="middle")
    with pytest.raises(ValueError, match="more than max_len=3"):
        formula_to_tokens(And(a, b, c), vocab, 3)
    with pytest.raises(ValueError, match=r"proposition 'z' is not in the vocabulary"):
        formula_to_tokens(Atom("z"), vocab, 3)


def test_graph_of_syntax_tree():
    vocab = TaskVocabulary("ab")
    g = formula_to_graph(Until(Not(a), b), vocab)
    assert [vocab.tokens[i] for i in g.nodes] == ["U", "!", "a", "b"]
    assert g.edge_links.tolist() == [[0, 1], [1, 2], [0, 3]]
    assert g.edges.tolist() == [1, 0, 2]  # left operand, operand of !, right operand
    g = formula_to_graph(And(a, b, Not(a)), vocab)       # (a & b) & !a
    assert [vocab.tokens[i] for i in g.nodes] == ["&", "&", "a", "b", "!", "a"]
    assert g.edge_links.tolist() == [[0, 1], [1, 2], [1, 3], [0, 4], [4, 5]]
    assert g.edges.tolist() == [1, 1, 2, 2, 0]


def test_adapter_wrappers_pass_space_checks():
    env = gym.make("ltlrl/LTLBootcamp-v0", propositions=("a", "b"),
                   tasks=[Eventually(And(a, Eventually(b)))])  # a list of formulas
    graph = GraphTaskObservation(env)
    obs, _ = graph.reset(seed=0)
    assert obs in graph.observation_space and len(obs["task"].nodes) == 5
    tokens = TokenTaskObservation(env, max_len=6)
    obs, _ = tokens.reset(seed=0)
    assert obs in tokens.observation_space and obs["task"].shape == (6,)
    obs, *_ = tokens.step(0)
    assert [tokens.vocab.tokens[i] for i in obs["task"] if i] == ["F", "b"]
    with pytest.raises(ValueError, match="FormulaSpace 'task'"):
        GraphTaskObservation(gym.make("ltlrl/LTLBootcamp-v0", task_observation="partial"))
