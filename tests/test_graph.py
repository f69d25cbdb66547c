"""Syntax-tree export to networkx and drawing with matplotlib."""

from __future__ import annotations

import pytest

from ltlcore.formula import Atom, Op
from ltlcore.graph import draw, node_label, to_networkx
from ltlcore.parser import parse

nx = pytest.importorskip("networkx")


def test_tree_structure_labels_and_positions():
    f = parse('G(a -> F b) & !"door open" U 1')
    g = to_networkx(f)
    assert isinstance(g, nx.DiGraph) and nx.is_arborescence(g)
    assert g.graph["root"] == 0 and g.nodes[0]["formula"] is f
    assert g.number_of_nodes() == f.size
    assert [g.nodes[n]["label"] for n in sorted(g)] == [
        "&", "G", "->", "a", "F", "b", "U", "!", "door open", "1"]
    for parent, child, data in g.edges(data=True):
        assert g.nodes[parent]["formula"].children[data["position"]] is g.nodes[child]["formula"]


def test_shared_subformulas_are_repeated_as_tree_nodes():
    a = Atom("a")
    f = parse("a U a")
    g = to_networkx(f)
    assert g.number_of_nodes() == 3
    assert [g.nodes[n]["formula"] for n in g.successors(0)] == [a, a]
    positions = sorted(d["position"] for _, _, d in g.edges(0, data=True))
    assert positions == [0, 1]


def test_labels_for_every_operator():
    f = parse("(X a xor X[!] b) <-> (a R b) | (a W b) | (a M 0)")
    labels = {g["label"] for _, g in to_networkx(f).nodes(data=True)}
    assert {"<->", "xor", "X", "X[!]", "|", "R", "W", "M", "0", "a", "b"} <= labels
    assert node_label(parse("1")) == "1" and node_label(parse("F a")) == "F"
    assert to_networkx(f).nodes[0]["op"] is Op.IFF


def test_deep_formula_exports():
    g = to_networkx(parse("!" * 20000 + "a"))
    assert g.number_of_nodes() == 20001 and g.out_degree(0) == 1


def test_free_function_on_formula():
    assert to_networkx(parse("F a")).number_of_nodes() == 2


def test_draw_writes_image(tmp_path):
    pytest.importorskip("matplotlib")
    out = draw(parse("G(a -> F(b & X c)) U !d"), tmp_path / "tree.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = draw(parse("a"), tmp_path / "leaf.svg")
    assert b"<svg" in svg.read_bytes()[:400]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["leaf.svg", "tree.png"]
