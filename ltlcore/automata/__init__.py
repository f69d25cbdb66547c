"""Automata over LTL formulas: progression DFAs, generalised Büchi automata, limit-deterministic
Büchi automata and their reach-avoid sequences, the emptiness check, edge guards, negation
normal form, the HOA/DOT writers and the decision procedures."""

from .buchi import Buchi, to_buchi
from .decide import (
    equivalent,
    equivalent_finite,
    implies,
    implies_finite,
    is_satisfiable,
    is_satisfiable_finite,
    is_valid,
    is_valid_finite,
)
from .dfa import DFA, to_dfa
from .errors import AutomatonTooLarge
from .ldba import LDBA, NotLimitDeterministic, StateLabel, to_ldba
from .reach_avoid import ReachAvoid, Step, TooManySequences, reach_avoid

__all__ = [
    "AutomatonTooLarge", "Buchi", "DFA", "LDBA", "NotLimitDeterministic", "ReachAvoid",
    "StateLabel", "Step", "TooManySequences", "equivalent", "equivalent_finite", "implies",
    "implies_finite", "is_satisfiable", "is_satisfiable_finite", "is_valid", "is_valid_finite",
    "reach_avoid", "to_buchi", "to_dfa", "to_ldba",
]
