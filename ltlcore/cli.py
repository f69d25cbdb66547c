"""The ``ltl`` command: parse, simplify, progress, evaluate, classify, draw, sample and count
LTL tasks; build automata, decide satisfiability and equivalence, generate random formulas.

Formulas are given in Spot syntax (``-`` reads one from standard input). Traces are steps
separated by ``;`` with the true atoms of a step separated by ``,``; an empty step or ``-``
means no atom is true (so ``"a;"`` is two steps: ``{a}`` then ``{}``). Exit status: 0 for
success (and a "yes": satisfiable, equivalent, a sequence exists), 1 for a "no" of ``sat``,
``equiv`` and ``reach-avoid``, and 2 for any error, with a short message on standard error,
never a traceback.
"""

from __future__ import annotations

import argparse
import functools
import sys
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, NoReturn, TextIO

from .formula import OPS, Formula, Op

if TYPE_CHECKING:
    from .automata.decide import Trace, Word
    from .automata.ldba import LDBA

EXIT_OK, EXIT_NO, EXIT_USAGE = 0, 1, 2  # success / a "no" verdict / any error



class UsageError(ValueError):
    """Bad command-line input that is not a formula syntax error."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit status 2), naming
    the command and where to read its help, instead of the whole usage text."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# --------------------------------------------------------------------------- input helpers
def read_formula(text: str) -> Formula:
    """Parse a formula argument (``-``: read it from standard input)."""
    from .parser import parse

    if text == "-":
        text = sys.stdin.read().strip()
    return parse(text)


def parse_step(text: str, known: frozenset[str] = frozenset()) -> frozenset[str]:
    """One step: comma-separated atoms; ``""`` or ``-`` for none. An atom with white space
    is refused unless it is one of the formula's ``known`` atoms (``"a b"`` is a typo for
    ``"a,b"`` far more often than a quoted atom)."""
    text = text.strip()
    if text in ("", "-"):
        return frozenset()
    atoms = [a.strip() for a in text.split(",")]
    if any(not a for a in atoms):
        raise UsageError(f"empty atom name in step {text!r} (write atoms as 'a,b', '-' for none)")
    for a in atoms:
        if any(c.isspace() for c in a) and a not in known:
            raise UsageError(f"step {text!r}: atom {a!r} contains a space; separate a step's "
                             "atoms with commas ('a,b') and give each step as its own argument")
    return frozenset(atoms)


def parse_trace(text: str) -> list[frozenset[str]]:
    """Steps separated by ``;`` (``"a;b,c;-"`` is ``[{a}, {b, c}, {}]``)."""
    return [parse_step(step) for step in text.split(";")]


def _show_step(step: frozenset[str]) -> str:
    return "{" + ",".join(sorted(step)) + "}"


# --------------------------------------------------------------------------- tree drawing
def label(node: Formula) -> str:
    """The text shown for a syntax-tree node: the atom name or the operator symbol."""
    if node.op is Op.AP:
        assert node.name is not None  # atoms are the nodes with a name
        return node.name
    return OPS[node.op].spot


def ascii_tree(f: Formula) -> str:
    """The syntax tree drawn with box characters, one node per line (iterative)."""
    lines: list[str] = []
    stack: list[tuple[Formula, str, str]] = [(f, "", "")]
    while stack:
        node, lead, rest = stack.pop()
        lines.append(lead + label(node))
        kids = node.children
        for i in range(len(kids) - 1, -1, -1):
            last = i == len(kids) - 1
            stack.append((kids[i], rest + ("└── " if last else "├── "),
                          rest + ("    " if last else "│   ")))
    return "\n".join(lines)


# --------------------------------------------------------------------------- commands
def cmd_parse(args: argparse.Namespace, out: TextIO) -> int:
    """Print the formula and its basic measures."""
    f = read_formula(args.formula)
    print(f"formula: {f}", file=out)
    print(f"size: {f.size}", file=out)
    print(f"height: {f.height}", file=out)
    print(f"temporal depth: {f.temporal_depth}", file=out)
    print(f"atoms: {', '.join(sorted(f.atoms)) or '(none)'}", file=out)
    try:
        from .tuples import to_tuple
    except ImportError:
        return EXIT_OK
    print(f"tuple: {to_tuple(f)!r}", file=out)
    return EXIT_OK


def cmd_simplify(args: argparse.Namespace, out: TextIO) -> int:
    """Print the simplified formula."""
    from .simplifier import simplify

    print(simplify(read_formula(args.formula), finite=args.finite), file=out)
    return EXIT_OK


def cmd_progress(args: argparse.Namespace, out: TextIO) -> int:
    """Progress the formula through each given step and print every intermediate formula."""
    from .progression import progress

    f = read_formula(args.formula)
    steps = [parse_step(s, f.atoms) for s in args.steps]
    width = len(str(len(steps)))
    print(f"{0:>{width}}  {'':<{_step_width(steps)}}  {f}", file=out)
    for i, step in enumerate(steps, 1):
        f = progress(f, step)
        print(f"{i:>{width}}  {_show_step(step):<{_step_width(steps)}}  {f}", file=out)
    return EXIT_OK


def _step_width(steps: Sequence[frozenset[str]]) -> int:
    return max((len(_show_step(s)) for s in steps), default=0)


def cmd_eval(args: argparse.Namespace, out: TextIO) -> int:
    """Evaluate on a lasso ``prefix loop^ω`` or, with ``--finite``, on a finite trace."""
    from . import semantics

    f = read_formula(args.formula)
    if args.finite:
        if args.trace is None:
            raise UsageError("eval --finite needs --trace 'a;b;...' (the finite trace)")
        if args.loop is not None or args.prefix is not None:
            raise UsageError("eval --finite takes --trace, not --prefix/--loop")
        result = semantics.evaluate_finite(f, parse_trace(args.trace))
    else:
        if args.trace is not None:
            raise UsageError("--trace is for finite traces: add --finite, or use --prefix/--loop")
        if args.loop is None:
            raise UsageError("eval needs --loop 'c;d' (the part repeated forever) "
                             "or --finite --trace 'a;b'")
        prefix = parse_trace(args.prefix) if args.prefix else []
        result = semantics.evaluate(f, prefix=prefix, loop=parse_trace(args.loop))
    print("true" if result else "false", file=out)
    return EXIT_OK


def cmd_tree(args: argparse.Namespace, out: TextIO) -> int:
    """Draw the syntax tree as text, and as an image with ``--out`` (networkx+matplotlib)."""
    f = read_formula(args.formula)
    print(ascii_tree(f), file=out)
    if args.out:
        try:
            from .graph import draw

            draw(f, args.out)
        except ImportError as exc:
            print(f"ltl: cannot draw {args.out}: {exc} (needs networkx and matplotlib: "
                  "pip install networkx matplotlib)", file=sys.stderr)
            return EXIT_USAGE
        print(f"wrote {args.out}", file=out)
    return EXIT_OK


def cmd_class(args: argparse.Namespace, out: TextIO) -> int:
    """Print the lowest Manna–Pnueli class the formula's syntax proves (``--all``: every one)."""
    from .hierarchy import CLASSES, classify, syntactic_classes

    f = read_formula(args.formula)
    if args.all:
        names = syntactic_classes(f)
        print(" ".join(c for c in CLASSES if c in names), file=out)
    else:
        print(classify(f), file=out)
    return EXIT_OK


def cmd_sample(args: argparse.Namespace, out: TextIO) -> int:
    """Print ``-n`` tasks sampled from a preset with a seed."""
    import random

    from .tasks import preset

    if args.n < 0:
        raise UsageError(f"-n must be >= 0, got {args.n}")
    sampler = preset(args.preset, propositions=args.propositions)
    rng = random.Random(args.seed)
    for _ in range(args.n):
        print(sampler.sample(rng), file=out)
    return EXIT_OK


def cmd_count(args: argparse.Namespace, out: TextIO) -> int:
    """Print the exact number of distinct tasks of one preset or of all of them."""
    from .tasks import PRESETS, preset

    names = [args.preset] if args.preset else list(PRESETS)
    rows = []
    for name in names:
        s = preset(name, propositions=args.propositions)
        rows.append((name, s.count("syntax"), s.count("commutative")))
    width = max(len(r[0]) for r in rows)
    print(f"{'preset':<{width}}  {'syntax trees':>12}  {'modulo & | order':>16}  exact (syntax)",
          file=out)
    for name, syntax, comm in rows:
        print(f"{name:<{width}}  {syntax:>12.4g}  {comm:>16.4g}  {syntax}", file=out)
    return EXIT_OK


def show_trace(steps: Sequence[frozenset[str]]) -> str:
    """Steps in the input syntax of ``--trace``/``--loop`` (``a,b;-;c``)."""
    return ";".join(",".join(sorted(step)) or "-" for step in steps)


def cmd_dfa(args: argparse.Namespace, out: TextIO) -> int:
    """Print the (minimised) progression DFA as a table, DOT, HOA or a reward machine."""
    from .automata.dfa import to_dfa
    from .automata.guards import dnf_text

    f = read_formula(args.formula)
    raw = to_dfa(f, finite=args.finite, exact=args.exact, max_states=args.max_states)
    d = raw if args.no_minimize else raw.minimize()
    if args.format == "dot":
        out.write(d.to_dot())
    elif args.format == "hoa":
        out.write(d.to_hoa())
    elif args.format == "rm":
        out.write(d.to_reward_machine())
    else:
        kind = "LTLf" if args.finite else "good prefixes"
        print(f"DFA ({kind}) of {f}: {len(d)} states ({len(raw)} before minimisation), "
              f"initial {d.initial}, accepting {sorted(d.accepting)}", file=out)
        for q in d.states:
            label = d.labels[q]
            if isinstance(label, tuple):  # LTLf: (residual, the trace may end here)
                label = label[0]
            mark = "*" if q in d.accepting else " "
            print(f"{mark}{q}: {label}", file=out)
            for target, guard in d.edges(q):
                print(f"    [{dnf_text(guard, d.atoms)}] -> {target}", file=out)
    return EXIT_OK


def cmd_buchi(args: argparse.Namespace, out: TextIO) -> int:
    """Print the generalised (or, degeneralised, state-based) Büchi automaton in HOA."""
    from .automata.buchi import to_buchi

    a = to_buchi(read_formula(args.formula), max_states=args.max_states)
    out.write((a.degeneralize() if args.degeneralize else a).to_hoa())
    return EXIT_OK


def _print_word(word: Word | Trace, out: TextIO) -> None:
    """A witness: a finite trace (a list of steps) or a lasso ``(prefix, loop)``."""
    if isinstance(word, list):
        print(f"trace: {show_trace(word)}", file=out)
    else:
        prefix, loop = word
        print(f"prefix: {show_trace(prefix) if prefix else '(empty)'}", file=out)
        print(f"loop: {show_trace(loop)}", file=out)


def cmd_sat(args: argparse.Namespace, out: TextIO) -> int:
    """Print ``satisfiable`` and a witness word, or ``unsatisfiable``."""
    from .automata.decide import is_satisfiable, is_satisfiable_finite

    f = read_formula(args.formula)
    word = (is_satisfiable_finite if args.finite else is_satisfiable)(f, args.max_states)
    if word is None:
        print("unsatisfiable", file=out)
        return EXIT_NO
    print("satisfiable", file=out)
    _print_word(word, out)
    return EXIT_OK


def cmd_equiv(args: argparse.Namespace, out: TextIO) -> int:
    """Print ``equivalent``, or ``not equivalent`` and a word on which they differ."""
    from .automata.decide import equivalent, equivalent_finite
    from .semantics import evaluate, evaluate_finite

    a, b = read_formula(args.formula), read_formula(args.other)
    answer = (equivalent_finite if args.finite else equivalent)(a, b, args.max_states)
    if answer is True:
        print("equivalent", file=out)
        return EXIT_OK
    holds = evaluate_finite(a, answer) if args.finite else evaluate(a, *answer)
    print(f"not equivalent: the first formula is {'true' if holds else 'false'} and the "
          f"second {'false' if holds else 'true'} on", file=out)
    _print_word(answer, out)
    return EXIT_NO


def _weights_arg(text: str) -> dict[str, float]:
    weights = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        try:
            weights[key.strip()] = float(value)
        except ValueError:
            raise UsageError(
                f"--weights: expected OP=WEIGHT pairs like 'U=2,X=0', got {item!r}") from None
        if not sep:
            raise UsageError(f"--weights: expected OP=WEIGHT, got {item!r}")
    return weights


def _size_arg(text: str) -> int | tuple[int, int]:
    lo, sep, hi = text.partition("..")
    try:
        return (int(lo), int(hi)) if sep else int(lo)
    except ValueError:
        raise UsageError(
            f"--size: expected a size like 15 or a range like 5..15, got {text!r}") from None


def cmd_rand(args: argparse.Namespace, out: TextIO) -> int:
    """Print ``-n`` random formulas (seeded)."""
    from .random_formulas import random_formulas

    weights = _weights_arg(args.weights) if args.weights else None
    try:
        formulas = random_formulas(args.atoms, args.n, size=_size_arg(args.size), seed=args.seed,
                                   weights=weights, allow_trivial=args.allow_trivial,
                                   unique=not args.allow_duplicates)
    except ValueError as exc:  # the arguments, as random_formulas checked them
        raise UsageError(_flag_names(str(exc), _RAND_FLAGS)) from None
    for f in formulas:
        print(f, file=out)
    return EXIT_OK


# random_formulas' parameter names as the flags of `ltl rand` (longest first)
_RAND_FLAGS = (("allow_trivial", "--allow-trivial"), ("unique=False", "--allow-duplicates"),
               ("weights", "--weights"), ("atoms must", "--atoms must"),
               ("size must", "--size must"), ("a range (lo, hi)", "a range lo..hi"),
               ("a larger size", "a larger --size"), ("more atoms", "more --atoms"),
               ("n must", "-n must"))
# the automata constructions' parameter names as the flags of the automata commands
_CAP_FLAGS = (("raise max_states", "raise --max-states"),
              ("pass letters= to restrict the alphabet", "restrict the letters: --letters one-hot"),
              ("raise max_sequences", "raise --max-sequences"),
              ("restrict letters", "restrict them with --letters one-hot"))
_NO_LETTERS_FLAG = (("raise max_states", "raise --max-states"),
                    ("pass letters= to restrict the alphabet",
                     "ltl reads every letter; ltlcore's letters= restricts them"))


def _flag_names(message: str, names: Sequence[tuple[str, str]]) -> str:
    """An error message of the library with its Python parameter names as CLI flags."""
    for python, flag in names:
        message = message.replace(python, flag)
    return message


def cmd_ldba(args: argparse.Namespace, out: TextIO) -> int:
    """Print the LDBA as a table (parts, labels, guarded edges, ε-jumps), HOA or DOT."""
    from .automata.ldba import to_ldba

    a = to_ldba(read_formula(args.formula), args.letters, max_states=args.max_states)
    if args.format == "hoa":
        out.write(a.to_hoa())
    elif args.format == "dot":
        out.write(a.to_dot())
    else:
        _print_ldba(a, out)
    return EXIT_OK


def _print_ldba(a: LDBA, out: TextIO) -> None:
    from .automata.guards import dnf_text

    jumps = sum(len(a.epsilon(q)) for q in a.states)
    print(f"LDBA ({a.construction}) of {a.formula}: {len(a)} states, {jumps} ε-jumps, "
          f"initial {a.initial}, accepting part {sorted(a.accepting_part)}, sink "
          f"{'none' if a.sink is None else a.sink}", file=out)
    for q in a.states:
        sink = " (rejecting sink)" if a.is_sink(q) else ""
        print(f"{'*' if q in a.accepting_part else ' '}{q}: {a.labels[q]}{sink}", file=out)
        for target, accepting, guard in a.edges(q):
            print(f"    [{dnf_text(guard, a.atoms)}] -> {target}"
                  + (" (accepting)" if accepting else ""), file=out)
        for target in a.epsilon(q):
            print(f"    ε -> {target}", file=out)


def cmd_reach_avoid(args: argparse.Namespace, out: TextIO) -> int:
    """Print the reach-avoid sequences from a state, one per line, shortest first."""
    from .automata.ldba import to_ldba
    from .automata.reach_avoid import reach_avoid

    a = to_ldba(read_formula(args.formula), args.letters, max_states=args.max_states)
    q = a.initial if args.state is None else args.state
    if not 0 <= q < len(a):
        raise UsageError(f"--state {q}: the LDBA has states 0..{len(a) - 1} (see 'ltl ldba')")
    seqs = reach_avoid(a, q, max_sequences=args.max_sequences)
    print(f"state {q}: {a.labels[q]}", file=out)
    if not seqs:
        print("no reach-avoid sequence: no word satisfies the task from this state", file=out)
        return EXIT_NO
    for i, seq in enumerate(seqs, 1):
        print(f"{i}. {seq}", file=out)
    return EXIT_OK


# --------------------------------------------------------------------------- argparse
def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _propositions_arg(text: str) -> list[str]:
    props = [p.strip() for p in text.split(",") if p.strip()]
    if not props:
        raise argparse.ArgumentTypeError("expected comma-separated proposition names")
    return props


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one sub-command per operation."""
    p = OneLineParser(prog="ltl", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name: str, fn: Callable[[argparse.Namespace, TextIO], int], text: str,
            formula: bool = True) -> argparse.ArgumentParser:
        q = sub.add_parser(name, help=text, description=text)
        if formula:
            q.add_argument("formula", help="LTL formula in Spot syntax ('-': read stdin)")
        q.set_defaults(run=fn)
        return q

    add("parse", cmd_parse, "print a formula with its size, height, atoms and tuple form")
    q = add("simplify", cmd_simplify, "print an equivalent simplified formula")
    q.add_argument("--finite", action="store_true", help="simplify under LTLf semantics")
    q = add("progress", cmd_progress, "progress a formula through steps")
    q.add_argument("steps", nargs="*", metavar="STEP",
                   help="one step's true atoms, comma-separated ('' or '-': none)")
    q = add("eval", cmd_eval, "evaluate on a lasso word prefix loop^w, or a finite trace")
    q.add_argument("--prefix", help="steps before the loop, e.g. 'a;b,c;-'")
    q.add_argument("--loop", help="steps repeated forever, e.g. 'c;-'")
    q.add_argument("--finite", action="store_true", help="LTLf: evaluate on --trace")
    q.add_argument("--trace", help="finite trace for --finite, e.g. 'a;b'")
    q = add("tree", cmd_tree, "draw the syntax tree")
    q.add_argument("--out", help="also write an image (png/svg/pdf) with networkx+matplotlib")
    q = add("class", cmd_class, "the lowest Manna-Pnueli class the syntax proves (safety, "
            "guarantee, obligation, recurrence, persistence, reactivity)")
    q.add_argument("--all", action="store_true", help="list every class the syntax proves")
    q = add("sample", cmd_sample, "print tasks sampled from a preset", formula=False)
    q.add_argument("preset", help="preset name (see 'ltl count')")
    q.add_argument("-n", type=int, default=10, help="number of tasks (default 10)")
    q.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    q.add_argument("--propositions", type=_propositions_arg, default=None,
                   help="comma-separated propositions (default a..l)")
    q = add("count", cmd_count, "exact number of distinct tasks of the presets", formula=False)
    q.add_argument("preset", nargs="?", help="one preset (default: all)")
    q.add_argument("--propositions", type=_propositions_arg, default=None,
                   help="comma-separated propositions (default a..l)")
    _add_automata_commands(add)
    return p


@functools.lru_cache(maxsize=1)
def _parser() -> argparse.ArgumentParser:
    """The parser, built once per process (building it costs more than most commands)."""
    return build_parser()


def _add_automata_commands(add: Callable[..., argparse.ArgumentParser]) -> None:
    """The sub-commands of ``ltlcore.automata``, random."""
    def cap(q: argparse.ArgumentParser, default: int) -> None:
        q.add_argument("--max-states", type=_positive_int, default=default,
                       help=f"state cap of the automaton (default {default})")

    q = add("dfa", cmd_dfa, "print the minimal progression DFA (good prefixes, or --finite)")
    q.add_argument("--finite", action="store_true", help="LTLf: accept finite traces")
    q.add_argument("--exact", action="store_true",
                   help="good prefixes: decide each residual's validity (exact language)")
    q.add_argument("--no-minimize", action="store_true", help="print the raw progression DFA")
    fmt = q.add_mutually_exclusive_group()
    fmt.add_argument("--dot", dest="format", action="store_const", const="dot")
    fmt.add_argument("--hoa", dest="format", action="store_const", const="hoa")
    fmt.add_argument("--rm", dest="format", action="store_const", const="rm",
                     help="reward-machine text")
    cap(q, 10_000)
    q = add("buchi", cmd_buchi, "print the generalised Büchi automaton in HOA")
    q.add_argument("--hoa", action="store_true", help="HOA output (the default and only format)")
    q.add_argument("--degeneralize", action="store_true", help="state-based, one set")
    cap(q, 20_000)
    q = add("sat", cmd_sat, "decide satisfiability and print a witness word (exit 0 if "
            "satisfiable, 1 if not)")
    q.add_argument("--finite", action="store_true", help="on finite traces (LTLf)")
    cap(q, 20_000)
    q = add("equiv", cmd_equiv, "decide equivalence and print a word where they differ (exit "
            "0 if equivalent, 1 if not)")
    q.add_argument("other", help="the second formula")
    q.add_argument("--finite", action="store_true", help="on finite traces (LTLf)")
    cap(q, 20_000)
    for name, fn, text in (
            ("ldba", cmd_ldba, "print the limit-deterministic Büchi automaton (ε-jumps into its "
             "accepting part)"),
            ("reach-avoid", cmd_reach_avoid, "print the reach-avoid sequences of the LDBA from a "
             "state (exit 1 if there is none)")):
        q = add(name, fn, text)
        q.add_argument("--letters", choices=("all", "one-hot"), default="all",
                       help="the letters an environment can produce: every set of atoms, or at "
                            "most one atom true (default all)")
        cap(q, 5_000)
        if name == "ldba":
            fmt = q.add_mutually_exclusive_group()
            fmt.add_argument("--hoa", dest="format", action="store_const", const="hoa",
                             help="HOA (ε-jumps as unlabelled edges, as Rabinizer 4 writes them)")
            fmt.add_argument("--dot", dest="format", action="store_const", const="dot",
                             help="Graphviz DOT")
        else:
            q.add_argument("--state", type=int, default=None, metavar="Q",
                           help="the LDBA state to start from (default: the initial state)")
            q.add_argument("--max-sequences", type=_positive_int, default=1_000,
                           help="cap on the sequences enumerated (default 1000)")
    q = add("rand", cmd_rand, "print random formulas (seeded, like randltl)", formula=False)
    q.add_argument("--atoms", type=_propositions_arg, required=True, help="e.g. a,b,c")
    q.add_argument("-n", type=int, default=10, help="number of formulas (default 10)")
    q.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    q.add_argument("--size", default="15",
                   help="tree size, or a range lo..hi (default 15)")
    q.add_argument("--weights", default=None,
                   help="operator weights, e.g. 'U=2,X=0' (keys: ap true false ! X X[!] F G "
                        "& | xor -> <-> U R W M)")
    q.add_argument("--allow-trivial", action="store_true",
                   help="keep formulas that simplify to a constant")
    q.add_argument("--allow-duplicates", action="store_true",
                   help="keep formulas equal to an earlier one after simplification")


def _error(message: str) -> int:
    print(f"ltl: error: {message}", file=sys.stderr)
    return EXIT_USAGE


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ltl`` script; returns the exit status."""
    from .automata.errors import AutomatonTooLarge
    from .automata.reach_avoid import TooManySequences
    from .parser import ParseError
    from .tasks import TaskSpecError

    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # argparse already printed its message
        return int(exc.code or 0)
    try:
        return args.run(args, sys.stdout)
    except ParseError as exc:
        return _error(f"cannot parse formula: {exc}")
    except (AutomatonTooLarge, TooManySequences) as exc:
        flags = _CAP_FLAGS if args.command in ("ldba", "reach-avoid") else _NO_LETTERS_FLAG
        return _error(_flag_names(str(exc), flags))
    except (UsageError, TaskSpecError) as exc:  # others are bugs: traceback
        return _error(str(exc))
    except BrokenPipeError:  # output closed early (e.g. piped into head)
        return EXIT_OK
    except OSError as exc:
        return _error(str(exc))
    except RecursionError:
        return _error("formula too deeply nested")
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
