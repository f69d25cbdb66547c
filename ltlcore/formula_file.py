"""Formula files: one LTL formula per line in Spot's infix syntax, ``#`` starting a comment.

The format users keep their task suites in (``ltlrl evaluate --formulas FILE``). Blank lines
and comments are skipped; a formula that does not parse is an error naming the file and line.

>>> [str(f.formula) for f in parse_formula_lines(["# patrol", "G F a & G F b", "", "F c"])]
['GF a & GF b', 'F c']
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from .formula import Formula
from .parser import ParseError, parse

__all__ = ["FormulaFileError", "FormulaLine", "parse_formula_lines", "read_formula_file"]


class FormulaFileError(ValueError):
    """A formula file that cannot be read: the message starts with ``FILE:LINE:``."""


@dataclass(frozen=True)
class FormulaLine:
    """One formula of a file: its 1-based line number, its text as written, and the formula."""

    line: int
    text: str
    formula: Formula


def parse_formula_lines(lines: Iterable[str], source: str = "<formulas>") -> list[FormulaLine]:
    """The formulas of ``lines`` (comments and blank lines skipped); errors name ``source``."""
    out: list[FormulaLine] = []
    for number, raw in enumerate(lines, 1):
        text = raw.split("#", 1)[0].strip()
        if not text:
            continue
        try:
            formula = parse(text)
        except ParseError as err:
            detail = str(err).splitlines()[0]
            raise FormulaFileError(f"{source}:{number}: not a formula ({detail}): {text}") from None
        out.append(FormulaLine(number, text, formula))
    if not out:
        raise FormulaFileError(f"{source}: no formula in the file (one per line, '#' comments)")
    return out


def read_formula_file(path: str | Path) -> list[FormulaLine]:
    """The formulas of the file at ``path``; a clear error if it is missing or malformed."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FormulaFileError(f"{p}: no such formula file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise FormulaFileError(f"{p}: cannot read the formula file ({err})") from None
    return parse_formula_lines(text.splitlines(), str(p))
