"""Task samplers: grammar conformance, seeding, exact counts vs brute-force enumeration,
presets, pickling and the myopic reasoning vector."""

from __future__ import annotations

import functools
import itertools
import pickle
import random

import pytest

from ltlcore import tasks
from ltlcore.formula import (
    FALSE,
    TRUE,
    And,
    Atom,
    Eventually,
    Formula,
    Next,
    Not,
    Op,
    Or,
    Until,
)
from ltlcore.tasks import (
    Avoidance,
    FixedTasks,
    PartiallyOrdered,
    canonical,
)
from ltlrl.envs.myopic import myopic_vector

a, b, c, d = (Atom(x) for x in "abcd")


# ----------------------------------------------------------------- brute-force enumerators
@functools.cache
def enumerate_partially_ordered(props, min_depth, max_depth, min_conj, max_conj):
    """Every formula the Partially-Ordered grammar yields under our constraints."""
    terms = [(frozenset([p]), Atom(p)) for p in props]
    terms += [(frozenset([p, q]), Or(Atom(p), Atom(q))) for p in props for q in props if p != q]

    def sequences(depth, banned):
        for used, term in terms:
            if used & banned:
                continue
            if depth == 1:
                yield Eventually(term)
            else:
                for rest in sequences(depth - 1, used):
                    yield Eventually(And(term, rest))

    seqs = [s for dep in range(min_depth, max_depth + 1) for s in sequences(dep, frozenset())]
    out = set()
    for k in range(min_conj, max_conj + 1):
        for combo in itertools.product(seqs, repeat=k):
            out.add(And(*combo))
    return frozenset(out)


@functools.cache
def enumerate_avoidance(props, min_depth, max_depth, min_conj, max_conj):
    """Every formula the Avoidance grammar yields with no proposition used twice."""

    def sequence(pairs):
        (p, q), rest = pairs[0], pairs[1:]
        if not rest:
            return Until(Not(Atom(p)), Atom(q))
        return Until(Not(Atom(p)), And(Atom(q), sequence(rest)))

    out = set()
    for k in range(min_conj, max_conj + 1):
        for depths in itertools.product(range(min_depth, max_depth + 1), repeat=k):
            for chosen in itertools.permutations(props, 2 * sum(depths)):
                conj, i = [], 0
                for dep in depths:
                    conj.append(sequence([chosen[i + 2 * j: i + 2 * j + 2] for j in range(dep)]))
                    i += 2 * dep
                out.add(And(*conj))
    return frozenset(out)


def distinct(formulas, convention):
    if convention == "syntax":
        return len(set(formulas))
    return len({canonical(f, dedupe=convention == "set") for f in formulas})


PO_TINY = [("abc", 1, 2, 1, 2), ("abcd", 1, 2, 1, 2), ("abc", 2, 3, 1, 1), ("abcd", 1, 1, 2, 3)]
AV_TINY = [("abcd", 1, 2, 1, 1), ("abcdef", 1, 1, 1, 3),
           pytest.param(("abcdefgh", 1, 2, 1, 2), marks=pytest.mark.slow)]


@pytest.mark.parametrize("config", PO_TINY)
@pytest.mark.parametrize("convention", tasks.CONVENTIONS)
def test_partially_ordered_count_matches_enumeration(config, convention):
    props, *bounds = config
    enumerated = enumerate_partially_ordered(tuple(props), *bounds)
    assert PartiallyOrdered(tuple(props), *bounds).count(convention) == distinct(
        enumerated, convention
    )


@pytest.mark.parametrize("config", AV_TINY)
@pytest.mark.parametrize("convention", tasks.CONVENTIONS)
def test_avoidance_count_matches_enumeration(config, convention):
    props, *bounds = config
    enumerated = enumerate_avoidance(tuple(props), *bounds)
    assert Avoidance(tuple(props), *bounds).count(convention) == distinct(enumerated, convention)


def test_disjunction_probability_extremes_change_the_count():
    props = tuple("abcd")
    none = PartiallyOrdered(props, 1, 2, 1, 1, disjunction_probability=0.0)
    assert none.count() == 4 + 4 * 3  # singles only
    always = PartiallyOrdered(props, 1, 2, 1, 1, disjunction_probability=1.0)
    assert always.count() == 12 + 12 * 2  # ordered pairs, then a pair over the other two
    assert all(f.size > 1 and "|" in str(f) for f in (always.sample(i) for i in range(50)))


@pytest.mark.parametrize(
    "sampler, enumerate_",
    [(PartiallyOrdered(tuple("abc"), 1, 2, 1, 1), enumerate_partially_ordered),
     (Avoidance(tuple("abcd"), 1, 2, 1, 1), enumerate_avoidance)],
)
def test_sampler_support_is_exactly_the_enumeration(sampler, enumerate_):
    expected = enumerate_(sampler.propositions, sampler.min_depth, sampler.max_depth,
                          sampler.min_conjuncts, sampler.max_conjuncts)
    rng = random.Random(7)
    seen = {sampler.sample(rng) for _ in range(4000)}
    assert seen == expected
    assert len(seen) == sampler.count()


# ----------------------------------------------------------------- grammar conformance
def po_sequence_terms(seq: Formula) -> list[Formula]:
    """Decompose ``F(t & F(...))`` into its terms, asserting the shape on the way."""
    terms = []
    while True:
        assert seq.op is Op.EVENTUALLY
        body = seq.children[0]
        if body.op is Op.AND:
            assert len(body.children) == 2
            terms.append(body.children[0])
            seq = body.children[1]
        else:
            terms.append(body)
            return terms


def test_partially_ordered_samples_follow_the_grammar():
    sampler = tasks.preset("partially-ordered")
    rng = random.Random(0)
    disjunctions = singles = 0
    for _ in range(500):
        f = sampler.sample(rng)
        conjuncts = f.children if f.op is Op.AND else (f,)
        assert 1 <= len(conjuncts) <= 4
        for seq in conjuncts:
            terms = po_sequence_terms(seq)
            assert 1 <= len(terms) <= 5
            for t in terms:
                if t.op is Op.OR:
                    assert len(t.children) == 2 and all(x.op is Op.AP for x in t.children)
                    assert t.children[0] is not t.children[1]
                    disjunctions += 1
                else:
                    assert t.op is Op.AP
                    singles += 1
            for t1, t2 in zip(terms, terms[1:]):
                assert not (t1.atoms & t2.atoms)
    ratio = disjunctions / (disjunctions + singles)
    assert 0.2 < ratio < 0.3  # the paper's 0.25


def avoidance_levels(seq: Formula) -> int:
    """Depth of ``!p U (q & ...)``, asserting the shape."""
    depth = 0
    while True:
        assert seq.op is Op.UNTIL
        avoid, rest = seq.children
        assert avoid.op is Op.NOT and avoid.children[0].op is Op.AP
        depth += 1
        if rest.op is Op.AP:
            return depth
        assert rest.op is Op.AND and rest.children[0].op is Op.AP
        seq = rest.children[1]


def test_avoidance_samples_follow_the_grammar():
    sampler = tasks.preset("avoidance")
    rng = random.Random(1)
    depths = set()
    for _ in range(500):
        f = sampler.sample(rng)
        conjuncts = f.children if f.op is Op.AND else (f,)
        assert 1 <= len(conjuncts) <= 2
        levels = [avoidance_levels(s) for s in conjuncts]
        depths.update(levels)
        # no proposition used twice: 2 distinct atoms per level
        assert len(f.atoms) == 2 * sum(levels)
    assert depths == {1, 2, 3}


# ----------------------------------------------------------------- seeding, rng kinds
@pytest.mark.parametrize("name", tasks.preset_names())
def test_same_seed_same_tasks(name):
    sampler = tasks.preset(name)
    first = [sampler.sample(random.Random(42)) for _ in range(3)]
    assert first == [sampler.sample(random.Random(42)) for _ in range(3)]
    assert [sampler(5) for _ in range(2)] == [sampler.sample(5)] * 2
    rng1, rng2 = random.Random(9), random.Random(9)
    assert [sampler(rng1) for _ in range(20)] == [sampler(rng2) for _ in range(20)]
    assert len({sampler(rng1) for _ in range(20)}) > 1


def test_numpy_generators_are_accepted_by_duck_typing():
    np = pytest.importorskip("numpy")
    for sampler in (tasks.preset("partially-ordered"), tasks.preset("avoidance")):
        for make in (np.random.default_rng, np.random.RandomState):
            xs = [sampler(make(3)) for _ in range(2)]
            assert xs[0] is xs[1]
            rng = make(4)
            assert len({sampler(rng) for _ in range(30)}) > 10


def test_bad_rng_is_rejected():
    with pytest.raises(TypeError, match="rng"):
        tasks.preset("avoidance").sample("seed")
    with pytest.raises(TypeError, match="rng"):
        tasks.preset("avoidance").sample(True)


# ----------------------------------------------------------------- presets
PAPER_PRESETS = {
    "partially-ordered": (PartiallyOrdered, 1, 5, 1, 4),
    "avoidance": (Avoidance, 1, 3, 1, 2),
    "partially-ordered-depth": (PartiallyOrdered, 15, 15, 2, 4),
    "partially-ordered-conjuncts": (PartiallyOrdered, 3, 5, 12, 12),
    "avoidance-depth": (Avoidance, 6, 6, 1, 1),
    "avoidance-conjuncts": (Avoidance, 2, 2, 3, 3),
    "zones-avoidance": (Avoidance, 1, 2, 1, 1),
}


@pytest.mark.parametrize("name", PAPER_PRESETS)
def test_presets_have_the_papers_parameters(name):
    cls, *bounds = PAPER_PRESETS[name]
    s = tasks.preset(name)
    assert type(s) is cls
    assert (s.min_depth, s.max_depth, s.min_conjuncts, s.max_conjuncts) == tuple(bounds)
    assert s.propositions == tuple("abcdefghijkl")
    assert pickle.loads(pickle.dumps(s)) == s
    f = s.sample(0)
    assert f.atoms <= set(s.propositions)


def test_unknown_preset_lists_valid_names():
    with pytest.raises(ValueError) as err:
        tasks.preset("nope")
    for name in PAPER_PRESETS:
        assert name in str(err.value)


def test_legacy_ltl2action_names():
    s = tasks.preset("Eventually_1_5_1_4")
    assert s == tasks.preset("partially-ordered")
    assert tasks.preset("Until_1_3_1_2") == tasks.preset("avoidance")


def test_preset_over_custom_propositions():
    s = tasks.preset("zones-avoidance", propositions=["J", "W", "R", "Y"])
    assert s.count() == 4 * 3 + 4 * 3 * 2 * 1
    assert s.sample(0).atoms <= {"J", "W", "R", "Y"}
    assert tasks.preset("zones-avoidance", propositions="J,W,R,Y") == s


def test_avoidance_with_too_few_propositions_says_so():
    with pytest.raises(ValueError, match="12 distinct propositions.*only 4"):
        tasks.preset("avoidance", propositions="a,b,c,d")


@pytest.mark.parametrize("kwargs", [dict(min_depth=0), dict(min_depth=3, max_depth=2),
                                    dict(min_conjuncts=2, max_conjuncts=1)])
def test_bad_ranges_are_rejected(kwargs):
    with pytest.raises(ValueError, match="range"):
        PartiallyOrdered(**kwargs)


def test_bad_propositions_are_rejected():
    with pytest.raises(ValueError, match="distinct"):
        PartiallyOrdered(("a", "b", "a"))
    with pytest.raises(ValueError, match="at least 3"):
        PartiallyOrdered(("a", "b"), max_depth=2)
    with pytest.raises(ValueError, match="non-empty"):
        Avoidance(())
    with pytest.raises(ValueError, match="convention"):
        tasks.preset("avoidance").count("ordered")


def test_paper_task_space_sizes():
    """The exact sizes documented in docs/ltlcore.md (12 propositions)."""
    po, av = tasks.preset("partially-ordered"), tasks.preset("avoidance")
    assert po.count() == 61364072466124915012489320559632137741400
    assert po.count() > 5 * 10**39 > po.count("commutative")
    assert av.count() == 1019898132
    assert av.count() > 970_000_000 > av.count("commutative") == 510287712


# ----------------------------------------------------------------- fixed tasks
def test_fixed_tasks():
    fixed = FixedTasks([Eventually(Or(a, b)), Eventually(Or(b, a)), Eventually(c)])
    assert fixed.count() == 3 and fixed.count("commutative") == 2
    assert fixed.propositions == ("a", "b", "c")
    rng = random.Random(0)
    assert {fixed(rng) for _ in range(100)} == set(fixed.formulas)
    assert pickle.loads(pickle.dumps(fixed)) == fixed
    with pytest.raises(ValueError):
        FixedTasks([])


def test_canonical_sorts_and_dedupes():
    assert canonical(And(Eventually(b), Eventually(a))) is canonical(
        And(Eventually(a), Eventually(b))
    )
    assert canonical(And(a, a)) is And(a, a)
    assert canonical(And(a, a), dedupe=True) is a
    assert canonical(Until(Not(Or(b, a)), c)) is Until(Not(Or(a, b)), c)


# ----------------------------------------------------------------- myopic vector
PROPS = ("a", "b", "c", "d")


def test_myopic_on_partially_ordered():
    f = And(Eventually(And(a, Eventually(b))), Eventually(c))
    assert myopic_vector(f, PROPS) == (1, 0, 1, 0)
    assert myopic_vector(Eventually(Or(a, b)), PROPS) == (1, 1, 0, 0)


def test_myopic_on_avoidance():
    f = Until(Not(a), And(b, Until(Not(c), d)))
    assert myopic_vector(f, PROPS) == (-1, 1, 0, 0)


def test_myopic_compares_with_the_idle_step():
    # X a: any single step leads to a; no proposition makes a difference now
    assert myopic_vector(Next(a), PROPS) == (0, 0, 0, 0)
    assert myopic_vector(TRUE, PROPS) == (0, 0, 0, 0)
    assert myopic_vector(FALSE, PROPS) == (-1, -1, -1, -1)


def test_myopic_vector_on_sampled_tasks_matches_progress():
    from ltlcore import progress

    sampler = tasks.preset("avoidance")
    rng = random.Random(3)
    for _ in range(30):
        f = sampler(rng)
        vec = myopic_vector(f, tasks.LETTERS)
        for p, v in zip(tasks.LETTERS, vec):
            after = progress(f, {p})
            assert (v == -1) == (after is FALSE)
            assert (v == 0) == (after is progress(f, set()))
        # exactly the first-level goals progress, the first-level avoids falsify
        goals = {x.children[1].name if x.children[1].op is Op.AP else x.children[1].children[0].name
                 for x in (f.children if f.op is Op.AND else (f,))}
        assert {p for p, v in zip(tasks.LETTERS, vec) if v == 1} == goals


def test_partially_ordered_tasks_are_never_falsified():
    from ltlcore import progress

    sampler, rng = tasks.preset("partially-ordered"), random.Random(11)
    steps = [frozenset()] + [frozenset((p,)) for p in tasks.LETTERS]
    for _ in range(40):
        f = sampler(rng)
        for _ in range(40):
            f = progress(f, rng.choice(steps))
            assert f is not FALSE


@pytest.mark.parametrize("name", ["partially-ordered", "avoidance", "avoidance-depth"])
def test_following_the_myopic_vector_solves_sampled_tasks(name):
    """Every sampled task is solvable, and taking a +1 letter each step reaches TRUE."""
    from ltlcore import progress

    sampler, rng = tasks.preset(name), random.Random(5)
    for _ in range(25):
        f = sampler(rng)
        for _ in range(200):
            if f is TRUE:
                break
            vec = myopic_vector(f, sampler.propositions)
            f = progress(f, {rng.choice([p for p, v in zip(sampler.propositions, vec) if v == 1])})
        assert f is TRUE


# --------------------------------------------------------------------------- infinite horizon
INFINITE = ["recurrence", "recurrence-safety", "persistence", "response"]


def _letters_once(f) -> bool:
    """Whether no proposition occurs at two places of the formula tree."""
    seen: list[str] = []

    def walk(node) -> None:
        if node.op is Op.AP:
            seen.append(node.name)
        for child in node.children:
            walk(child)
    walk(f)
    return len(seen) == len(set(seen))


@pytest.mark.parametrize("name", INFINITE)
def test_infinite_presets_are_seeded_never_cosafe_and_use_each_letter_once(name):
    from ltlcore.hierarchy import is_cosafe
    sampler = tasks.preset(name)
    draws = [sampler.sample(random.Random(seed)) for seed in range(200)]
    assert draws == [sampler.sample(random.Random(seed)) for seed in range(200)]
    assert len(set(draws)) > 20
    assert all(not is_cosafe(f) and _letters_once(f) for f in draws)
    assert all(f.atoms <= set(tasks.LETTERS) for f in draws)
    assert pickle.loads(pickle.dumps(sampler)) == sampler


def test_recurrence_draws_each_kind_and_its_safety_constraint():
    sampler = tasks.Recurrence(tasks.LETTERS, 1, 1, min_safety=2, max_safety=2)
    shapes = {str(sampler.sample(random.Random(seed))).split(" & G")[0][:5]
              for seed in range(100)}
    assert any(s.startswith("GF(!") for s in shapes)      # reach-avoid
    assert any(s.startswith("GF(") and "!" not in s for s in shapes)  # sequence
    assert any(not s.startswith("GF(") for s in shapes)   # reach
    f = sampler.sample(random.Random(0))
    safety = [c for c in f.children if c.op is Op.ALWAYS and c.children[0].op is Op.NOT]
    assert len(safety) == 1 and len(safety[0].children[0].children[0].children) == 2


def test_persistence_and_response_shapes():
    f = tasks.Persistence(("a", "b", "c"), 2, 2).sample(random.Random(1))
    assert f.op is Op.EVENTUALLY and f.children[0].op is Op.ALWAYS
    assert f.children[0].children[0].op is Op.OR
    g = tasks.Response(("a", "b", "c", "d"), 2, 2).sample(random.Random(1))
    assert g.op is Op.AND and all(c.op is Op.ALWAYS for c in g.children)
    assert all(c.children[0].op is Op.IMPLIES for c in g.children)


@pytest.mark.parametrize("make, word", [
    (lambda: tasks.Recurrence(("a", "b", "c"), 2, 2), "up to 4 distinct"),
    (lambda: tasks.Recurrence(tasks.LETTERS, kinds=("loop",)), "kinds must be some of"),
    (lambda: tasks.Persistence(("a",), 1, 1, 1, 1), "up to 2 distinct"),
    (lambda: tasks.Response(("a", "b", "c"), 2, 2), "up to 4 distinct"),
    (lambda: tasks.Recurrence(tasks.LETTERS, min_safety=2, max_safety=1), "safety"),
])
def test_infinite_samplers_reject_what_they_cannot_draw(make, word):
    with pytest.raises(tasks.TaskSpecError, match=word):
        make()


def test_the_zones_infinite_presets_fit_four_colours():
    colours = ("blue", "green", "yellow", "magenta")
    for name in ("zones-recurrence", "zones-persistence"):
        sampler = tasks.preset(name, colours)
        assert all(sampler.sample(random.Random(s)).atoms <= set(colours) for s in range(50))


@pytest.mark.parametrize("sampler", [
    tasks.Response(("a", "b", "c", "d"), 1, 2),
    tasks.Recurrence(("a", "b", "c"), 1, 1, min_safety=0, max_safety=1),
    tasks.Recurrence(("a", "b", "c", "d"), 1, 2, kinds=("reach", "sequence")),
    tasks.Persistence(("a", "b", "c", "d"), 1, 2, 0, 1),
], ids=lambda s: type(s).__name__)
def test_infinite_counts_equal_the_distinct_draws_modulo_and_or_order(sampler):
    seen = {canonical(sampler.sample(random.Random(seed))) for seed in range(20_000)}
    assert len(seen) == sampler.count("commutative") == sampler.count("set")
    assert sampler.count("syntax") >= sampler.count("commutative")
