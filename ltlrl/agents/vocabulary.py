"""Token vocabulary shared by the LTL encoders and the env module.

Tokens are the LTL operators, the constants ``true``/``false`` and the propositions (in the
environment's ``propositions`` order). Each token has a fixed input feature vector:

* ``"onehot"`` (default, Section 4.1): the one-hot vector of the token, ``dim = 16 + P``
  (``token_set="authors"``: the authors' layout, 7 operators and at least 15 terminals).
* ``"random"`` (Appendix C.1): operators and constants stay one-hot; each proposition is a fixed
  random unit vector in R^d (``dim = 16 + d``), derived only from the proposition's *name* and a
  seed, so an unseen letter gets its own vector and the env observation (whose letter channels
  are projected with the same vectors) and the formula agree.

n-ary ``&``/``|`` are binarized the same way for the graph encoder and for the prefix tokens of
the sequence encoders: nested to the left by default (``a & b & c`` -> ``and(and(a, b), c)``), as
the authors' code read back Spot's prefix output ``& & a b c``; ``nesting="right"`` gives
``and(a, and(b, c))`` (this project's encoding before 2026-12-15).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

import numpy as np
import torch

from ltlcore.formula import NESTINGS, OPS, Formula, Op, binary_children

from ..errors import UserError

OPERATOR_TOKENS: tuple[str, ...] = (
    "not", "and", "or", "next", "until", "eventually", "always",
    "release", "weak_until", "strong_release", "implies", "iff", "xor", "strong_next",
    "true", "false",
)

OP_TOKEN: dict[Op, str] = {op: info.word for op, info in OPS.items() if op is not Op.AP}

ENCODINGS = ("onehot", "random")
TOKEN_SETS = ("ltlcore", "authors")
# The authors' ASTBuilder: a one-hot over 7 operators and at least 15 terminals (the constants,
# the propositions, then dummy entries): 22 entries for LetterWorld's 12 letters.
AUTHORS_OPERATORS: tuple[str, ...] = (
    "not", "and", "or", "next", "until", "eventually", "always")
CONSTANTS: tuple[str, ...] = ("true", "false")
AUTHORS_TERMINALS = 15


def proposition_vector(name: str, dim: int, seed: int = 0) -> np.ndarray:
    """A fixed random unit vector in R^dim for proposition ``name`` (same in every run)."""
    digest = hashlib.blake2b(f"{seed}:{name}".encode(), digest_size=8).digest()
    rng = np.random.default_rng(int.from_bytes(digest, "big"))
    vec = rng.standard_normal(dim)
    return (vec / np.linalg.norm(vec)).astype(np.float32)


class Vocabulary:
    """Operators + constants + propositions, with their input feature vectors."""

    def __init__(
        self,
        propositions: Sequence[str],
        encoding: str = "onehot",
        random_dim: int = 3,
        seed: int = 0,
        nesting: str = "left",
        token_set: str = "ltlcore",
    ) -> None:
        props = tuple(propositions)
        if encoding not in ENCODINGS:
            raise UserError(f"proposition_encoding must be one of {ENCODINGS}, got {encoding!r}")
        if token_set not in TOKEN_SETS:
            raise UserError(f"token_set must be one of {TOKEN_SETS}, got {token_set!r}")
        if nesting not in NESTINGS:
            raise UserError(f"nesting must be one of {NESTINGS}, got {nesting!r}")
        if not all(isinstance(p, str) and p for p in props):
            raise UserError(f"propositions must be non-empty strings, got {props!r}")
        if len(set(props)) != len(props):
            raise UserError(f"propositions must be distinct, got {props!r}")
        clash = set(props) & set(OPERATOR_TOKENS)
        if clash:
            raise UserError(f"propositions may not be named like operators: {sorted(clash)}")
        if encoding == "random" and (not isinstance(random_dim, int) or random_dim < 1):
            raise UserError(f"random_dim must be a positive int, got {random_dim!r}")
        self.propositions = props
        self.encoding = encoding
        self.random_dim = int(random_dim)
        self.seed = int(seed)
        self.nesting = nesting
        self.token_set = token_set
        self.tokens: tuple[str, ...] = OPERATOR_TOKENS + props
        self.index: dict[str, int] = {t: i for i, t in enumerate(self.tokens)}
        self._op_index = {op: self.index[tok] for op, tok in OP_TOKEN.items()
                          if tok in self.operator_columns}

    # --- sizes and features ---------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.tokens)

    @property
    def proposition_dim(self) -> int:
        """Width of one proposition's encoding (P for one-hot, d for random)."""
        return len(self.propositions) if self.encoding == "onehot" else self.random_dim

    @property
    def operator_columns(self) -> tuple[str, ...]:
        """The operators and constants that own a column of the token features."""
        return OPERATOR_TOKENS if self.token_set == "ltlcore" else AUTHORS_OPERATORS + CONSTANTS

    @property
    def feature_dim(self) -> int:
        """Width of a token's input feature vector: ltlcore's 16 operator columns and the
        propositions', or the authors' 7 operators and at least 15 terminal columns."""
        if self.token_set == "ltlcore":
            return len(OPERATOR_TOKENS) + self.proposition_dim
        terminals = len(CONSTANTS) + self.proposition_dim
        return len(AUTHORS_OPERATORS) + max(AUTHORS_TERMINALS, terminals)

    def proposition_matrix(self) -> torch.Tensor:
        """(P, proposition_dim) encodings of the propositions, in ``propositions`` order."""
        if self.encoding == "onehot":
            return torch.eye(len(self.propositions))
        rows = [proposition_vector(p, self.random_dim, self.seed) for p in self.propositions]
        return torch.from_numpy(np.stack(rows)) if rows else torch.zeros(0, self.random_dim)

    def feature_matrix(self) -> torch.Tensor:
        """(len(vocab), feature_dim) input feature of every token."""
        columns = self.operator_columns
        feats = torch.zeros(len(self.tokens), self.feature_dim)
        for column, token in enumerate(columns):
            feats[self.index[token], column] = 1.0
        n_props = self.proposition_dim
        feats[len(OPERATOR_TOKENS):, len(columns):len(columns) + n_props] = \
            self.proposition_matrix()
        return feats

    # --- tokens -----------------------------------------------------------------------------
    def token_id(self, node: Formula) -> int:
        """Vocabulary index of a formula node's own token (operator, constant or proposition)."""
        if node.op is Op.AP:
            idx = self.index.get(node.name)  # type: ignore[arg-type]
            if idx is None or idx < len(OPERATOR_TOKENS):
                raise UserError(
                    f"proposition {node.name!r} is not in the vocabulary; "
                    f"allowed: {', '.join(self.propositions)}"
                )
            return idx
        try:
            return self._op_index[node.op]
        except KeyError:
            raise UserError(f"operator {OP_TOKEN[node.op]!r} has no column in the authors' "
                            f"token features ({', '.join(AUTHORS_OPERATORS)}); use "
                            f"token_set='ltlcore' for formulas with it") from None

    def prefix_ids(self, formula: Formula) -> list[int]:
        """Token ids of the binarized formula in prefix (Polish) notation."""
        out: list[int] = []
        stack = [formula]
        while stack:  # iterative: deeply nested formulas must not hit the recursion limit
            node = stack.pop()
            out.append(self.token_id(node))
            stack.extend(reversed(binary_children(node, self.nesting)))
        return out

    # --- identity for transfer checks ---------------------------------------------------------
    def describe(self) -> dict:
        """Plain-data description (saved with a pretrained LTL module and compared on load)."""
        return {
            "tokens": list(self.tokens),
            "propositions": list(self.propositions),
            "encoding": self.encoding,
            "random_dim": self.random_dim if self.encoding == "random" else None,
            "seed": self.seed if self.encoding == "random" else None,
            "feature_dim": self.feature_dim,
            "nesting": self.nesting,
            "token_set": self.token_set,
        }

    def __repr__(self) -> str:
        return (f"Vocabulary({list(self.propositions)!r}, encoding={self.encoding!r}, "
                f"feature_dim={self.feature_dim}, nesting={self.nesting!r}, "
                f"token_set={self.token_set!r})")
