"""Propositional edge guards: cubes, small DNFs from sets of letters, and their text forms.

A *letter* is a bit mask over an automaton's sorted atoms (bit ``i``: atom ``i`` is true).
A *cube* ``(pos, neg)`` is the conjunction of the atoms in ``pos`` and the negations of the
atoms in ``neg``; ``(0, 0)`` is ``true``. A guard is a DNF: a tuple of cubes (empty: false).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

__all__ = ["Cube", "cube_holds", "letter_of", "mask_of", "project_mask", "minimal_dnf", "dnf_text",
           "local_to_global"]

Cube = tuple[int, int]


def cube_holds(cube: Cube, letter: int) -> bool:
    """Whether the letter (a mask) satisfies the cube."""
    pos, neg = cube
    return letter & pos == pos and not letter & neg


def mask_of(letter: Iterable[str], index: dict[str, int]) -> int:
    """The mask of a set of atoms (atoms outside ``index`` are ignored)."""
    m = 0
    for a in letter:
        i = index.get(a)
        if i is not None:
            m |= 1 << i
    return m


def project_mask(mask: int, bits: Sequence[int]) -> int:
    """The global letter ``mask`` restricted to ``bits`` (bit ``i`` of the result: ``bits[i]``)."""
    local = 0
    for i, g in enumerate(bits):
        if mask >> g & 1:
            local |= 1 << i
    return local


def letter_of(mask: int, atoms: Sequence[str]) -> frozenset[str]:
    """The set of atoms whose bits are set in ``mask``."""
    return frozenset(a for i, a in enumerate(atoms) if mask >> i & 1)


def _prime_implicants(minterms: set[int], nvars: int) -> set[tuple[int, int]]:
    """Quine–McCluskey: the prime implicants ``(value, free-bits)`` of the minterm set."""
    current = {(m, 0) for m in minterms}
    primes: set[tuple[int, int]] = set()
    while current:
        merged: set[tuple[int, int]] = set()
        used: set[tuple[int, int]] = set()
        for value, free in current:
            for i in range(nvars):
                bit = 1 << i
                if free & bit or value & bit:
                    continue
                partner = (value | bit, free)
                if partner in current:
                    merged.add((value, free | bit))
                    used.add((value, free))
                    used.add(partner)
        primes |= current - used
        current = merged
    return primes


def _covered(value: int, free: int) -> list[int]:
    """The minterms of an implicant (all settings of its free bits)."""
    out = []
    sub = free
    while True:
        out.append(value | sub)
        if sub == 0:
            return out
        sub = (sub - 1) & free


def minimal_dnf(minterms: Iterable[int], nvars: int) -> tuple[Cube, ...]:
    """A small DNF (prime implicants, essential ones first, then a greedy cover).

    Exact prime generation, greedy cover: small, not always the minimum. ``nvars`` local
    variables; returned cubes use the same bit positions.
    """
    todo = set(minterms)
    full = (1 << nvars) - 1
    if not todo:
        return ()
    if len(todo) == 1 << nvars:
        return ((0, 0),)
    primes = sorted(_prime_implicants(todo, nvars), key=lambda p: (-bin(p[1]).count("1"), p))
    covers = {p: set(_covered(*p)) for p in primes}
    chosen: list[tuple[int, int]] = []
    for m in sorted(todo):  # essential primes: the only cover of some minterm
        owners = [p for p in primes if m in covers[p]]
        if len(owners) == 1 and owners[0] not in chosen:
            chosen.append(owners[0])
    for p in chosen:
        todo -= covers[p]
    while todo:
        best = max(primes, key=lambda p: len(covers[p] & todo))
        chosen.append(best)
        todo -= covers[best]
    return tuple(sorted((value, full & ~free & ~value) for value, free in chosen))


def local_to_global(cube: Cube, bits: Sequence[int]) -> Cube:
    """Re-index a cube over local variables ``0..k-1`` to the global bit ``bits[i]``."""
    pos, neg = cube
    gpos = gneg = 0
    for i, g in enumerate(bits):
        if pos >> i & 1:
            gpos |= 1 << g
        if neg >> i & 1:
            gneg |= 1 << g
    return gpos, gneg


def _literals(cube: Cube, names: Sequence[str], negation: str) -> list[str]:
    pos, neg = cube
    out = []
    for i, name in enumerate(names):
        if pos >> i & 1:
            out.append(name)
        elif neg >> i & 1:
            out.append(negation + name)
    return out


def dnf_text(dnf: Sequence[Cube], names: Sequence[str], style: str = "spot") -> str:
    """The guard as text: ``spot`` (``a & !b | c``), ``hoa`` (names are AP numbers: ``0&!1``)
    or ``rm`` (reward machines: ``a&!b|c``, ``True``/``False``)."""
    true, false, conj, disj = {
        "spot": ("1", "0", " & ", " | "), "hoa": ("t", "f", "&", " | "),
        "rm": ("True", "False", "&", "|"),
    }[style]
    if not dnf:
        return false
    cubes = []
    for cube in dnf:
        lits = _literals(cube, names, "!")
        if not lits:
            return true
        cubes.append(conj.join(lits))
    return disj.join(cubes)
