"""Rewrite-rule LTL simplifier: an equivalent, never larger, canonical formula.

``simplify(f)`` normalizes bottom-up without recursion over the input: every distinct
subformula is rewritten once by *smart constructors* (``_Simplifier.norm``) that assume
normal children and return a normal node (a node the rules map to itself), so the result
is a fixpoint and ``simplify(simplify(f)) is simplify(f)``. The rule list, with proofs
and the finite-trace (LTLf) marks, is in ``docs/ltlcore.md``.

Rules that would recurse deeply (merging ``X a | X b`` into ``X(a | b)``, implication
checks, pushing a negation through a large operand list) are gated on the height or
number of the operands, so their result depends only on the formula, never on the
recursion depth or on what is cached: the output is deterministic.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import NamedTuple

from .formula import (
    FALSE,
    NARY,
    OPS,
    TEMPORAL,
    TRUE,
    Always,
    Eventually,
    Formula,
    Implies,
    Next,
    Not,
    Op,
    Release,
    StrongNext,
    StrongRelease,
    Until,
    WeakUntil,
)

# Quadratic rules (pairwise implication / contradiction) only on at most this many operands.
PAIRWISE_CAP = 16
# Rules that rebuild below the node (merges, negation inside complement checks) only when
# the operands are at most this high; bounds the Python recursion depth of the rules.
MERGE_HEIGHT = 48
# Syntactic implication is only attempted when the two heights sum to at most this.
IMPLICATION_HEIGHT = 64
# Complement tests (x & y false because x -> !y) only on operands at most this high.
COMPLEMENT_HEIGHT = 6
# Candidate operands checked before a linear absorption walk is skipped as hopeless.
CONTAIN_CHECKS = 32
# Node visits per operand in the linear absorption walk.
WALK_BUDGET = 512
# Above this many cached entries all caches are dropped (results never depend on them).
CACHE_LIMIT = 400_000

# negation pushed through & | F G U R W M by the table's duals; X, X[!], xor, <-> and -> have
# rules of their own (see _Simplifier.negate)
_DUAL: dict[Op, Op] = {op: dual for op in (NARY | TEMPORAL) - {Op.NEXT, Op.STRONG_NEXT}
                       if (dual := OPS[op].dual) is not None}
_BUILD: dict[Op, Callable[..., Formula]] = {
    op: info.builder for op, info in OPS.items() if info.arity > 0}
# (wrapper, partner op, partner side equal to the wrapped operand, fused op)
_FUSE_AND = ((Op.EVENTUALLY, Op.WEAK_UNTIL, 1, Op.UNTIL),  # F b & a W b = a U b
             (Op.EVENTUALLY, Op.RELEASE, 0, Op.STRONG_RELEASE))  # F a & a R b = a M b
_FUSE_OR = ((Op.ALWAYS, Op.UNTIL, 0, Op.WEAK_UNTIL),  # G a | a U b = a W b
            (Op.ALWAYS, Op.STRONG_RELEASE, 1, Op.RELEASE))  # G b | a M b = a R b
_BINARY_TEMPORAL = frozenset({Op.UNTIL, Op.RELEASE, Op.WEAK_UNTIL, Op.STRONG_RELEASE})


_NO_ATOMS: frozenset[str] = frozenset()
class _Flags(NamedTuple):
    """What the simplifier knows of a node, computed once (see ``_Simplifier._flags_one``)."""

    eventual: bool
    universal: bool
    constant_free: bool
    need: frozenset[str]  # atoms an implied formula must share (see ``implies``)
    node: Formula  # the node itself, which keeps its id valid while cached
    all_true: bool  # the value on the word where every atom is always true
    all_false: bool  # the value on the word where every atom is always false


def _sort_key(f: Formula) -> tuple[int, int, str, int]:
    return f.sort_key()


class _Simplifier:
    """One simplifier per semantics (infinite words, or finite traces with ``finite``)."""

    def __init__(self, finite: bool, prefilter: bool = True) -> None:
        self.finite = finite
        # the cheap necessary conditions that skip doomed implication checks and walks;
        # they never change a result (False only for tests comparing against them)
        self.prefilter = prefilter
        self.normal: dict[Formula, Formula] = {}  # node -> its normal form (normal -> itself)
        self.negated: dict[Formula, Formula] = {}  # normal node -> normal form of its negation
        self.flags: dict[int, _Flags] = {}  # id(node) -> flags (see _flags_one)
        self.implied: dict[tuple[int, int], bool] = {}  # (id(f), id(g)) -> f implies g
        self.alive: list[tuple[Formula, Formula]] = []  # the pairs keyed in ``implied``
        self.handlers: dict[Op, Callable[..., Formula]] = {
            op: getattr(self, "rules_" + op.name.lower())
            for op in _BUILD if op not in (Op.AND, Op.OR, Op.NOT)}

    # ----------------------------------------------------------------- driver
    def clear(self) -> None:
        """Drop every cache (results never depend on them)."""
        self.normal.clear()
        self.negated.clear()
        self.flags.clear()
        self.implied.clear()
        self.alive.clear()

    def simplify(self, f: Formula) -> Formula:
        """Normal form of ``f``: iterative post-order, skipping already-normalized subtrees."""
        normal = self.normal
        hit = normal.get(f)
        if hit is not None:
            return hit
        if len(normal) + len(self.implied) + len(self.flags) > CACHE_LIMIT:
            self.clear()
        stack: list[tuple[Formula, bool]] = [(f, False)]
        while stack:
            node, expanded = stack.pop()
            if node in normal:
                continue
            if expanded or not node.children:
                if not node.children:
                    normal[node] = node
                    continue
                kids = tuple(normal[c] for c in node.children)
                if all(k is c for k, c in zip(kids, node.children)):
                    normal[node] = self._norm_raw(node)  # children already normal
                else:
                    normal[node] = self.norm(node.op, kids)
            else:
                stack.append((node, True))
                stack.extend((c, False) for c in node.children if c not in normal)
        return normal[f]

    def norm(self, op: Op, kids: tuple[Formula, ...]) -> Formula:
        """Smart constructor: normal form of ``op(kids)`` for normal ``kids``."""
        return self._norm_raw(_BUILD[op](*kids))

    def _norm_raw(self, raw: Formula) -> Formula:
        """Normal form of ``raw``, whose children are normal."""
        hit = self.normal.get(raw)
        if hit is not None:
            return hit
        result = self._settle(raw)
        self.normal[raw] = result
        return result

    def _settle(self, raw: Formula) -> Formula:
        """Apply the rules at the root until they map the node to itself (a local fixpoint)."""
        current = raw
        for _ in range(16):
            if not current.children:
                break
            nxt = self.rules(current)
            if nxt.size > current.size:  # never larger: keep the smaller form
                nxt = current
            if nxt is current:
                self.normal[current] = current
                break
            hit = self.normal.get(nxt)
            if hit is not None and self.normal.get(hit) is hit:
                current = hit
                break
            current = nxt
        return current

    def is_normal(self, f: Formula) -> bool:
        return self.normal.get(f) is f

    # ------------------------------------------------------------ dispatcher
    def rules(self, f: Formula) -> Formula:
        """One rewrite step at the root of ``f`` (children already normal)."""
        op = f.op
        if op is Op.AND or op is Op.OR:
            return self.rules_nary(op, f.children, f)
        if op is Op.NOT:
            return self.negate(f.children[0])
        return self.handlers[op](*f.children)

    # --------------------------------------------------------------- negation
    def negate(self, x: Formula) -> Formula:
        """Normal form of ``!x`` for normal ``x`` (negation pushed down where not larger)."""
        memo = self.negated
        hit = memo.get(x)
        if hit is not None:
            return hit
        stack: list[tuple[Formula, bool]] = [(x, False)]
        while stack:
            node, expanded = stack.pop()
            if node in memo:
                continue
            deps = self._negation_deps(node)
            if expanded or not deps:
                memo[node] = self._negate_one(node)
            else:
                stack.append((node, True))
                stack.extend((c, False) for c in deps if c not in memo)
        return memo[x]

    def _negation_deps(self, node: Formula) -> tuple[Formula, ...]:
        if node.op in _DUAL or node.op in (Op.NEXT, Op.STRONG_NEXT):
            return node.children
        if node.op is Op.IMPLIES:
            return node.children[1:]
        return ()

    def _negate_one(self, node: Formula) -> Formula:
        op = node.op
        if op is Op.TRUE:
            return FALSE
        if op is Op.FALSE:
            return TRUE
        if op is Op.NOT:
            return node.children[0]
        if op is Op.XOR:
            return self.norm(Op.IFF, node.children)
        if op is Op.IFF:
            return self.norm(Op.XOR, node.children)
        if op is Op.IMPLIES:  # !(a -> b) = a & !b
            return self.norm(Op.AND, (node.children[0], self.negated[node.children[1]]))
        plain = Not(node)
        if op is Op.AP:
            return plain
        if op in (Op.NEXT, Op.STRONG_NEXT):
            dual = (Op.STRONG_NEXT if op is Op.NEXT else Op.NEXT) if self.finite else Op.NEXT
        else:
            dual = _DUAL[op]
        pushed = self.norm(dual, tuple(self.negated[c] for c in node.children))
        return pushed if pushed.size <= plain.size else plain

    # ------------------------------------------------------------------ flags
    def eventual(self, f: Formula) -> bool:
        """Purely eventual: ``F f`` is equivalent to ``f`` (syntactic sufficient test)."""
        hit = self.flags.get(id(f))
        return (hit if hit is not None else self._flags(f)).eventual

    def universal(self, f: Formula) -> bool:
        """Purely universal: ``G f`` is equivalent to ``f`` (syntactic sufficient test)."""
        hit = self.flags.get(id(f))
        return (hit if hit is not None else self._flags(f)).universal

    def _flags(self, f: Formula) -> _Flags:
        """``f``'s flags, computing those of its subformulas bottom-up (iteratively)."""
        memo = self.flags
        hit = memo.get(id(f))
        if hit is not None:
            return hit
        stack: list[tuple[Formula, bool]] = [(f, False)]
        while stack:
            node, expanded = stack.pop()
            if id(node) in memo:
                continue
            if expanded or not node.children:
                memo[id(node)] = self._flags_one(node)
            else:
                stack.append((node, True))
                stack.extend((c, False) for c in node.children if id(c) not in memo)
        return memo[id(f)]

    def _flags_one(self, node: Formula) -> _Flags:
        """The flags of ``node`` (see ``_Flags``) from its children's.

        *Needed atoms* ``need(g)``: for constant-free ``f`` and ``g``, ``implies(f, g)`` can
        only succeed if ``need(g) <= f.atoms`` (see ``implies``). The two *values* are the
        truth of the node on the word where every atom is always true / always false
        (finite traces: the one-letter trace), where every temporal operator collapses.
        """
        op, memo = node.op, self.flags
        kids = [memo[id(c)] for c in node.children]
        if op is Op.TRUE or op is Op.FALSE:
            v = op is Op.TRUE
            return _Flags(True, True, False, _NO_ATOMS, node, v, v)
        if op is Op.AP:
            return _Flags(False, False, True, node.atoms, node, True, False)
        free = all(k.constant_free for k in kids)
        if op is Op.AND or op is Op.OR:
            if op is Op.AND:
                need = frozenset().union(*(k.need for k in kids))
                vt, vf = all(k.all_true for k in kids), all(k.all_false for k in kids)
            else:
                need = kids[0].need.intersection(*(k.need for k in kids[1:]))
                vt, vf = any(k.all_true for k in kids), any(k.all_false for k in kids)
            return _Flags(all(k.eventual for k in kids), all(k.universal for k in kids), free, need,
                          node, vt, vf)
        ev = un = False
        need = _NO_ATOMS
        a = kids[0]
        b = kids[1] if len(kids) > 1 else a
        vt, vf = b.all_true, b.all_false  # U, R and their right operand on a one-letter loop
        if op is Op.EVENTUALLY:
            ev, un, need = True, a.universal, a.need
        elif op is Op.ALWAYS:
            ev, un, need = a.eventual, True, a.need
        elif op is Op.NEXT or op is Op.STRONG_NEXT:
            if self.finite:  # the one-letter trace has no next position
                vt = vf = op is Op.NEXT
            elif op is Op.NEXT:
                ev, un = a.eventual, a.universal
            need = a.need
        elif op is Op.UNTIL:
            ev, need = b.eventual, b.need
        elif op is Op.RELEASE:
            un, need = b.universal, b.need
        elif op is Op.STRONG_RELEASE:
            ev, need = a.eventual and b.eventual, a.need | b.need
            vt, vf = a.all_true and b.all_true, a.all_false and b.all_false
        elif op is Op.WEAK_UNTIL:
            need = a.need & b.need
            vt, vf = a.all_true or b.all_true, a.all_false or b.all_false
        elif op is Op.NOT:
            need = node.atoms if node.children[0].op is Op.AP else _NO_ATOMS
            vt, vf = not a.all_true, not a.all_false
        else:  # xor, ->, <->: only reached as themselves
            need = node.atoms
            if op is Op.XOR:
                vt, vf = a.all_true != b.all_true, a.all_false != b.all_false
            elif op is Op.IFF:
                vt, vf = a.all_true == b.all_true, a.all_false == b.all_false
            else:
                vt, vf = not a.all_true or b.all_true, not a.all_false or b.all_false
        return _Flags(ev, un, free, need, node, vt, vf)

    # ------------------------------------------------------ syntactic implication
    def implies(self, f: Formula, g: Formula) -> bool:
        """Sound, incomplete test that ``f -> g`` is valid (both normal).

        Pre-filters (never change the answer, see docs/ltlcore.md): if ``f`` is true and
        ``g`` false on the all-true or the all-false word, the sound test must fail. If
        neither contains a constant, every rule reduces to pairs of subformulas and ends in
        ``f' is g'``, so success needs a shared atom and ``need(g) <= f.atoms`` (induction
        over the rules: ``&`` needs what all operands need, ``|`` what every operand needs,
        ``F``/``G``/``X``/``U``-right/``R``-right pass it through, ``M`` needs both sides',
        ``W`` what both sides need, ``!p`` needs ``p``, xor/->/<-> their own atoms).
        """
        if f is g or g is TRUE or f is FALSE:
            return True
        if f is TRUE or g is FALSE or f.height + g.height > IMPLICATION_HEIGHT:
            return False
        implied = self.implied
        key = (id(f), id(g))
        hit = implied.get(key)
        if hit is not None:
            return hit
        flags = self.flags
        ff = flags.get(id(f)) or self._flags(f)
        fg = flags.get(id(g)) or self._flags(g)
        fatoms = f.atoms
        if not self.prefilter:
            implied[key] = False  # cycle guard; overwritten below
            hit = self._implies(f, g)
        elif (ff.all_true and not fg.all_true) or (ff.all_false and not fg.all_false):
            hit = False  # a word satisfies f but not g
        elif (
            ff.constant_free
            and fg.constant_free
            and (fatoms.isdisjoint(g.atoms) or not fg.need <= fatoms)
        ):
            hit = False
        else:
            implied[key] = False  # cycle guard; overwritten below
            hit = self._implies(f, g)
        implied[key] = hit
        self.alive.append((f, g))  # keeps the ids in the key valid
        return hit

    def _implies(self, f: Formula, g: Formula) -> bool:
        imp = self.implies
        fo, go = f.op, g.op
        if go is Op.AND:
            return all(imp(f, c) for c in g.children)
        if fo is Op.OR:
            return all(imp(c, g) for c in f.children)
        if fo is Op.AND and any(imp(c, g) for c in f.children):
            return True
        if go is Op.OR and any(imp(f, c) for c in g.children):
            return True
        if fo is Op.NOT and go is Op.NOT:
            return imp(g.children[0], f.children[0])
        if fo is Op.ALWAYS and imp(f.children[0], g):
            return True
        if fo in _BINARY_TEMPORAL:
            a, b = f.children
            if fo in (Op.RELEASE, Op.STRONG_RELEASE) and imp(b, g):  # a R b -> b
                return True
            if fo in (Op.UNTIL, Op.WEAK_UNTIL) and imp(a, g) and imp(b, g):  # a U b -> a | b
                return True
        if self.eventual(g) and self._eventually_implies(f, g):
            return True
        if go is Op.EVENTUALLY and imp(f, g.children[0]):
            return True
        if self.universal(f) and go is Op.ALWAYS and imp(f, g.children[0]):
            return True
        if go in _BINARY_TEMPORAL:
            return self._implies_binary(f, g)
        if go in (Op.NEXT, Op.STRONG_NEXT) and fo in (Op.NEXT, Op.STRONG_NEXT):
            if go is Op.STRONG_NEXT and fo is Op.NEXT and self.finite:
                return False
            return imp(f.children[0], g.children[0])
        return False

    def _eventually_implies(self, f: Formula, g: Formula) -> bool:
        """For eventual ``g``: ``f`` implies ``F h`` for some ``h`` that implies ``g``."""
        imp = self.implies
        fo = f.op
        if fo is Op.EVENTUALLY:
            return imp(f.children[0], g)
        if fo is Op.UNTIL:
            return imp(f.children[1], g)
        if fo is Op.STRONG_RELEASE:  # a M b -> F a & F b
            return imp(f.children[0], g) or imp(f.children[1], g)
        if fo is Op.STRONG_NEXT or (fo is Op.NEXT and not self.finite):
            return imp(f.children[0], g)
        return False

    def _implies_binary(self, f: Formula, g: Formula) -> bool:
        imp = self.implies
        go, (a, b) = g.op, g.children
        fo = f.op
        if go is Op.UNTIL:
            if imp(f, b):
                return True
            return fo is Op.UNTIL and imp(f.children[0], a) and imp(f.children[1], b)
        if go is Op.WEAK_UNTIL:
            if imp(f, b):
                return True
            if self.universal(f) and imp(f, a):  # f = G f -> G a -> a W b
                return True
            return (fo in (Op.UNTIL, Op.WEAK_UNTIL)
                    and imp(f.children[0], a) and imp(f.children[1], b))
        if go is Op.RELEASE:
            if imp(f, b) and (imp(f, a) or self.universal(f)):
                return True
            return (fo in (Op.RELEASE, Op.STRONG_RELEASE)
                    and imp(f.children[0], a) and imp(f.children[1], b))
        # STRONG_RELEASE
        if imp(f, a) and imp(f, b):
            return True
        return fo is Op.STRONG_RELEASE and imp(f.children[0], a) and imp(f.children[1], b)

    # ------------------------------------------------------------ & and |
    def rules_nary(self, op: Op, kids: Iterable[Formula], node: Formula | None = None) -> Formula:
        """Flatten, fold constants, dedupe, absorb, merge and sort an ``&``/``|``.

        ``node``: the formula ``op(kids)`` if known; returned itself when nothing changes.
        """
        is_and = op is Op.AND
        unit, zero = (TRUE, FALSE) if is_and else (FALSE, TRUE)
        items: dict[int, Formula] = {}  # id -> operand (hash-consed: identity is equality)
        for k in kids:
            if k.op is op:
                for c in k.children:
                    items[id(c)] = c
            elif k is zero:
                return zero
            elif k is not unit:
                items[id(k)] = k
        for k in items.values():
            if k.op is Op.NOT and id(k.children[0]) in items:  # p & !p, p | !p
                return zero
        start = sorted(items.values(), key=_sort_key)
        ordered = self._absorb_linear(is_and, start)
        if len(ordered) <= PAIRWISE_CAP:
            if self._pairwise_complement(is_and, ordered):
                return zero
            ordered = self._absorb_pairwise(is_and, ordered)
        ordered = self._merge(op, ordered)
        ordered = self._combine(is_and, ordered)
        if not ordered:
            return unit
        if len(ordered) == 1:
            return ordered[0]
        if ordered != start:  # identity comparison of the operands (no __eq__ on Formula)
            ordered = sorted({id(x): x for x in ordered}.values(), key=_sort_key)
        elif node is not None and len(start) == len(node.children) and all(
                x is y for x, y in zip(start, node.children)):
            return node
        return _BUILD[op](*ordered)

    def _absorb_linear(self, is_and: bool, ordered: list[Formula]) -> list[Formula]:
        """Drop operands implied (``&``) / implying (``|``) another, found by a linear walk.

        ``d`` implies each subformula reached through ``&``, ``G``, ``R``-right and
        ``M``-right ("direct"), and implies ``F s`` for each ``s`` reached after also
        passing ``F``, ``U``-right, ``M``-left, ``X[!]`` (and ``X`` on infinite words);
        ``F s`` is ``s`` when ``s`` is purely eventual.
        """
        if len(ordered) < 2:
            return ordered
        seen_atoms: set[str] = set()
        shared: set[str] = set()  # a target inside another operand has only shared atoms
        for x in ordered:
            shared.update(seen_atoms.intersection(x.atoms))
            seen_atoms.update(x.atoms)
        if not shared and all(x.atoms for x in ordered):
            return ordered
        walkers = [i for i in range(len(ordered))
                   if not self.prefilter or self._may_contain(ordered, i)]
        if not walkers:
            return ordered
        operands = {id(x) for x in ordered}
        drop: set[Formula] = set()
        smallest = ordered[0].size  # sorted by size first
        eventual_sizes = [x.size for x in ordered if self.eventual(x)]
        smallest_eventual = min(eventual_sizes) if eventual_sizes else None
        wanted = frozenset(shared)
        for i in walkers:
            d = ordered[i]
            for c in self._weakenings(d, operands, smallest, smallest_eventual, wanted):
                drop.add(c if is_and else d)
        return [x for x in ordered if x not in drop] if drop else ordered

    @staticmethod
    def _may_contain(ordered: list[Formula], i: int) -> bool:
        """Whether an operand before ``ordered[i]`` (size-sorted) may be a proper subformula.

        The walk from ``d`` reaches only proper subformulas of ``d`` (smaller, atoms within
        ``d``'s), so a ``False`` here means the walk would find nothing. Checks at most
        ``CONTAIN_CHECKS`` candidates, answering ``True`` beyond (then the walk decides).
        """
        d = ordered[i]
        size, atoms = d.size, d.atoms
        for j in range(min(i, CONTAIN_CHECKS)):
            t = ordered[j]
            if t.size >= size:
                return False
            if t.atoms <= atoms:
                return True
        return i > CONTAIN_CHECKS

    def _weakenings(self, d: Formula, targets: set[int], smallest: int,
                    smallest_eventual: int | None, wanted: frozenset[str]) -> list[Formula]:
        """The targets (ids; other than ``d``) that ``d`` implies by the walk of _absorb_linear.

        The walk visits at most WALK_BUDGET nodes (in a fixed order, so the result depends
        only on the formulas) and skips nodes too small or lacking the shared atoms.
        """
        found: list[Formula] = []
        seen: set[tuple[int, bool]] = set()  # (id(node), mode); nodes stay alive inside d
        stack = self._walk_children(d, False)
        budget = WALK_BUDGET
        ev_floor = smallest_eventual if smallest_eventual is not None else 1 << 62
        while stack and budget:
            node, ev_mode = stack.pop()
            if node.size < (ev_floor if ev_mode else smallest):
                continue
            key = (id(node), ev_mode)
            if key in seen:
                continue
            atoms = node.atoms
            if atoms and atoms.isdisjoint(wanted):
                continue
            seen.add(key)
            budget -= 1
            if id(node) in targets and (not ev_mode or self.eventual(node)):
                found.append(node)
            stack.extend(self._walk_children(node, ev_mode))
        return found

    def _walk_children(self, node: Formula, ev_mode: bool) -> list[tuple[Formula, bool]]:
        op = node.op
        if op is Op.AND:
            return [(c, ev_mode) for c in node.children]
        if op is Op.ALWAYS:
            return [(node.children[0], ev_mode)]
        if op is Op.RELEASE:
            return [(node.children[1], ev_mode)]
        if op is Op.STRONG_RELEASE:
            return [(node.children[1], ev_mode), (node.children[0], True)]
        if op is Op.EVENTUALLY or op is Op.STRONG_NEXT or (op is Op.NEXT and not self.finite):
            return [(node.children[0], True)]
        if op is Op.UNTIL:
            return [(node.children[1], True)]
        return []

    def _pairwise_complement(self, is_and: bool, ordered: list[Formula]) -> bool:
        """``&`` is false if one operand implies the negation of another; ``|`` dually.

        Only tried on small operands that share an atom (else the test cannot succeed for
        operands that are not themselves constant, which normal forms mostly fold), and
        not on pairs that are both true (``&``) / both false (``|``) on the all-true or the
        all-false word: the sound test would fail there, so the negations are not built.
        """
        small = [x for x in ordered if x.height <= COMPLEMENT_HEIGHT]
        if len(small) < 2:
            return False
        memo, compute = self.flags.get, self._flags
        flags = [memo(id(x)) or compute(x) for x in small]
        for i, x in enumerate(small):
            fx = flags[i]
            for j in range(i + 1, len(small)):
                y, fy = small[j], flags[j]
                if x.atoms.isdisjoint(y.atoms):
                    continue
                if self.prefilter and (
                    (fx.all_true and fy.all_true) or (fx.all_false and fy.all_false)
                    if is_and
                    else (not (fx.all_true or fy.all_true) or not (fx.all_false or fy.all_false))
                ):
                    continue
                if is_and and (self.implies(x, self.negate(y)) or self.implies(y, self.negate(x))):
                    return True
                if not is_and and (self.implies(self.negate(x), y)
                                   or self.implies(self.negate(y), x)):
                    return True
        return False

    def _absorb_pairwise(self, is_and: bool, ordered: list[Formula]) -> list[Formula]:
        """Drop an operand implied by (``&``) / implying (``|``) a kept one; ties keep the later."""
        kept = list(ordered)
        memo, compute = self.flags.get, self._flags
        flags = {id(x): memo(id(x)) or compute(x) for x in kept}
        implies = self.implies
        i = 0
        while i < len(kept):
            x = kept[i]
            fx, ax = flags[id(x)], x.atoms
            for y in kept:
                if y is x or ax.isdisjoint(y.atoms):
                    continue
                fy = flags[id(y)]
                # strong => weak must hold on the all-true and all-false words (as in implies)
                strong, weak = (fy, fx) if is_and else (fx, fy)
                if self.prefilter and (
                    (strong.all_true and not weak.all_true)
                    or (strong.all_false and not weak.all_false)
                ):
                    continue
                if implies(y, x) if is_and else implies(x, y):
                    del kept[i]
                    break
            else:
                i += 1
        return kept

    def _merge(self, op: Op, ordered: list[Formula]) -> list[Formula]:
        """Merge operands sharing an operator: ``G a & G b = G(a & b)``, ``F a | F b = F(a|b)``."""
        if len({x.op for x in ordered}) == len(ordered):
            return ordered  # every merge key includes the operator
        is_and = op is Op.AND
        groups: dict[tuple, list[Formula]] = {}
        rest: list[Formula] = []
        for x in ordered:
            key = self._merge_key(is_and, x) if x.height <= MERGE_HEIGHT else None
            if key is None:
                rest.append(x)
            else:
                groups.setdefault(key, []).append(x)
        if all(len(g) < 2 for g in groups.values()):
            return ordered
        for key, members in groups.items():
            if len(members) < 2:
                rest.extend(members)
            else:
                rest.append(self._merge_group(op, key, members))
        return rest

    def _merge_key(self, is_and: bool, x: Formula) -> tuple | None:
        op = x.op
        if op in (Op.NEXT, Op.STRONG_NEXT):
            return (op,)
        if is_and:
            if op is Op.ALWAYS:
                return (op,)
            if op is Op.EVENTUALLY and x.children[0].op is Op.ALWAYS:
                return ("FG",)
            if op in (Op.UNTIL, Op.WEAK_UNTIL):
                return (op, x.children[1])  # (a U c) & (b U c) = (a & b) U c
            if op in (Op.RELEASE, Op.STRONG_RELEASE):
                return (op, x.children[0])  # (a R b) & (a R c) = a R (b & c)
            return None
        if op is Op.EVENTUALLY:
            return (op,)
        if op is Op.ALWAYS and x.children[0].op is Op.EVENTUALLY:
            return ("GF",)
        if op in (Op.UNTIL, Op.WEAK_UNTIL):
            return (op, x.children[0])  # (a U b) | (a U c) = a U (b | c)
        if op in (Op.RELEASE, Op.STRONG_RELEASE):
            return (op, x.children[1])  # (a R c) | (b R c) = (a | b) R c
        return None

    def _merge_group(self, op: Op, key: tuple, members: list[Formula]) -> Formula:
        tag = key[0]
        if tag == "FG" or tag == "GF":
            outer, inner = (Op.EVENTUALLY, Op.ALWAYS) if tag == "FG" else (Op.ALWAYS, Op.EVENTUALLY)
            body = self.norm(op, tuple(m.children[0].children[0] for m in members))
            return self.norm(outer, (self.norm(inner, (body,)),))
        if len(key) == 1:
            return self.norm(tag, (self.norm(op, tuple(m.children[0] for m in members)),))
        shared = key[1]
        shared_left = (op is Op.AND) == (tag in (Op.RELEASE, Op.STRONG_RELEASE))
        if shared_left:  # a R (b & c), a U (b | c), ...
            body = self.norm(op, tuple(m.children[1] for m in members))
            return self.norm(tag, (shared, body))
        body = self.norm(op, tuple(m.children[0] for m in members))
        return self.norm(tag, (body, shared))

    def _combine(self, is_and: bool, ordered: list[Formula]) -> list[Formula]:
        """Fuse two operands into one, found by hashing (linear).

        ``&``: ``F b & a W b = a U b``, ``F a & a R b = a M b``, ``a & XG a = G a``;
        ``|``: ``G a | a U b = a W b``, ``G b | a M b = a R b``, ``a | XF a = F a``.
        """
        step = Op.ALWAYS if is_and else Op.EVENTUALLY
        # a | X F a = F a needs the strong next on finite traces (weak X F a holds at the end)
        nxt = Op.STRONG_NEXT if self.finite and not is_and else Op.NEXT
        ops = {x.op for x in ordered}
        wrap = Op.EVENTUALLY if is_and else Op.ALWAYS
        pairs = (Op.WEAK_UNTIL, Op.RELEASE) if is_and else (Op.UNTIL, Op.STRONG_RELEASE)
        if nxt not in ops and (wrap not in ops or ops.isdisjoint(pairs)):
            return ordered  # no fusion can apply
        present = set(ordered)
        fusions = _FUSE_AND if is_and else _FUSE_OR
        out: list[Formula] = []
        used: set[Formula] = set()
        for wrap, pair_op, side, new_op in fusions:
            by_side = {x.children[side]: x for x in ordered if x.op is pair_op}
            if not by_side:
                continue
            for x in ordered:
                if x.op is wrap and x not in used:
                    partner = by_side.get(x.children[0])
                    if partner is not None and partner not in used:
                        used.update((x, partner))
                        out.append(self.norm(new_op, partner.children))
        for x in ordered:
            if x.op is nxt and x.children[0].op is step and x not in used:
                base = x.children[0].children[0]
                if base in present and base not in used:
                    used.update((x, base))
                    out.append(self.norm(step, (base,)))
        if not used:
            return ordered
        return [x for x in ordered if x not in used] + out

    # ------------------------------------------------------------ unary
    def rules_next(self, x: Formula) -> Formula:
        if x is TRUE or (
            not self.finite and (x is FALSE or (self.eventual(x) and self.universal(x)))
        ):
            return x
        return Next(x)

    def rules_strong_next(self, x: Formula) -> Formula:
        if not self.finite:
            return self.norm(Op.NEXT, (x,))
        return x if x is FALSE else StrongNext(x)

    def rules_eventually(self, x: Formula) -> Formula:
        if self.eventual(x):  # includes constants, F F a, F G F a
            return x
        op = x.op
        if not self.finite:
            if op is Op.NEXT:  # F X a = X F a
                return self.norm(Op.NEXT, (self.norm(Op.EVENTUALLY, x.children),))
            if op is Op.ALWAYS and self._has_next(x.children[0], Op.AND):  # FG(a & X b) = FG(a & b)
                return self.norm(Op.EVENTUALLY, (self._strip_next(x, Op.AND),))
        if op is Op.UNTIL:  # F(a U b) = F b
            return self.norm(Op.EVENTUALLY, (x.children[1],))
        if op is Op.STRONG_RELEASE:  # F(a M b) = F(a & b)
            return self.norm(Op.EVENTUALLY, (self.norm(Op.AND, x.children),))
        if op is Op.OR and any(c.op is Op.EVENTUALLY for c in x.children):  # F(a | F b) = F(a | b)
            inner = tuple(c.children[0] if c.op is Op.EVENTUALLY else c for c in x.children)
            return self.norm(Op.EVENTUALLY, (self.norm(Op.OR, inner),))
        return Eventually(x)

    def rules_always(self, x: Formula) -> Formula:
        if self.universal(x):  # includes constants, G G a, G F G a
            return x
        op = x.op
        if not self.finite:
            if op is Op.NEXT:  # G X a = X G a
                return self.norm(Op.NEXT, (self.norm(Op.ALWAYS, x.children),))
            if op is Op.EVENTUALLY and self._has_next(
                x.children[0], Op.OR
            ):  # GF(a | X b) = GF(a | b)
                return self.norm(Op.ALWAYS, (self._strip_next(x, Op.OR),))
        if op is Op.RELEASE:  # G(a R b) = G b
            return self.norm(Op.ALWAYS, (x.children[1],))
        if op is Op.WEAK_UNTIL:  # G(a W b) = G(a | b)
            return self.norm(Op.ALWAYS, (self.norm(Op.OR, x.children),))
        if op is Op.AND and any(c.op is Op.ALWAYS for c in x.children):  # G(a & G b) = G(a & b)
            inner = tuple(c.children[0] if c.op is Op.ALWAYS else c for c in x.children)
            return self.norm(Op.ALWAYS, (self.norm(Op.AND, inner),))
        return Always(x)

    @staticmethod
    def _has_next(body: Formula, junction: Op) -> bool:
        return body.op is Op.NEXT or (
            body.op is junction and any(c.op is Op.NEXT for c in body.children))

    def _strip_next(self, x: Formula, junction: Op) -> Formula:
        """``G body`` / ``F body`` with the ``X`` removed from ``body`` or its operands."""
        body = x.children[0]
        if body.op is Op.NEXT:
            inner = body.children[0]
        else:
            inner = self.norm(junction, tuple(
                c.children[0] if c.op is Op.NEXT else c for c in body.children))
        return self.norm(x.op, (inner,))

    # ------------------------------------------------------------ boolean binary
    def rules_implies(self, a: Formula, b: Formula) -> Formula:
        if a is TRUE:
            return b
        if a is FALSE or b is TRUE or self.implies(a, b):
            return TRUE
        if b is FALSE:
            return self.negate(a)
        na = self.negate(a)
        if na.size <= a.size:  # a -> b = !a | b when negating a is free
            return self.norm(Op.OR, (na, b))
        return Implies(a, b)

    def rules_xor(self, a: Formula, b: Formula) -> Formula:
        return self._parity(Op.XOR, a, b)

    def rules_iff(self, a: Formula, b: Formula) -> Formula:
        return self._parity(Op.IFF, a, b)

    def _parity(self, op: Op, a: Formula, b: Formula) -> Formula:
        """``xor``/``<->``: constants, ``a xor a``, ``!a xor b = a <-> b``, sorted operands."""
        flip = Op.IFF if op is Op.XOR else Op.XOR
        if a is b:
            return FALSE if op is Op.XOR else TRUE
        for x, y in ((a, b), (b, a)):
            if x.is_constant:
                return y if (x is TRUE) == (op is Op.IFF) else self.negate(y)
            if x.op is Op.NOT:
                return self.norm(flip, (x.children[0], y))
        first, second = sorted((a, b), key=_sort_key)
        return _BUILD[op](first, second)

    # ------------------------------------------------------------ temporal binary
    def _next_pair(self, op: Op, a: Formula, b: Formula) -> Formula | None:
        """``X a op X b = X(a op b)`` on infinite words."""
        if not self.finite and a.op is Op.NEXT and b.op is Op.NEXT and a.height <= MERGE_HEIGHT:
            return self.norm(Op.NEXT, (self.norm(op, (a.children[0], b.children[0])),))
        return None

    def rules_until(self, a: Formula, b: Formula) -> Formula:
        if b.is_constant or a is FALSE or a is b:
            return b if b.is_constant or a is FALSE else a
        if a is TRUE:
            return self.norm(Op.EVENTUALLY, (b,))
        if self.eventual(b) or self.implies(a, b):  # a U e = e ; a U b = b if a -> b
            return b
        if b.op in (Op.UNTIL, Op.WEAK_UNTIL) and b.children[0] is a:  # a U (a U b), a U (a W b)
            return b
        if a.op is Op.UNTIL and a.children[1] is b:  # (a U b) U b = a U b
            return a
        ga = Always(a)
        if b is ga:  # a U G a = G a
            return b
        if b.op is Op.OR and ga in b.children:  # a U (b | G a) = a W b
            rest = tuple(c for c in b.children if c is not ga)
            return self.norm(Op.WEAK_UNTIL, (a, self.norm(Op.OR, rest)))
        return self._next_pair(Op.UNTIL, a, b) or Until(a, b)

    def rules_release(self, a: Formula, b: Formula) -> Formula:
        if b.is_constant or a is TRUE or a is b:
            return b if b.is_constant or a is TRUE else a
        if a is FALSE:
            return self.norm(Op.ALWAYS, (b,))
        if self.universal(b) or self.implies(b, a):  # a R u = u ; a R b = b if b -> a
            return b
        if (
            b.op in (Op.RELEASE, Op.STRONG_RELEASE) and b.children[0] is a
        ):  # a R (a R b), a R (a M b)
            return b
        if a.op is Op.RELEASE and a.children[1] is b:  # (a R b) R b = a R b
            return a
        fa = Eventually(a)
        if b is fa:  # a R F a = F a
            return b
        if b.op is Op.AND and fa in b.children:  # a R (b & F a) = a M b
            rest = tuple(c for c in b.children if c is not fa)
            return self.norm(Op.STRONG_RELEASE, (a, self.norm(Op.AND, rest)))
        return self._next_pair(Op.RELEASE, a, b) or Release(a, b)

    def rules_weak_until(self, a: Formula, b: Formula) -> Formula:
        if b is TRUE or a is TRUE:
            return TRUE
        if b is FALSE:
            return self.norm(Op.ALWAYS, (a,))
        if a is FALSE or a is b or self.implies(a, b):  # a W b = b if a -> b
            return b
        if b.op is Op.WEAK_UNTIL and b.children[0] is a:  # a W (a W b) = a W b
            return b
        if b.op is Op.UNTIL and b.children[0] is a:  # a W (a U b) = a W b
            return self.norm(Op.WEAK_UNTIL, (a, b.children[1]))
        if a.op is Op.WEAK_UNTIL and a.children[1] is b:  # (a W b) W b = a W b
            return a
        return self._next_pair(Op.WEAK_UNTIL, a, b) or WeakUntil(a, b)

    def rules_strong_release(self, a: Formula, b: Formula) -> Formula:
        if b is FALSE or a is FALSE:
            return FALSE
        if b is TRUE:
            return self.norm(Op.EVENTUALLY, (a,))
        if a is TRUE or a is b or self.implies(b, a):  # a M b = b if b -> a
            return b
        if a is Not(b) or b is Not(a):  # !b M b = b U (b & !b) = 0
            return FALSE
        if b.op is Op.STRONG_RELEASE and b.children[0] is a:  # a M (a M b) = a M b
            return b
        if b.op is Op.RELEASE and b.children[0] is a:  # a M (a R b) = a M b
            return self.norm(Op.STRONG_RELEASE, (a, b.children[1]))
        if a.op is Op.STRONG_RELEASE and a.children[1] is b:  # (a M b) M b = a M b
            return a
        return self._next_pair(Op.STRONG_RELEASE, a, b) or StrongRelease(a, b)


_INFINITE = _Simplifier(finite=False)
_FINITE = _Simplifier(finite=True)


def simplify(f: Formula, finite: bool = False) -> Formula:
    """An equivalent formula, never larger (``size``), canonical and idempotent.

    ``finite=False``: equivalent on every infinite word (LTL). ``finite=True``: equivalent
    on every non-empty finite trace (LTLf; ``X`` weak, ``X[!]`` strong), using only the
    rules that are sound there.
    """
    if not isinstance(f, Formula):
        raise TypeError(f"simplify expects a Formula, got {type(f).__name__}: {f!r}")
    return (_FINITE if finite else _INFINITE).simplify(f)


def implies(f: Formula, g: Formula, finite: bool = False) -> bool:
    """Sound but incomplete syntactic test that ``f -> g`` is valid (after simplifying)."""
    engine = _FINITE if finite else _INFINITE
    return engine.implies(engine.simplify(f), engine.simplify(g))


def normalizer(finite: bool = False) -> Callable[[Op, tuple[Formula, ...]], Formula]:
    """The smart constructor ``(op, children) -> normal form of op(children)``.

    The children must already be normal (results of :func:`simplify`, or subformulas of
    one); then the result is what ``simplify`` would keep as a fixpoint, at the cost of the
    rules at the root only. Used by progression to build its results bottom-up.
    """
    return (_FINITE if finite else _INFINITE).norm


def clear_caches() -> None:
    """Drop the simplifier's caches (memory; results do not depend on them)."""
    _INFINITE.clear()
    _FINITE.clear()
