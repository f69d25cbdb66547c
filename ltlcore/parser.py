"""Parser for LTL in Spot's infix syntax, built on a Lark LALR grammar (grammars/ltl.lark).

Formulas are built by an inline transformer while LALR parses, on its explicit stack, so
input nested tens of thousands of levels deep parses without recursion. Every error is a
:class:`ParseError` with a 1-based line and column, what was found and what was expected.
"""

from __future__ import annotations

import re
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Iterable

from lark import Lark, Token, Transformer
from lark.exceptions import LarkError, UnexpectedCharacters, UnexpectedEOF, UnexpectedToken

from .formula import (
    FALSE, TRUE, Always, And, Atom, Eventually, Formula, Iff, Implies, Next, Not, Or, Release,
    StrongNext, StrongRelease, Until, WeakUntil, Xor,
)

__all__ = ["ParseError", "parse", "is_plain_name", "KEYWORD_TOKENS"]

#: names that Spot's lexer reads as operators, with the grammar terminal they become
KEYWORD_TOKENS: dict[str, str] = {
    "xor": "_XOR", "U": "_UNTIL", "R": "_RELEASE", "V": "_RELEASE", "W": "_WEAK_UNTIL",
    "M": "_STRONG_RELEASE",
}
_CONSTANT_NAMES = {"true": "TRUE", "false": "FALSE"}
_PREFIX_OPS = {"F": Eventually, "G": Always, "X": Next}
_DIGITS = frozenset("0123456789")
_PLAIN_NAME = re.compile(r"[a-zA-Z_.][a-zA-Z0-9_.]*\Z")

_OPERAND = "a formula (atom, constant, '(' or a unary operator)"
_OPERAND_NAMES = ("atom", "constant", "'('", "unary operator")
_OPERAND_TERMINALS = frozenset(
    {"NAME", "QUOTED", "PREFIXED", "TRUE", "FALSE", "ONE", "ZERO", "LPAR",
     "_NOT", "_NEXT", "_EVENTUALLY", "_ALWAYS", "OPS"}
)
_BINARY_NAMES = {
    "_AND": "'&'", "_OR": "'|'", "_XOR": "'xor'", "_IMPLIES": "'->'", "_IFF": "'<->'",
    "_UNTIL": "'U'", "_RELEASE": "'R'", "_WEAK_UNTIL": "'W'", "_STRONG_RELEASE": "'M'",
}
_OTHER_NAMES = {"RPAR": "')'", "$END": "end of input"}


class ParseError(ValueError):
    """A syntax error at ``line``/``column`` (1-based): ``found`` where ``expected`` was due."""

    def __init__(self, reason: str, text: str, line: int, column: int,
                 found: str, expected: Iterable[str] = ()) -> None:
        self.reason = reason
        self.text = text
        self.line = line
        self.column = column
        self.found = found
        self.expected = sorted(set(expected))
        super().__init__(f"line {line}, column {column}: {reason}\n{_excerpt(text, line, column)}")


def _excerpt(text: str, line: int, column: int, width: int = 72) -> str:
    """The offending input line (windowed when long) with a caret under ``column``."""
    lines = text.split("\n")
    source = lines[line - 1] if 0 < line <= len(lines) else ""
    start = max(0, column - 1 - width // 2) if len(source) > width else 0
    shown = source[start:start + width]
    lead = "..." if start > 0 else ""
    tail = "..." if start + width < len(source) else ""
    pad = "".join("\t" if c == "\t" else " " for c in source[start:column - 1])
    return f"  {lead}{shown}{tail}\n  {' ' * len(lead)}{pad}^"


# --- lexical helpers -----------------------------------------------------------------------

def prefix_length(name: str) -> int:
    """How many leading F/G/X letters of a NAME are operators (Spot: unless a digit follows)."""
    i = 0
    while i < len(name) and name[i] in _PREFIX_OPS and (
        i + 1 == len(name) or name[i + 1] not in _DIGITS
    ):
        i += 1
    return i


def is_plain_name(name: str) -> bool:
    """Whether ``name`` lexes back as exactly this atom without quotes."""
    return (
        _PLAIN_NAME.match(name) is not None
        and name not in KEYWORD_TOKENS
        and name.lower() not in _CONSTANT_NAMES
        and prefix_length(name) == 0
    )


_COMMENT_SCAN = re.compile(r'"(?:[^"\\]|\\.)*"|/\*|\*/', re.S)


def _blank_comments(text: str) -> str:
    """Replace (nested) ``/* ... */`` comments by spaces, keeping newlines and positions."""
    if "/*" not in text:
        return text
    out: list[str] = []
    depth, copied, opened = 0, 0, 0
    for m in _COMMENT_SCAN.finditer(text):
        tok = m.group()
        if depth == 0 and tok.startswith('"'):
            continue
        if tok == "/*":
            if depth == 0:
                out.append(text[copied:m.start()])
                opened = m.start()
            depth += 1
        elif tok == "*/" and depth > 0:
            depth -= 1
            if depth == 0:
                out.append(re.sub(r"[^\n]", " ", text[opened:m.end()]))
                copied = m.end()
    if depth > 0:
        line, column = _position(text, opened)
        raise ParseError("unterminated comment: '/*' without matching '*/'",
                         text, line, column, "/*", ["'*/'"])
    out.append(text[copied:])
    return "".join(out)


def _position(text: str, offset: int) -> tuple[int, int]:
    """1-based (line, column) of character ``offset``."""
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


# --- lexer callbacks: Spot's reading of names ------------------------------------------------

class _LexError(Exception):
    """Raised inside lexer callbacks; turned into a ParseError where the text is known."""

    def __init__(self, reason: str, token: Token, offset: int, expected: list[str]) -> None:
        super().__init__(reason)
        self.reason, self.token, self.offset, self.expected = reason, token, offset, expected


def _retype_name(tok: Token) -> Token:
    """Re-type a NAME as Spot's lexer reads it: keyword, constant, F/G/X chain, or atom."""
    value = str(tok)
    if value in KEYWORD_TOKENS:
        return Token.new_borrow_pos(KEYWORD_TOKENS[value], value, tok)
    constant = _CONSTANT_NAMES.get(value.lower())
    if constant:
        return Token.new_borrow_pos(constant, value, tok)
    k = prefix_length(value)
    if k == 0:
        return tok
    if k == len(value):
        return Token.new_borrow_pos("OPS", value, tok)
    rest = value[k:]
    if rest in KEYWORD_TOKENS:
        raise _LexError(f"unexpected {rest!r} after unary operator {value[k - 1]!r}; "
                        f"expected {_OPERAND}", tok, k, list(_OPERAND_NAMES))
    return Token.new_borrow_pos("PREFIXED", value, tok)


_ESCAPE = re.compile(r"\\(.)", re.S)


def _check_quoted(tok: Token) -> Token:
    """Reject the empty quoted atom ``""`` where it occurs."""
    if len(tok) == 2:
        raise _LexError("empty quoted atom '\"\"'; an atom needs a name", tok, 0, ["atom"])
    return tok


# --- the transformer: formulas built during parsing -----------------------------------------

def _apply_ops(ops: str, operand: Formula) -> Formula:
    """Apply a chain of prefix operators like ``GFX[!]`` to ``operand`` (innermost last)."""
    builders = []
    i = 0
    while i < len(ops):
        if ops.startswith("X[!]", i):
            builders.append(StrongNext)
            i += 4
        else:
            builders.append(_PREFIX_OPS[ops[i]])
            i += 1
    for build in reversed(builders):
        operand = build(operand)
    return operand


class _Builder(Transformer):
    """Builds interned Formula objects from LALR reductions (no parse tree is made)."""

    def atom(self, c):
        return Atom(str(c[0]))

    def quoted_atom(self, c):
        return Atom(_ESCAPE.sub(r"\1", str(c[0])[1:-1]))

    def prefixed(self, c):
        value = str(c[0])
        k = prefix_length(value)
        rest = value[k:]
        constant = _CONSTANT_NAMES.get(rest.lower())
        leaf = (TRUE if constant == "TRUE" else FALSE) if constant else Atom(rest)
        return _apply_ops(value[:k], leaf)

    def true(self, _c):
        return TRUE

    def false(self, _c):
        return FALSE

    def prefix_ops(self, c):
        return _apply_ops(str(c[0]), c[1])

    def not_(self, c):
        return Not(c[0])

    def next_(self, c):
        return Next(c[0])

    def eventually(self, c):
        return Eventually(c[0])

    def always(self, c):
        return Always(c[0])

    def and_(self, c):
        return And(c)

    def or_(self, c):
        return Or(c)

    def xor(self, c):
        return Xor(c[0], c[1])

    def implies(self, c):
        return Implies(c[0], c[1])

    def iff(self, c):
        return Iff(c[0], c[1])

    def until(self, c):
        return Until(c[0], c[1])

    def release(self, c):
        return Release(c[0], c[1])

    def weak_until(self, c):
        return WeakUntil(c[0], c[1])

    def strong_release(self, c):
        return StrongRelease(c[0], c[1])


def _grammar_text() -> str:
    """The grammar, from the installed package or, in a source tree, from ./grammars."""
    try:
        return resources.files("ltlcore.grammars").joinpath("ltl.lark").read_text("utf-8")
    except (ModuleNotFoundError, FileNotFoundError, OSError):
        return (Path(__file__).parent.parent / "grammars" / "ltl.lark").read_text("utf-8")


@lru_cache(maxsize=1)
def _lark() -> Lark:
    """The parser, built once (LALR, basic lexer, inline transformer)."""
    return Lark(
        _grammar_text(), parser="lalr", lexer="basic", transformer=_Builder(),
        lexer_callbacks={"NAME": _retype_name, "QUOTED": _check_quoted},
    )


# --- error translation ------------------------------------------------------------------------

def _describe_expected(terminals: Iterable[str]) -> tuple[str, list[str]]:
    """A phrase for what the parser expected and the list of human-readable token names."""
    terminals = set(terminals)
    parts: list[str] = []
    names: list[str] = []
    if terminals & _OPERAND_TERMINALS:
        parts.append(_OPERAND)
        names += _OPERAND_NAMES
    binary = [_BINARY_NAMES[t] for t in sorted(terminals) if t in _BINARY_NAMES]
    names += binary
    if len(binary) > 3:
        parts.append("a binary operator")
    else:
        parts += binary
    for t, name in _OTHER_NAMES.items():
        if t in terminals:
            parts.append(name)
            names.append(name)
    if not parts:
        return "something else", names
    phrase = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " or " + parts[-1]
    return phrase, names


def _acceptable(exc: UnexpectedToken) -> set[str]:
    """The terminals really acceptable at the error (LALR's table over-approximates)."""
    try:
        accepted = exc.interactive_parser.accepts()
    except Exception:  # older Lark or an odd state: fall back to the table's lookaheads
        return set(exc.expected)
    return set(accepted) or set(exc.expected)


def _from_lark(exc: LarkError, original: str, blanked: str) -> ParseError:
    """Translate a Lark exception into a ParseError on the original text."""
    if isinstance(exc, UnexpectedCharacters):
        char = blanked[exc.pos_in_stream] if exc.pos_in_stream < len(blanked) else ""
        if char == '"':
            return ParseError("unterminated quoted atom: '\"' without a closing '\"'",
                              original, exc.line, exc.column, '"', ["'\"'"])
        return ParseError(f"unexpected character {char!r}; it is not part of the LTL syntax",
                          original, exc.line, exc.column, char,
                          ["atom", "constant", "operator", "'('", "')'"])
    if isinstance(exc, UnexpectedToken):
        phrase, names = _describe_expected(_acceptable(exc))
        tok = exc.token
        if tok.type == "$END":
            line, column = _position(blanked, len(blanked.rstrip()))
            found, shown = "end of input", "end of input"
        else:
            line, column = tok.line, tok.column
            found = original[tok.start_pos:tok.end_pos]
            shown = repr(found)
        return ParseError(f"unexpected {shown}; expected {phrase}",
                          original, line, column, found, names)
    if isinstance(exc, UnexpectedEOF):
        phrase, names = _describe_expected(exc.expected)
        line, column = _position(blanked, len(blanked.rstrip()))
        return ParseError(f"unexpected end of input; expected {phrase}",
                          original, line, column, "end of input", names)
    return ParseError(f"cannot parse: {exc}", original, 1, 1, "", [])


# --- public entry point --------------------------------------------------------------------------

def parse(text: str) -> Formula:
    """Parse an LTL formula in Spot's syntax; raises ParseError with line/column on bad input."""
    if not isinstance(text, str):
        raise TypeError(f"parse() expects a str, got {type(text).__name__}: {text!r:.80}")
    return _parse_cached(text)


@lru_cache(maxsize=4096)
def _parse_cached(text: str) -> Formula:
    return parse_uncached(text)


def parse_uncached(text: str) -> Formula:
    """``parse`` without the result cache (used to measure parsing speed)."""
    blanked = _blank_comments(text)
    try:
        return _lark().parse(blanked)
    except _LexError as exc:
        line, column = exc.token.line, exc.token.column + exc.offset
        found = str(exc.token)[exc.offset:] if exc.offset else str(exc.token)
        raise ParseError(exc.reason, text, line, column, found, exc.expected) from None
    except LarkError as exc:
        raise _from_lark(exc, text, blanked) from None
