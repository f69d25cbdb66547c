"""A small HOA v1 reader for the tests: the subset ltlcore writes (explicit labels,
one start state, acceptance ``t`` or a conjunction of ``Inf(i)``, optional state names, and
the LDBAs' ε-jumps as edge lines with no label, Rabinizer 4's convention), read
independently of ltlcore so that the written text, not the objects behind it, is what is
checked."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

TOKEN = re.compile(r"\s*(\d+|[tf!&|()])")


@dataclass
class Hoa:
    states: int
    start: int
    aps: list[str]
    sets: int  # number of Inf(i) conjuncts (0: accept every infinite run)
    state_acc: dict[int, set[int]] = field(default_factory=dict)
    edges: dict[int, list[tuple[str, int, set[int]]]] = field(default_factory=dict)
    epsilon: dict[int, list[int]] = field(default_factory=dict)

    def moves(self, q: int, letter: set[str]) -> list[tuple[int, set[int]]]:
        true = {i for i, a in enumerate(self.aps) if a in letter}
        return [(t, marks | self.state_acc.get(q, set()))
                for guard, t, marks in self.edges.get(q, []) if holds(guard, true)]

    def accepts_lasso(self, prefix: list[set[str]], loop: list[set[str]]) -> bool:
        """Some run on ``prefix · loop^ω`` sees every set infinitely often (brute force)."""
        word = list(prefix) + list(loop)
        nxt = lambda i: i + 1 if i + 1 < len(word) else len(prefix)  # noqa: E731
        succ: dict[tuple[int, int], list[tuple[tuple[int, int], set[int]]]] = {}
        todo = [(self.start, 0)]
        while todo:
            node = todo.pop()
            if node in succ:
                continue
            q, i = node
            succ[node] = [((t, nxt(i)), m) for t, m in self.moves(q, word[i])]
            succ[node] += [((t, i), set()) for t in self.epsilon.get(q, [])]
            todo.extend(n for n, _ in succ[node])
        reach = {n: _reachable(succ, n) for n in succ}
        for n in succ:
            comp = {m for m in reach[n] if n in reach[m]}
            if n not in reach[n]:
                continue
            marks = set().union(*[mk for u in comp for v, mk in succ[u] if v in comp])
            if all(i in marks for i in range(self.sets)):
                return True
        return False

    def run_finite(self, trace: list[set[str]]) -> int:
        """The state after a finite trace (deterministic automata only)."""
        q = self.start
        for letter in trace:
            (q, _), = self.moves(q, letter)
        return q


def _reachable(succ, n) -> set:
    """Nodes reachable from ``n`` by at least one edge."""
    seen: set = set()
    todo = [v for v, _ in succ[n]]
    while todo:
        v = todo.pop()
        if v not in seen:
            seen.add(v)
            todo.extend(w for w, _ in succ[v])
    return seen


def holds(guard: str, true: set[int]) -> bool:
    """Evaluate a label expression over AP numbers."""
    tokens = TOKEN.findall(guard)
    pos = 0

    def disj() -> bool:
        nonlocal pos
        value = conj()
        while pos < len(tokens) and tokens[pos] == "|":
            pos += 1
            value = conj() or value
        return value

    def conj() -> bool:
        nonlocal pos
        value = atom()
        while pos < len(tokens) and tokens[pos] == "&":
            pos += 1
            value = atom() and value
        return value

    def atom() -> bool:
        nonlocal pos
        tok = tokens[pos]
        pos += 1
        if tok == "!":
            return not atom()
        if tok == "(":
            value = disj()
            assert tokens[pos] == ")"
            pos += 1
            return value
        if tok in "tf":
            return tok == "t"
        return int(tok) in true

    value = disj()
    assert pos == len(tokens), guard
    return value


def read_hoa(text: str) -> Hoa:
    header, _, body = text.partition("--BODY--")
    assert header.startswith("HOA: v1"), "not a HOA v1 text"
    fields = {}
    for line in re.sub(r"/\*.*?\*/", "", header).splitlines()[1:]:
        key, _, value = line.partition(":")
        fields[key.strip()] = value.strip()
    aps = re.findall(r'"((?:[^"\\]|\\.)*)"', fields["AP"])
    assert len(aps) == int(fields["AP"].split()[0])
    acc = fields["Acceptance"]
    count, _, cond = acc.partition(" ")
    infs = re.findall(r"Inf\((\d+)\)", cond)
    assert cond == "t" or cond == "&".join(f"Inf({i})" for i in infs), acc
    assert len(infs) == int(count)
    hoa = Hoa(int(fields["States"]), int(fields["Start"]), aps, len(infs))
    body, _, _ = body.partition("--END--")
    state = None
    for line in body.strip().splitlines():
        line = line.strip()
        m = re.fullmatch(r'State: (\d+)(?: "(?:[^"\\]|\\.)*")?(?: \{([\d ]*)\})?', line)
        if m:
            state = int(m.group(1))
            if m.group(2) is not None:
                hoa.state_acc[state] = {int(x) for x in m.group(2).split()}
            continue
        if re.fullmatch(r"\d+", line) and state is not None:  # an ε-jump
            hoa.epsilon.setdefault(state, []).append(int(line))
            continue
        m = re.fullmatch(r"\[(.*)\] (\d+)(?: \{([\d ]*)\})?", line)
        assert m and state is not None, line
        marks = {int(x) for x in (m.group(3) or "").split()}
        hoa.edges.setdefault(state, []).append((m.group(1), int(m.group(2)), marks))
        assert int(m.group(2)) < hoa.states
    return hoa
