"""The hash-consed formula core: interning, flattening, per-node data, traversal, pickling."""

import gc
import pickle

import pytest

from ltlcore.formula import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Next,
    Not,
    Op,
    Or,
    Until,
    interned_count,
)

a, b, c = Atom("a"), Atom("b"), Atom("c")


def test_structurally_equal_formulas_are_one_object():
    assert Until(Not(a), And(b, c)) is Until(Not(Atom("a")), And(Atom("b"), Atom("c")))
    assert Eventually(a) is not Eventually(b)
    assert hash(Eventually(a)) == hash(Eventually(Atom("a")))


def test_and_or_flatten_but_keep_order_and_duplicates():
    assert And(a, And(b, c)) is And(And(a, b), c)
    assert And(a, And(b, c)).children == (a, b, c)
    assert And(b, a) is not And(a, b)
    assert And(a, a).children == (a, a)
    assert And() is TRUE and Or() is FALSE
    assert And(a) is a
    assert And([a, b]) is And(a, b)


def test_constructors_do_not_simplify():
    f = And(a, TRUE)
    assert f.op is Op.AND and f.children == (a, TRUE)


def test_per_node_data():
    f = Until(Not(a), And(b, Eventually(c)))
    assert f.size == 7
    assert f.height == 4
    assert f.atoms == frozenset("abc")
    assert f.temporal_depth == 2
    assert TRUE.atoms == frozenset() and TRUE.size == 1


def test_digest_is_run_independent():
    # blake2b of the name, then tuple hashes of ints: stable across processes
    import hashlib

    assert Atom("a").digest == int.from_bytes(hashlib.blake2b(b"a", digest_size=8).digest(), "big")
    assert Eventually(a).digest == hash((int(Op.EVENTUALLY), a.digest))


def test_sort_key_orders_atoms_by_name_then_by_size():
    ordered = sorted([Eventually(b), c, a, Next(a)], key=lambda f: f.sort_key())
    assert ordered[:2] == [a, c]


def test_subformulas_visits_each_distinct_node_once_children_first():
    f = And(Eventually(a), Always(Eventually(a)))
    subs = list(f.subformulas())
    assert subs.count(Eventually(a)) == 1
    assert subs.index(a) < subs.index(Eventually(a)) < subs.index(Always(Eventually(a)))
    assert subs[-1] is f


def test_fold_and_substitute_handle_deep_nesting_without_recursion():
    f = a
    for _ in range(50_000):
        f = Not(f)
    assert f.height == 50_001
    assert f.fold(lambda n, k: 1 + (k[0] if k else 0)) == 50_001
    g = f.substitute({a: b})
    assert g.atoms == frozenset("b")


def test_wide_conjunction():
    atoms = [Atom(f"p{i}") for i in range(50_000)]
    f = And(atoms)
    assert len(f.children) == 50_000 and f.size == 50_001 and len(f.atoms) == 50_000


def test_pickle_round_trip_reinterns():
    f = Until(Not(a), And(b, Eventually(c)))
    assert pickle.loads(pickle.dumps(f)) is f


def test_interning_table_releases_unused_formulas():
    before = interned_count()
    tmp = [Eventually(Atom(f"fresh{i}")) for i in range(1000)]
    assert interned_count() >= before + 2000
    del tmp
    gc.collect()
    assert interned_count() <= before + 10


def test_bad_constructor_arguments():
    with pytest.raises(TypeError, match="expected a Formula"):
        Not("a")
    with pytest.raises(TypeError, match="atom name must be a str"):
        Atom(3)
    with pytest.raises(ValueError, match="non-empty"):
        Atom("")
    with pytest.raises(TypeError, match="constructors"):
        from ltlcore.formula import Formula

        Formula()


def test_python_operators():
    assert (a & b) is And(a, b)
    assert (a | b) is Or(a, b)
    assert ~a is Not(a)


def test_long_chain_over_distinct_atoms_is_linear():
    f = Atom("p0")
    for i in range(1, 30_000):
        f = Until(Atom(f"p{i}"), f)
    assert len(f.atoms) == 30_000
    assert f.children[1].atoms == f.atoms - {"p29999"}
