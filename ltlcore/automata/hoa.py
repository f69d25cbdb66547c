"""Text forms of the automata: HOA (Hanoi Omega-Automata v1), Graphviz DOT, reward machines.

HOA subset written: ``HOA: v1``, ``name``, ``States``, ``Start`` (one state), ``AP``,
``acc-name``, ``Acceptance`` (``t``, or a conjunction of ``Inf(i)``), ``properties``, and a
body of explicitly labelled edges ``[guard] target {marks}`` with guards over AP numbers
(``t``, ``!``, ``&``, ``|``). A DFA is written as a deterministic, complete, state-based
Büchi automaton whose accepting states are its final states: for good-prefix DFAs (the
accepting states are sinks) the Büchi reading is exactly the co-safe language; for LTLf a
comment in the header says that set 0 marks the final states of a finite-word automaton.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .guards import dnf_text

if TYPE_CHECKING:  # pragma: no cover
    from .buchi import Buchi
    from .dfa import DFA
    from .ldba import LDBA

__all__ = ["buchi_to_hoa", "dfa_to_hoa", "dfa_to_dot", "dfa_to_reward_machine", "ldba_to_hoa",
           "ldba_to_dot"]


def _quote(text: str) -> str:
    """A double-quoted string for HOA and DOT (backslash and quote escaped)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _header(name: str, states: int, atoms: tuple[str, ...], acceptance: str,
            acc_name: str, properties: str) -> list[str]:
    return [
        "HOA: v1",
        f"name: {_quote(name)}",
        f"States: {states}",
        "Start: 0",
        f"AP: {len(atoms)}" + "".join(" " + _quote(a) for a in atoms),
        f"acc-name: {acc_name}",
        f"Acceptance: {acceptance}",
        f"properties: {properties}",
    ]


def _acceptance(sets: int) -> tuple[str, str]:
    """(Acceptance condition, acc-name) for ``sets`` generalised Büchi sets."""
    if sets == 0:
        return "0 t", "all"
    if sets == 1:
        return "1 Inf(0)", "Buchi"
    return f"{sets} " + "&".join(f"Inf({i})" for i in range(sets)), f"generalized-Buchi {sets}"


def _marks(marks: int) -> str:
    bits = [str(i) for i in range(marks.bit_length()) if marks >> i & 1]
    return " {" + " ".join(bits) + "}" if bits else ""


def buchi_to_hoa(a: Buchi, name: str | None = None) -> str:
    """The (generalised) Büchi automaton in HOA; edges with equal target and marks merged."""
    numbers = [str(i) for i in range(len(a.atoms))]
    acceptance, acc_name = _acceptance(len(a.acceptance))
    props = "trans-labels explicit-labels " + ("state-acc" if a.state_based else "trans-acc")
    lines = _header(name or str(a.formula), len(a.labels), a.atoms, acceptance, acc_name,
                    props)
    lines.append("--BODY--")
    # the initial state is numbered 0 in the output
    order = [a.initial] + [q for q in range(len(a.labels)) if q != a.initial]
    number = {q: i for i, q in enumerate(order)}
    for q in order:
        out = a.edges[q]
        if a.state_based:
            lines.append(f"State: {number[q]}" + (_marks(out[0][1]) if out else ""))
        else:
            lines.append(f"State: {number[q]}")
        groups: dict[tuple[int, int], list] = {}
        for target, marks, cube in out:
            groups.setdefault((number[target], marks), []).append(cube)
        for (target, marks), cubes in sorted(groups.items()):
            guard = dnf_text(cubes, numbers, "hoa")
            lines.append(f"[{guard}] {target}" + ("" if a.state_based else _marks(marks)))
    lines.append("--END--")
    return "\n".join(lines) + "\n"


def dfa_to_hoa(d: DFA, name: str | None = None) -> str:
    """The DFA in HOA (state-based Büchi, deterministic, complete; see the module doc)."""
    numbers = [str(i) for i in range(len(d.atoms))]
    complete = " complete" if d.alphabet is None else ""
    lines = _header(name or str(d.formula), len(d), d.atoms, "1 Inf(0)", "Buchi",
                    f"trans-labels explicit-labels state-acc deterministic{complete}")
    if d.finite:
        lines.append("/* LTLf DFA: finite traces ending in a state of set 0 are accepted */")
    lines.append("--BODY--")
    order = [d.initial] + [q for q in d.states if q != d.initial]
    number = {q: i for i, q in enumerate(order)}
    for q in order:
        lines.append(f"State: {number[q]}" + (" {0}" if q in d.accepting else ""))
        for target, guard in sorted(d.edges(q), key=lambda e: number[e[0]]):
            lines.append(f"[{dnf_text(guard, numbers, 'hoa')}] {number[target]}")
    lines.append("--END--")
    return "\n".join(lines) + "\n"


def _state_text(label: object) -> str:
    if isinstance(label, tuple):  # LTLf: (residual, ends_here)
        return str(label[0])
    return str(label)


def dfa_to_dot(d: DFA) -> str:
    """Graphviz DOT: states show their residual formula, final states are double circles."""
    lines = [f"digraph {_quote(str(d.formula))} {{", "  rankdir=LR;",
             "  node [shape=circle];", '  init [shape=point, label=""];',
             f"  init -> {d.initial};"]
    for q in d.states:
        shape = ", shape=doublecircle" if q in d.accepting else ""
        lines.append(f"  {q} [label={_quote(f'{q}: {_state_text(d.labels[q])}')}{shape}];")
    for q in d.states:
        for target, guard in d.edges(q):
            lines.append(f"  {q} -> {target} [label={_quote(dnf_text(guard, d.atoms))}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def dfa_to_reward_machine(d: DFA) -> str:
    """A reward machine in the text style of Toro Icarte et al.'s code.

    Line 1: the initial state; line 2: the terminal states (the sinks); then one line
    ``(u, v, 'guard', ConstantRewardFunction(r))`` per edge out of a non-terminal state,
    with reward 1 exactly on the edges that enter an accepting state from a non-accepting
    one. Guards use ``&``, ``|``, ``!`` and ``True``.
    """
    sinks = d.sinks()
    lines = [f"{d.initial}    # initial state", f"{sorted(sinks)}    # terminal states"]
    for q in d.states:
        if q in sinks:
            continue
        for target, guard in d.edges(q):
            reward = int(target in d.accepting and q not in d.accepting)
            text = dnf_text(guard, d.atoms, "rm")
            lines.append(f"({q},{target},{text!r},ConstantRewardFunction({reward}))")
    return "\n".join(lines) + "\n"


def ldba_to_hoa(a: LDBA, name: str | None = None) -> str:
    """The LDBA in HOA: transition-based Büchi; each ε-jump is an edge line with no label,
    the convention of Rabinizer 4's ``ltl2ldba -e`` (which DeepLTL's reader follows)."""
    numbers = [str(i) for i in range(len(a.atoms))]
    props = "trans-labels explicit-labels trans-acc" + (
        " deterministic" if a.is_deterministic else "")
    lines = _header(name or str(a.formula), len(a), a.atoms, "1 Inf(0)", "Buchi", props)
    lines.append(f"/* limit-deterministic ({a.construction}); accepting part: "
                 f"{' '.join(map(str, sorted(a.accepting_part)))}; an unlabelled edge is an "
                 "ε-jump */")
    lines.append("--BODY--")
    for q in a.states:  # the initial state is 0
        lines.append(f"State: {q} {_quote(str(a.labels[q]))}")
        for target, accepting, guard in a.edges(q):
            lines.append(f"[{dnf_text(guard, numbers, 'hoa')}] {target}"
                         + (" {0}" if accepting else ""))
        lines += [str(t) for t in a.epsilon(q)]
    lines.append("--END--")
    return "\n".join(lines) + "\n"


def ldba_to_dot(a: LDBA) -> str:
    """Graphviz DOT: accepting-part states boxed, the sink grey, accepting edges bold,
    ε-jumps dashed."""
    lines = [f"digraph {_quote(str(a.formula))} {{", "  rankdir=LR;",
             "  node [shape=circle];", '  init [shape=point, label=""];',
             f"  init -> {a.initial};"]
    for q in a.states:
        style = ", shape=box" if q in a.accepting_part else ""
        if a.is_sink(q):
            style += ", style=filled, fillcolor=grey"
        lines.append(f"  {q} [label={_quote(f'{q}: {a.labels[q]}')}{style}];")
    for q in a.states:
        for target, accepting, guard in a.edges(q):
            bold = ", style=bold" if accepting else ""
            lines.append(f"  {q} -> {target} [label={_quote(dnf_text(guard, a.atoms))}{bold}];")
        for target in a.epsilon(q):
            lines.append(f'  {q} -> {target} [label="ε", style=dashed];')
    lines.append("}")
    return "\n".join(lines) + "\n"
