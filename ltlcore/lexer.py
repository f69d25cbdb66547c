"""Spot's lexical rules for runs of name characters: atoms, constants and letter operators.

Spot's flex lexer reads ``GFa`` as ``G(F(a))`` but ``aUb`` as one atom. The parser's postlexer
splits name runs with ``spot_tokens``; the printer asks ``is_plain_name`` whether an atom may
be written without quotes. The letter operators come from ``formula.OPS``.
"""

from __future__ import annotations

import re

from .formula import OPS, Op

__all__ = ["LETTER_OPS", "UNARY_LETTERS", "is_plain_name", "spot_tokens"]

#: one-letter operators and the grammar terminal each becomes (``V`` is Spot's other ``R``)
LETTER_OPS: dict[str, str] = {
    **{info.spot: info.terminal for info in OPS.values()
       if len(info.spot) == 1 and info.spot.isalpha()},
    "V": OPS[Op.RELEASE].terminal,
}
UNARY_LETTERS = frozenset(letter for letter, terminal in LETTER_OPS.items()
                          if any(i.terminal == terminal and i.arity == 1 for i in OPS.values()))
# after an atom or ')' Spot's lexer is in its `not_prop` state: no atom may start with these
_NOT_PROP_FIRST = frozenset(LETTER_OPS)
_XOR = OPS[Op.XOR]
_DIGITS = frozenset("0123456789")
_PLAIN_NAME = re.compile(r"[a-zA-Z_.][a-zA-Z0-9_.]*\Z")


def spot_tokens(run: str, after_atom: bool) -> list[tuple[str, int, int]]:
    """Split a run of name characters as Spot's flex lexer does: ``(type, start, end)`` list.

    Longest match wins and ties go to the earliest flex rule (constants, ``xor``, one-letter
    operators, then atoms). ``after_atom`` is Spot's ``not_prop`` start condition. A ``"?"``
    token ends the list at a character that is no token (a digit other than 0/1).
    """
    out: list[tuple[str, int, int]] = []
    i, n = 0, len(run)
    while i < n:
        best, best_len = "", 0
        head = run[i:i + 5].lower()
        if head[:4] == "true" or run[i] == "1":
            best, best_len = "TRUE", 1 if run[i] == "1" else 4
        elif head == "false" or run[i] == "0":
            best, best_len = "FALSE", 1 if run[i] == "0" else 5
        elif run.startswith(_XOR.spot, i):
            best, best_len = _XOR.terminal, len(_XOR.spot)
        elif run[i] in LETTER_OPS:
            best, best_len = LETTER_OPS[run[i]], 1
        atom_len = _atom_length(run, i, after_atom)
        if atom_len > best_len:
            best, best_len = "NAME", atom_len
        if not best_len:
            out.append(("?", i, i + 1))  # a digit other than 0/1: not a token
            return out
        out.append((best, i, i + best_len))
        after_atom = best == "NAME"
        i += best_len
    return out


def _atom_length(run: str, i: int, after_atom: bool) -> int:
    """Length of the atom Spot's lexer would read at ``run[i]`` (0 if none)."""
    first, rest = run[i], len(run) - i
    if first in _DIGITS:
        return 0
    if not after_atom:
        if first not in UNARY_LETTERS or (rest > 1 and run[i + 1] in _DIGITS):
            return rest
        return 0
    if first in _NOT_PROP_FIRST:
        return 0
    return rest if rest == 1 or run[i + 1] not in UNARY_LETTERS else 1


def is_plain_name(name: str) -> bool:
    """Whether ``name`` reads back as exactly this atom without quotes (where an operand goes)."""
    return (
        _PLAIN_NAME.match(name) is not None
        and name != "first_match"  # a PSL keyword in Spot
        and spot_tokens(name, False) == [("NAME", 0, len(name))]
    )
