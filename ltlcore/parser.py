"""Parser for LTL in Spot's infix syntax, built on a Lark LALR grammar (grammars/ltl.lark).

Formulas are built by an inline transformer while LALR parses, on its explicit stack, so
input nested tens of thousands of levels deep parses without recursion. Every error is a
:class:`ParseError` with a 1-based line and column, what was found and what was expected.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Iterator
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import cast

from lark import Lark, Token, Transformer
from lark.exceptions import (
    LarkError,
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedToken,
)

from .formula import FALSE, OPS, TRUE, Atom, Formula, Op, OpInfo
from .lexer import LETTER_OPS, UNARY_LETTERS, spot_tokens

__all__ = ["ParseError", "as_formula", "parse", "parse_uncached"]

_ESCAPE = re.compile(r"\\(.)", re.S)
_OPERATORS = [info for info in OPS.values() if info.arity > 0]
_XOR_WORD = OPS[Op.XOR].spot

_OPERAND = "a formula (atom, constant, '(' or a unary operator)"
_OPERAND_NAMES = ("atom", "constant", "'('", "unary operator")
_OPERAND_TERMINALS = frozenset(
    {"NAME", "QUOTED", "TRUE", "FALSE", "LPAR"}
    | {info.terminal for info in _OPERATORS if info.arity == 1}
)
_BINARY_NAMES = {info.terminal: f"'{info.spot}'" for info in _OPERATORS if info.arity == 2}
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

    def __reduce__(self):  # picklable, e.g. across worker processes
        return (type(self), (self.reason, self.text, self.line, self.column, self.found,
                             self.expected))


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


# --- comments ------------------------------------------------------------------------------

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


# --- postlexer: Spot's reading of names -------------------------------------------------------

class _LexError(Exception):
    """Raised by the postlexer; turned into a ParseError where the text is known."""

    def __init__(self, reason: str, token: Token, expected: list[str]) -> None:
        super().__init__(reason)
        self.reason, self.token, self.expected = reason, token, expected


def _piece(tok: Token, type_: str, start: int, end: int) -> Token:
    """A sub-token of ``tok`` covering ``tok[start:end]`` (NAME runs never span lines)."""
    assert tok.start_pos is not None and tok.column is not None  # the lexer's tokens have both
    return Token(type_, str(tok)[start:end], tok.start_pos + start, tok.line,
                 tok.column + start, tok.line, tok.column + end, tok.start_pos + end)


class _SpotPostLexer:
    """Splits NAME runs as Spot does, tracks its after-atom state, and builds ``X[!]``."""

    always_accept = ("NAME", "STRONG_MARK")

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        after_atom = False
        pending: Token | None = None  # a letter X that a following `[!]` makes strong
        for tok in stream:
            if tok.type == "STRONG_MARK" and pending is not None:
                yield Token("_STRONG_NEXT", "X" + str(tok), pending.start_pos, pending.line,
                            pending.column, tok.end_line, tok.end_column, tok.end_pos)
                pending, after_atom = None, False
                continue
            if pending is not None:
                yield pending
                pending = None
            pieces = self._split(tok, after_atom) if tok.type == "NAME" else [tok]
            for piece in pieces:
                if pending is not None:
                    yield pending
                    pending = None
                if piece.type == "_NEXT" and piece == "X":
                    pending = piece
                else:
                    yield piece
            after_atom = pieces[-1].type in ("NAME", "QUOTED", "RPAR")
        if pending is not None:
            yield pending

    @staticmethod
    def _split(tok: Token, after_atom: bool) -> list[Token]:
        value = str(tok)
        if not after_atom and value[0] not in UNARY_LETTERS and value not in LETTER_OPS \
                and value != _XOR_WORD and value.lower() not in ("true", "false"):
            return [tok]  # fast path: the whole run is one atom
        pieces = []
        for type_, start, end in spot_tokens(value, after_atom):
            if type_ == "?":
                piece = _piece(tok, "NAME", start, end)
                raise _LexError(f"unexpected character {value[start]!r}; it is not part of the "
                                "LTL syntax", piece,
                                ["atom", "constant", "operator", "'('", "')'"])
            pieces.append(_piece(tok, type_, start, end))
        return pieces


def _rule_name(info: OpInfo) -> str:
    """The grammar's alias of the operator's rule (``not_`` where the word is a keyword)."""
    return info.word + "_" if info.word in ("not", "next", "and", "or") else info.word


def _reduction(info: OpInfo) -> Callable[[Transformer, list], Formula]:
    """The transformer callback of one operator rule: its builder over the operands."""
    build = info.builder
    if info.assoc == "nary":
        return lambda self, c: build(c)
    return lambda self, c: build(*c)


class _Builder(Transformer):
    """Builds interned Formula objects from LALR reductions (no parse tree is made).

    One callback per operator comes from ``formula.OPS`` (see ``_reduction``).
    """

    def atom(self, c):
        return Atom(str(c[0]))

    def quoted_atom(self, c):
        name = _ESCAPE.sub(r"\1", str(c[0])[1:-1])
        if not name:
            raise _LexError("empty quoted atom '\"\"'; an atom needs a name", c[0], ["atom"])
        return Atom(name)

    def true(self, _c):
        return TRUE

    def false(self, _c):
        return FALSE


for _info in _OPERATORS:
    setattr(_Builder, _rule_name(_info), _reduction(_info))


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
        postlex=_SpotPostLexer(),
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
        # lark declares pos_in_stream None on the base class; this subclass sets the int offset
        pos = cast(int, exc.pos_in_stream)
        char = blanked[pos] if pos < len(blanked) else ""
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


def as_formula(value: Formula | str) -> Formula:
    """A Formula as is, a string parsed; anything else is a TypeError (APIs taking either)."""
    if isinstance(value, Formula):
        return value
    if isinstance(value, str):
        return parse(value)
    raise TypeError(f"expected a Formula or a formula string, got {type(value).__name__}: "
                    f"{value!r:.80}")


@lru_cache(maxsize=4096)
def _parse_cached(text: str) -> Formula:
    return parse_uncached(text)


def parse_uncached(text: str) -> Formula:
    """``parse`` without the result cache (used to measure parsing speed)."""
    blanked = _blank_comments(text)
    try:
        # lark types parse() as returning a tree; with a transformer it returns its result
        return cast(Formula, _lark().parse(blanked))
    except _LexError as exc:
        tok = exc.token
        assert tok.line is not None and tok.column is not None  # the lexer's tokens have both
        raise ParseError(exc.reason, text, tok.line, tok.column, str(tok), exc.expected) from None
    except LarkError as exc:
        raise _from_lark(exc, text, blanked) from None
