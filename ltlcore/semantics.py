"""Trace semantics: LTL on lasso words ``u v^omega`` and LTLf on finite traces.

Both evaluators work bottom-up over the formula DAG (no recursion, no automata). Each
subformula gets a bit vector over the word's positions, held in a Python int (bit ``i``
set iff the suffix starting at position ``i`` satisfies it), so every operator is a few
big-integer operations. Until is a least fixpoint computed by pointer doubling on a
linear word; on a lasso the loop is unrolled once so that every witness is in reach.
See docs/ltlcore.md for the conventions.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

from .formula import Formula, Op

# Enum attribute access costs ~150 ns in CPython 3.11; the evaluator compares module globals.
_AP, _TRUE, _FALSE, _NOT, _AND, _OR, _XOR, _IMPLIES, _IFF = (
    Op.AP, Op.TRUE, Op.FALSE, Op.NOT, Op.AND, Op.OR, Op.XOR, Op.IMPLIES, Op.IFF
)
_X, _XS, _F, _G, _U, _R, _W, _M = (
    Op.NEXT, Op.STRONG_NEXT, Op.EVENTUALLY, Op.ALWAYS,
    Op.UNTIL, Op.RELEASE, Op.WEAK_UNTIL, Op.STRONG_RELEASE,
)


def as_assignment(letter: object, where: str = "assignment") -> frozenset[str]:
    """``letter`` as a frozenset of atom names; rejects a bare str (an iterable of characters)."""
    if isinstance(letter, frozenset):
        if all(isinstance(a, str) for a in letter):
            return letter
    elif isinstance(letter, str):
        raise TypeError(
            f"{where} must be a set of atom names, got the str {letter!r}; "
            f"write {{{letter!r}}} for one atom or {set(letter)!r} for one atom per character"
        )
    elif isinstance(letter, Formula):
        raise TypeError(f"{where} must be a set of atom names, got the formula {letter}")
    elif isinstance(letter, Mapping):
        raise TypeError(
            f"{where} must be the set of true atoms, got a mapping {letter!r}; "
            "use {k for k, v in d.items() if v}"
        )
    elif not isinstance(letter, Iterable):
        raise TypeError(
            f"{where} must be a set (iterable) of atom names, "
            f"got {type(letter).__name__}: {letter!r}"
        )
    letter = frozenset(letter)
    bad = [a for a in letter if not isinstance(a, str)]
    if bad:
        raise TypeError(f"{where} must contain atom names (str), got {bad[0]!r}")
    return letter


def _as_word(letters: object, what: str) -> tuple[frozenset[str], ...]:
    """A sequence of assignments as a tuple of frozensets, with errors naming the position."""
    if isinstance(letters, (str, Formula)) or not isinstance(letters, Iterable):
        raise TypeError(
            f"{what} must be a sequence of assignments (sets of atom names), got "
            f"{type(letters).__name__}: {letters!r}"
        )
    return tuple(as_assignment(x, f"{what}[{i}]") for i, x in enumerate(letters))


@dataclass(frozen=True)
class Lasso:
    """The infinite word ``prefix · loop^omega`` (``loop`` non-empty).

    ``prefix`` and ``loop`` are sequences of assignments (sets of atom names); anything else
    is refused with an error naming the position, hence the ``object`` parameters.
    """

    prefix: tuple[frozenset[str], ...]
    loop: tuple[frozenset[str], ...]

    def __init__(self, prefix: object = (), loop: object = ()) -> None:
        object.__setattr__(self, "prefix", _as_word(prefix, "prefix"))
        object.__setattr__(self, "loop", _as_word(loop, "loop"))
        if not self.loop:
            raise ValueError("a lasso's loop must be non-empty (the word u v^omega needs v)")

    @classmethod
    def _trusted(cls, prefix: tuple[frozenset[str], ...], loop: tuple[frozenset[str], ...],
                 ) -> Lasso:
        """Build from already-validated tuples of frozensets (no checks; internal use)."""
        word = object.__new__(cls)
        object.__setattr__(word, "prefix", prefix)
        object.__setattr__(word, "loop", loop)
        return word

    def __len__(self) -> int:
        """Number of distinct positions ``|u| + |v|``."""
        return len(self.prefix) + len(self.loop)

    def letter(self, i: int) -> frozenset[str]:
        """The assignment at position ``i`` of the infinite word."""
        p = len(self.prefix)
        return self.prefix[i] if i < p else self.loop[(i - p) % len(self.loop)]

    def tail(self) -> Lasso:
        """The suffix ``sigma[1:]``, again as a lasso."""
        return self.suffix(1)

    def suffix(self, i: int) -> Lasso:
        """The suffix from position ``i``, again as a lasso."""
        p, m = len(self.prefix), len(self.loop)
        if i <= p:
            return Lasso._trusted(self.prefix[i:], self.loop)
        r = (i - p) % m
        return Lasso._trusted((), self.loop[r:] + self.loop[:r])

    def unroll(self, length: int) -> list[frozenset[str]]:
        """The first ``length`` letters."""
        return [self.letter(i) for i in range(length)]


# --- bit-vector operators -------------------------------------------------------------


def _linear_until(a: int, b: int) -> int:
    """``a U b`` on a linear word whose positions past the end satisfy nothing.

    Pointer doubling: ``z`` = witness within distance < k, ``p`` = ``a`` all over the next k.
    """
    z, p, k = b, a, 1
    while p:
        z |= p & (z >> k)
        p &= p >> k
        k <<= 1
    return z


def _atom_bits(f: Formula, word: Sequence[frozenset[str]]) -> dict[str, int]:
    """For each atom of ``f``, the bit vector of the positions where it is true."""
    atoms = f.atoms
    bits = dict.fromkeys(atoms, 0)
    for i, letter in enumerate(word):
        for name in atoms.intersection(letter):
            bits[name] |= 1 << i
    return bits


def _bits(
    f: Formula,
    atom_bits: dict[str, int],
    mask: int,
    until: Callable[[int, int], int],
    weak_next: Callable[[int], int],
    strong_next: Callable[[int], int],
) -> int:
    """Bit vector of ``f`` given the word's atoms and its next/until operators."""
    val: dict[int, int] = {}
    for node in f.subformulas():
        op = node.op
        kids = [val[id(c)] for c in node.children]
        if op is _AP:
            assert node.name is not None  # atoms are the nodes with a name
            r = atom_bits[node.name]
        elif op is _TRUE:
            r = mask
        elif op is _FALSE:
            r = 0
        elif op is _NOT:
            r = mask ^ kids[0]
        elif op is _AND:
            r = mask
            for k in kids:
                r &= k
        elif op is _OR:
            r = 0
            for k in kids:
                r |= k
        elif op is _XOR:
            r = kids[0] ^ kids[1]
        elif op is _IMPLIES:
            r = (mask ^ kids[0]) | kids[1]
        elif op is _IFF:
            r = mask ^ kids[0] ^ kids[1]
        elif op is _X:
            r = weak_next(kids[0])
        elif op is _XS:
            r = strong_next(kids[0])
        elif op is _F:
            r = until(mask, kids[0])
        elif op is _G:
            r = mask ^ until(mask, mask ^ kids[0])
        elif op is _U:
            r = until(kids[0], kids[1])
        elif op is _R:
            r = mask ^ until(mask ^ kids[0], mask ^ kids[1])
        elif op is _W:
            a, b = kids
            r = until(a, b) | (mask ^ until(mask, mask ^ a))
        elif op is _M:
            a, b = kids
            r = until(b, a & b)
        else:  # pragma: no cover - Op is closed
            raise ValueError(f"unknown operator {op!r}")
        val[id(node)] = r
    return val[id(f)]


def _check_formula(f: object) -> Formula:
    if not isinstance(f, Formula):
        raise TypeError(f"expected a Formula, got {type(f).__name__}: {f!r}")
    return f


def _lasso_of(prefix: object, loop: object) -> Lasso:
    if isinstance(prefix, Lasso):
        if loop is not None:
            raise TypeError("pass either a Lasso or prefix= and loop=, not both")
        return prefix
    if loop is None:
        raise ValueError("evaluate needs a non-empty loop= (the word is prefix · loop^omega)")
    return Lasso(prefix, loop)


def _repeat(block: int, width: int, count: int) -> int:
    """``block`` copied ``count`` times at a stride of ``width`` bits (``block < 2**width``)."""
    return block * (((1 << (width * count)) - 1) // ((1 << width) - 1))


def _pack(chunks: list[int], width: int) -> int:
    """Concatenate ``width``-bit chunks (chunk ``j`` at bit ``j*width``) in O(N log count)."""
    while len(chunks) > 1:
        pairs = [chunks[i] | (chunks[i + 1] << width) for i in range(0, len(chunks) - 1, 2)]
        if len(chunks) % 2:
            pairs.append(chunks[-1])
        chunks, width = pairs, width * 2
    return chunks[0] if chunks else 0


class _ShapeGroup:
    """Same-shaped lassos laid side by side in one bit vector, with their atoms cached.

    Lasso ``j`` occupies bits ``j*width .. j*width+n-1``; after them come ``|v|`` bits
    where until unrolls the loop and one zero bit that stops chains leaking into ``j+1``.
    """

    def __init__(self, words: list[Lasso]) -> None:
        self.words = words
        self.p, self.m = len(words[0].prefix), len(words[0].loop)
        self.n = self.p + self.m
        self.width = self.n + self.m + 1
        count = len(words)
        self.mask = _repeat((1 << self.n) - 1, self.width, count)
        self.firsts = _repeat(1, self.width, count)
        self.loops = _repeat((1 << self.m) - 1, self.width, count)
        self._atoms: dict[str, int] = {}

    def atom(self, name: str) -> int:
        """Packed bit vector of the positions where atom ``name`` is true."""
        bits = self._atoms.get(name)
        if bits is None:
            chunks = []
            for w in self.words:
                c = 0
                for i, letter in enumerate(w.prefix + w.loop):
                    if name in letter:
                        c |= 1 << i
                chunks.append(c)
            bits = self._atoms[name] = _pack(chunks, self.width)
        return bits

    def vector(self, f: Formula) -> int:
        """Truth vector of ``f`` on every lasso of the group at once."""
        p, n, mask, firsts, loops = self.p, self.n, self.mask, self.firsts, self.loops
        last = n - 1

        def nxt(s: int) -> int:
            return ((s >> 1) & mask) | (((s >> p) & firsts) << last)

        def until(a: int, b: int) -> int:
            # one extra copy of the loop after each lasso: every witness is within one period
            a |= ((a >> p) & loops) << n
            b |= ((b >> p) & loops) << n
            return _linear_until(a, b) & mask

        atom_bits = {name: self.atom(name) for name in f.atoms}
        return _bits(f, atom_bits, mask, until, nxt, nxt)


def _as_lasso(word: object) -> Lasso:
    if isinstance(word, Lasso):
        return word
    if isinstance(word, tuple) and len(word) == 2:
        return Lasso(*word)
    raise TypeError(f"expected a Lasso or a (prefix, loop) pair, got {word!r}")


class LassoBatch:
    """A fixed collection of lasso words on which many formulas are evaluated quickly.

    Same-shaped words share one bit vector per subformula and atom vectors are cached,
    so checking many formulas against thousands of lassos stays cheap.
    """

    def __init__(self, words: Iterable[object]) -> None:
        self.words = [_as_lasso(w) for w in words]
        shapes: dict[tuple[int, int], list[int]] = {}
        for i, w in enumerate(self.words):
            shapes.setdefault((len(w.prefix), len(w.loop)), []).append(i)
        self._groups = [
            (idx, _ShapeGroup([self.words[i] for i in idx])) for idx in shapes.values()
        ]

    def __len__(self) -> int:
        return len(self.words)

    def evaluate(self, f: Formula) -> list[bool]:
        """``[evaluate(f, w) for w in self.words]``."""
        _check_formula(f)
        out = [False] * len(self.words)
        for idx, group in self._groups:
            width = group.width
            raw = group.vector(f).to_bytes((width * len(idx) + 7) // 8, "little")
            for j, i in enumerate(idx):
                k = j * width
                out[i] = bool(raw[k >> 3] >> (k & 7) & 1)
        return out

    def counterexample(self, f: Formula, g: Formula) -> Lasso | None:
        """A word of the batch, or a suffix of one, satisfying exactly one of ``f`` and ``g``."""
        _check_formula(f)
        _check_formula(g)
        for _, group in self._groups:
            diff = group.vector(f) ^ group.vector(g)
            if diff:
                k = (diff & -diff).bit_length() - 1
                return group.words[k // group.width].suffix(k % group.width)
        return None


def truth_vector(f: Formula, prefix: object = (), loop: object = None) -> int:
    """Bit ``i`` set iff the suffix of ``prefix · loop^omega`` from position ``i`` satisfies ``f``.

    Positions are ``0 .. |u|+|v|-1``; ``prefix`` may also be a :class:`Lasso`.
    """
    _check_formula(f)
    return _ShapeGroup([_lasso_of(prefix, loop)]).vector(f)


def evaluate(f: Formula, prefix: object = (), loop: object = None) -> bool:
    """Whether the infinite word ``prefix · loop^omega`` satisfies ``f`` (LTL)."""
    return bool(truth_vector(f, prefix, loop) & 1)


def evaluate_many(f: Formula, words: Iterable[object]) -> list[bool]:
    """``[evaluate(f, w) for w in words]`` (Lassos or ``(prefix, loop)`` pairs), batched."""
    return LassoBatch(words).evaluate(f)


def find_counterexample(f: Formula, g: Formula, words: Iterable[object]) -> Lasso | None:
    """A lasso (one of ``words`` or a suffix of one) satisfying exactly one of ``f``, ``g``.

    All positions are compared, so suffixes of the given words are searched too; ``None``
    if ``f`` and ``g`` agree on all of them.
    """
    return LassoBatch(words).counterexample(f, g)


def all_lassos(atoms: Iterable[str], max_prefix: int, max_loop: int) -> Iterator[Lasso]:
    """Every lasso over subsets of ``atoms`` with ``|u| <= max_prefix``, ``|v| <= max_loop``."""
    names = sorted(set(atoms))
    letters = [frozenset(x for j, x in enumerate(names) if bits >> j & 1)
               for bits in range(1 << len(names))]
    for p in range(max_prefix + 1):
        for m in range(1, max_loop + 1):
            for word in itertools.product(letters, repeat=p + m):
                yield Lasso._trusted(word[:p], word[p:])


def truth_vector_finite(f: Formula, trace: object) -> int:
    """Bit ``i`` set iff the finite suffix ``trace[i:]`` satisfies ``f`` (LTLf)."""
    _check_formula(f)
    word = _as_word(trace, "trace")
    n = len(word)
    if n == 0:
        raise ValueError("LTLf traces must be non-empty (there is no empty-trace semantics)")
    mask = (1 << n) - 1
    last_bit = 1 << (n - 1)

    def weak_next(s: int) -> int:
        return (s >> 1) | last_bit

    def strong_next(s: int) -> int:
        return s >> 1

    return _bits(f, _atom_bits(f, word), mask, _linear_until, weak_next, strong_next)


def evaluate_finite(f: Formula, trace: object) -> bool:
    """Whether the non-empty finite trace satisfies ``f`` (LTLf; ``X`` weak, ``X[!]`` strong)."""
    return bool(truth_vector_finite(f, trace) & 1)
