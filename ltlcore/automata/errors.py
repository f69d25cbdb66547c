"""What every automaton construction shares: the size-cap error and how it names a formula."""

from __future__ import annotations

from ..formula import Formula

__all__ = ["AutomatonTooLarge", "abbreviate"]


class AutomatonTooLarge(ValueError):
    """An automaton construction passed its state (or term) cap."""


def abbreviate(f: Formula, width: int = 60) -> str:
    """The formula's text, cut to ``width`` characters for error messages."""
    text = str(f)
    return text if len(text) <= width else text[:width - 3] + "..."
