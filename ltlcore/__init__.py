"""ltlcore: a light, Spot-free LTL library (parser, semantics, progression, simplifier)."""

from .formula import (
    FALSE, TRUE, Always, And, Atom, Eventually, Formula, Iff, Implies, Next, Not, Op, Or,
    Release, StrongNext, StrongRelease, Until, WeakUntil, Xor,
)
from .printer import to_latex, to_spot, to_unicode
from .progression import progress
from .simplifier import simplify

__version__ = "0.1.0"
