"""ltlcore: a light, Spot-free LTL library.

Parser for Spot's infix syntax, hash-consed formulas, automaton-free semantics on lasso words
and finite traces, Bacchus–Kabanza progression for full LTL, a rewrite-rule simplifier and the
LTL2Action task samplers; syntactic Manna–Pnueli classes, progression DFAs, Büchi automata,
limit-deterministic Büchi automata with reach-avoid sequences, satisfiability and equivalence
with witness words, and a seeded random-formula generator.
Depends only on lark.
"""

from . import printer, tasks  # noqa: F401  (printer first: it installs str(formula))
from .automata.buchi import Buchi, to_buchi
from .automata.decide import (
    equivalent,
    equivalent_finite,
    implies,
    implies_finite,
    is_satisfiable,
    is_satisfiable_finite,
    is_valid,
    is_valid_finite,
)
from .automata.dfa import DFA, to_dfa
from .automata.errors import AutomatonTooLarge
from .automata.ldba import LDBA, to_ldba
from .automata.reach_avoid import ReachAvoid, Step, reach_avoid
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
from .random_formulas import random_formulas
from .semantics import Lasso, evaluate, evaluate_finite
from .simplifier import simplify
from .tuples import from_tuple, to_tuple

__all__ = [
    "FALSE", "TRUE", "Always", "And", "Atom", "Eventually", "Formula", "Iff", "Implies",
    "Lasso", "Next", "Not", "Op", "Or", "ParseError", "Progressor", "Release", "StrongNext",
    "StrongRelease", "Until", "WeakUntil", "Xor", "evaluate", "evaluate_finite", "from_tuple",
    "parse", "progress", "progress_trace", "simplify", "tasks", "to_latex",
    "to_spot", "to_tuple", "to_unicode",
    # formula classes
    "classify", "is_cosafe", "syntactic_classes",
    # automata and decision procedures
    "AutomatonTooLarge", "Buchi", "DFA", "equivalent", "equivalent_finite", "implies",
    "implies_finite", "is_satisfiable", "is_satisfiable_finite", "is_valid", "is_valid_finite",
    "random_formulas", "to_buchi", "to_dfa", "LDBA", "to_ldba",
    "ReachAvoid", "Step", "reach_avoid",
]

__version__ = "0.1.0"
