"""ltlcore: a light, Spot-free LTL library.

Parser for Spot's infix syntax, hash-consed formulas, syntactic Manna–Pnueli classes, automaton-free semantics on lasso words
and finite traces, Bacchus–Kabanza progression for full LTL, a rewrite-rule simplifier and the
LTL2Action task samplers. Depends only on lark.
"""

from . import tasks
from .formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Formula,
    Iff,
    Implies,
    Next,
    Not,
    Op,
    Or,
    Release,
    StrongNext,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)
from .hierarchy import classify, is_cosafe, syntactic_classes
from .parser import ParseError, parse
from .printer import to_latex, to_spot, to_unicode
from .progression import Progressor, progress, progress_trace
from .semantics import Lasso, evaluate, evaluate_finite
from .simplifier import simplify
from .tasks import myopic_vector
from .tuples import from_tuple, to_tuple

__all__ = [
    "FALSE", "TRUE", "Always", "And", "Atom", "Eventually", "Formula", "Iff", "Implies",
    "Lasso", "Next", "Not", "Op", "Or", "ParseError", "Progressor", "Release", "StrongNext",
    "StrongRelease", "Until", "WeakUntil", "Xor", "classify", "evaluate", "evaluate_finite",
    "from_tuple", "is_cosafe", "myopic_vector", "parse", "progress", "progress_trace", "simplify", "tasks", "to_latex",
    "to_spot", "to_tuple", "to_unicode", "syntactic_classes",
]

__version__ = "0.1.0"
