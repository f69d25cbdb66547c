"""Gymnasium spaces for LTL tasks, and adapters to gymnasium-standard task encodings.

``FormulaSpace`` is a proper gymnasium ``Space`` whose elements are ``ltlcore.Formula`` objects
over a fixed set of propositions. It is registered with gymnasium's vector utilities so that
``SyncVectorEnv``/``AsyncVectorEnv`` batch it as a tuple of formulas. The adapters turn a formula
into a ``Graph`` observation of its syntax tree or into padded prefix-token ids.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array

from ltlcore.formula import (
    NESTINGS,
    OPS,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Formula,
    Next,
    Not,
    Op,
    Or,
    Until,
    binary_children,
)

from ..errors import UserError

__all__ = [
    "FormulaSpace", "TaskVocabulary", "formula_to_graph", "formula_to_tokens", "tokens_to_formula",
    "GraphTaskObservation", "TokenTaskObservation",
]


class FormulaSpace(spaces.Space):
    """The set of LTL formulas whose atoms are among ``propositions`` (optionally size-bounded)."""

    def __init__(
        self,
        propositions: Iterable[str],
        max_size: int | None = None,
        sampler: Any = None,
        seed: int | np.random.Generator | None = None,
    ) -> None:
        self.propositions = tuple(propositions)
        if not self.propositions or not all(isinstance(p, str) and p for p in self.propositions):
            raise UserError(f"propositions must be non-empty strings, got {self.propositions!r}")
        self._prop_set = frozenset(self.propositions)
        self.max_size = max_size
        self.sampler = sampler
        super().__init__(shape=None, dtype=None, seed=seed)

    @property
    def is_np_flattenable(self) -> bool:
        return False

    def contains(self, x: Any) -> bool:
        """True for a Formula over the space's propositions (and within ``max_size``)."""
        return (
            isinstance(x, Formula)
            and x.atoms <= self._prop_set
            and (self.max_size is None or x.size <= self.max_size)
        )

    def sample(self, mask: Any = None, probability: Any = None) -> Formula:
        """A random formula: from ``sampler`` if given, else a small random LTL formula."""
        if mask is not None or probability is not None:
            raise ValueError("FormulaSpace.sample does not support mask or probability")
        rng = random.Random(int(self.np_random.integers(2**63)))
        if self.sampler is not None:
            return self.sampler.sample(rng)
        for _ in range(100):
            f = _random_formula(rng, self.propositions, depth=3)
            if self.max_size is None or f.size <= self.max_size:
                return f
        return Atom(self.propositions[0])

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, FormulaSpace)
            and self.propositions == other.propositions
            and self.max_size == other.max_size
        )

    def __hash__(self) -> int:
        return hash((FormulaSpace, self.propositions, self.max_size))

    def __repr__(self) -> str:
        size = "" if self.max_size is None else f", max_size={self.max_size}"
        return f"FormulaSpace({list(self.propositions)}{size})"

    def to_jsonable(self, sample_n: Iterable[Formula]) -> list[str]:
        return [str(f) for f in sample_n]

    def from_jsonable(self, sample_n: Sequence[str]) -> list[Formula]:
        from ltlcore import parse

        return [parse(s) for s in sample_n]


def _random_formula(rng: random.Random, props: Sequence[str], depth: int) -> Formula:
    """A uniformly built random formula of bounded depth (for ``FormulaSpace.sample``)."""
    if depth <= 0 or rng.random() < 0.3:
        return Atom(rng.choice(props))
    kind = rng.randrange(7)
    sub = lambda: _random_formula(rng, props, depth - 1)  # noqa: E731
    if kind == 0:
        return Not(sub())
    if kind == 1:
        return Eventually(sub())
    if kind == 2:
        return Always(sub())
    if kind == 3:
        return Next(sub())
    if kind == 4:
        return And(sub(), sub())
    if kind == 5:
        return Or(sub(), sub())
    return Until(sub(), sub())


# --- gymnasium vector utilities: a batch of formulas is a tuple of formulas ------------------
@batch_space.register(FormulaSpace)
def _batch_formula_space(space: FormulaSpace, n: int = 1) -> spaces.Tuple:
    copies = [FormulaSpace(space.propositions, space.max_size, space.sampler) for _ in range(n)]
    batched = spaces.Tuple(copies)
    seeds = space.np_random.integers(0, 2**31, n) if space._np_random is not None else [None] * n
    for sub, s in zip(copies, seeds):
        sub.seed(None if s is None else int(s))
    return batched


@concatenate.register(FormulaSpace)
def _concatenate_formulas(space: FormulaSpace, items: Iterable[Formula], out: Any) -> tuple:
    return tuple(items)


@create_empty_array.register(FormulaSpace)
def _empty_formulas(space: FormulaSpace, n: int = 1, fn: Callable = np.zeros) -> tuple:
    return (TRUE,) * n




# --- adapters: formula -> gymnasium-standard observations -----------------------------------
# constants by name, operators by Spot symbol, in ``Op`` order (the token ids depend on it)
_OP_TOKENS: dict[Op, str] = {
    op: info.word if info.arity == 0 else info.spot
    for op, info in OPS.items() if op is not Op.AP}

# Edge types of the syntax-tree graph: operand of a unary/n-ary operator, left and right operand.
EDGE_OPERAND, EDGE_LEFT, EDGE_RIGHT = 0, 1, 2


class TaskVocabulary:
    """Token ids for formulas over fixed propositions: 0 is padding, then operators, then atoms.
    n-ary ``&``/``|`` are binarised as the agents' encoders do: nested to the left by default
    (``nesting="left"``, the authors' form), or to the right."""

    PAD = "<pad>"

    def __init__(self, propositions: Iterable[str], nesting: str = "left") -> None:
        if nesting not in NESTINGS:
            raise UserError(f"nesting must be one of {NESTINGS}, got {nesting!r}")
        self.propositions = tuple(propositions)
        self.nesting = nesting
        self.tokens: tuple[str, ...] = (self.PAD, *_OP_TOKENS.values(), *self.propositions)
        self._op_ids = {op: 1 + i for i, op in enumerate(_OP_TOKENS)}
        self._atom_ids = {p: 1 + len(_OP_TOKENS) + i for i, p in enumerate(self.propositions)}

    def __len__(self) -> int:
        return len(self.tokens)

    def token_id(self, node: Formula) -> int:
        """The id of a node's own token (its operator, or its atom name)."""
        if node.op is Op.AP:
            assert node.name is not None  # atoms are the nodes with a name
            try:
                return self._atom_ids[node.name]
            except KeyError:
                raise UserError(
                    f"proposition {node.name!r} is not in the vocabulary {list(self.propositions)}"
                ) from None
        return self._op_ids[node.op]


def _prefix_nodes(
    f: Formula, vocab: TaskVocabulary
) -> tuple[list[int], list[tuple[int, int, int]]]:
    """Prefix-order token ids of the binarised syntax tree (n-ary ``&``/``|`` nested as
    ``vocab.nesting`` says) and its parent->child edges with their types."""
    tokens: list[int] = []
    edges: list[tuple[int, int, int]] = []
    stack: list[tuple[Formula, int, int]] = [(f, -1, EDGE_OPERAND)]
    while stack:
        node, parent, etype = stack.pop()
        index = len(tokens)
        tokens.append(vocab.token_id(node))
        if parent >= 0:
            edges.append((parent, index, etype))
        kids = binary_children(node, vocab.nesting)
        types = (EDGE_OPERAND,) if len(kids) == 1 else (EDGE_LEFT, EDGE_RIGHT)
        for child, child_type in reversed(list(zip(kids, types))):
            stack.append((child, index, child_type))
    return tokens, edges


def formula_to_tokens(f: Formula, vocab: TaskVocabulary, max_len: int) -> np.ndarray:
    """Prefix (Polish) token ids of ``f``, padded with 0 to ``max_len``."""
    tokens, _ = _prefix_nodes(f, vocab)
    if len(tokens) > max_len:
        raise ValueError(f"formula {f} has {len(tokens)} tokens, more than max_len={max_len}")
    out = np.zeros(max_len, dtype=np.int64)
    out[: len(tokens)] = tokens
    return out


def tokens_to_formula(tokens: Sequence[int] | np.ndarray, vocab: TaskVocabulary) -> Formula:
    """The formula that ``formula_to_tokens`` encoded (the inverse; padding ignored)."""
    ids = [int(t) for t in tokens if int(t) != 0]
    ops = {i: op for op, i in vocab._op_ids.items()}
    pos = 0

    def read() -> Formula:
        nonlocal pos
        if pos >= len(ids):
            raise ValueError(f"token sequence {ids} ends inside a formula")
        token = ids[pos]
        pos += 1
        if token not in ops:
            index = token - 1 - len(ops)
            if not 0 <= index < len(vocab.propositions):
                raise ValueError(f"token id {token} is outside the vocabulary ({len(vocab)})")
            return Atom(vocab.propositions[index])
        op = ops[token]
        return OPS[op].builder(*(read() for _ in range(OPS[op].arity)))

    formula = read()
    if pos != len(ids):
        raise ValueError(f"token sequence {ids} has {len(ids) - pos} tokens after its formula")
    return formula


def formula_to_graph(f: Formula, vocab: TaskVocabulary) -> spaces.GraphInstance:
    """The syntax tree of ``f`` as a ``GraphInstance``: node 0 is the root, edges parent->child."""
    tokens, edges = _prefix_nodes(f, vocab)
    nodes = np.asarray(tokens, dtype=np.int64)
    if edges:
        links = np.asarray([(p, c) for p, c, _ in edges], dtype=np.int64)
        kinds = np.asarray([t for _, _, t in edges], dtype=np.int64)
    else:
        links = np.zeros((0, 2), dtype=np.int64)
        kinds = np.zeros((0,), dtype=np.int64)
    return spaces.GraphInstance(nodes=nodes, edges=kinds, edge_links=links)


def graph_space(vocab: TaskVocabulary) -> spaces.Graph:
    """The ``Graph`` space of ``formula_to_graph`` observations."""
    return spaces.Graph(node_space=spaces.Discrete(len(vocab)), edge_space=spaces.Discrete(3))


def _task_propositions(env: gym.Env) -> tuple[str, ...]:
    """The propositions of a Taskable env's FormulaSpace task entry (empty if it has none)."""
    space = env.observation_space
    task = space.spaces.get("task") if isinstance(space, spaces.Dict) else None
    return task.propositions if isinstance(task, FormulaSpace) else ()


class _TaskAdapter(gym.ObservationWrapper, gym.utils.RecordConstructorArgs):
    """Replace the ``"task"`` entry of a Taskable env's Dict observation by another encoding
    (its constructor arguments recorded, as gymnasium's checker and ``gym.make`` specs want)."""

    def __init__(self, env: gym.Env, task_space: spaces.Space, nesting: str = "left",
                 **recorded: Any) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, nesting=nesting, **recorded)
        gym.ObservationWrapper.__init__(self, env)
        inner = env.observation_space
        task = inner.spaces.get("task") if isinstance(inner, spaces.Dict) else None
        if not isinstance(inner, spaces.Dict) or not isinstance(task, FormulaSpace):
            raise UserError(
                f"expected an env whose observation is a Dict with a FormulaSpace 'task' "
                f"(task_observation 'full' or 'none'), got {inner}"
            )
        self.vocab = TaskVocabulary(task.propositions, nesting)
        self.observation_space = spaces.Dict({**inner.spaces, "task": task_space})

    def encode(self, f: Formula) -> Any:
        raise NotImplementedError

    def observation(self, observation: dict) -> dict:
        return {**observation, "task": self.encode(observation["task"])}


class GraphTaskObservation(_TaskAdapter):
    """Observe the task as a gymnasium ``Graph`` (syntax tree; node ids from ``TaskVocabulary``;
    n-ary ``&``/``|`` binarised as ``nesting`` says)."""

    def __init__(self, env: gym.Env, nesting: str = "left") -> None:
        super().__init__(env, graph_space(TaskVocabulary(_task_propositions(env), nesting)),
                         nesting)

    def encode(self, f: Formula) -> spaces.GraphInstance:
        return formula_to_graph(f, self.vocab)


class TokenTaskObservation(_TaskAdapter):
    """Observe the task as padded prefix-token ids (``MultiDiscrete``; 0 is padding)."""

    def __init__(self, env: gym.Env, max_len: int = 64, nesting: str = "left") -> None:
        self.max_len = max_len
        vocab = TaskVocabulary(_task_propositions(env), nesting)
        super().__init__(env, spaces.MultiDiscrete(np.full(max_len, len(vocab))), nesting,
                         max_len=max_len)

    def encode(self, f: Formula) -> np.ndarray:
        return formula_to_tokens(f, self.vocab, self.max_len)
