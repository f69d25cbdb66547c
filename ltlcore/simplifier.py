"""PLACEHOLDER (to be replaced by the simplifier helper)."""
from .formula import Formula


def simplify(f: Formula, finite: bool = False) -> Formula:
    return f
