"""The text forms of the CIF writer: cube merging, guards in disjunctive normal form, literals, escaped names.
(The written guards' meaning is checked by the oracle in test_writer.py; these fix the form ESCET users read.)"""
from __future__ import annotations

import random

from symsup.cif.writer import _dnf, _literal, _name, merge_cubes
from symsup.model.efa import BoolT, EnumT, IntT, Variable


def _covered(cubes, sizes):
    """The set of assignments (tuples over all variables) a list of cubes covers (a missing variable: any)."""
    from itertools import product
    return {x for x in product(*(range(n) for n in sizes))
            if any(all(x[v] in vals for v, vals in c.items()) for c in cubes)}


def test_merge_cubes_merges_until_no_two_differ_in_one_variable():
    # two cubes that differ only in a: one cube
    assert merge_cubes([{0: frozenset({0})}, {0: frozenset({1})}]) == [{0: frozenset({0, 1})}]
    # merging on b (the second variable) makes a merge on a possible: it needs a second round
    cubes = [{0: frozenset({0}), 1: frozenset({0})}, {0: frozenset({0}), 1: frozenset({1})},
             {0: frozenset({1}), 1: frozenset({0, 1})}]
    assert merge_cubes(cubes) == [{0: frozenset({0, 1}), 1: frozenset({0, 1})}]
    # a variable missing from a cube (any value) absorbs the other cube's values of it
    assert merge_cubes([{0: frozenset({1}), 1: frozenset({2})}, {1: frozenset({2})}]) == [{1: frozenset({2})}]
    # nothing to merge: the cubes come back as they are
    apart = [{0: frozenset({0}), 1: frozenset({0})}, {0: frozenset({1}), 1: frozenset({1})}]
    assert merge_cubes(apart) == apart


def test_merge_cubes_keeps_the_union_on_random_cubes():
    rng = random.Random(7)
    sizes = (3, 2, 4)
    for _ in range(200):
        cubes = [{v: frozenset(rng.sample(range(n), rng.randint(1, n))) for v, n in enumerate(sizes)
                  if rng.random() < 0.8} for _ in range(rng.randint(1, 6))]
        merged = merge_cubes(cubes)
        assert _covered(merged, sizes) == _covered(cubes, sizes)
        assert len(merged) <= len(cubes)


X = Variable("x", "disc", IntT(0, 3), 0, 3)
B = Variable("b", "disc", BoolT(), 0, 1)
M = Variable("m", "loc", EnumT(("idle", "busy", "off")), 0, 2, owner=0)
E = Variable("p.e", "disc", EnumT(("red", "green", "blue"), scope="p"), 0, 2)


def test_dnf_forms():
    vs = [X, B]
    assert _dnf(vs, []) == "false"
    assert _dnf(vs, [{}]) == "true"
    assert _dnf(vs, [{0: frozenset({0, 1, 2, 3})}]) == "true"  # the whole domain: no literal
    # a cube that is everything makes the disjunction true, whatever the others say
    assert _dnf(vs, [{}, {0: frozenset({1}), 1: frozenset({1})}]) == "true"
    # one term is not parenthesised; two terms with spaces are, a bare name is not
    assert _dnf(vs, [{0: frozenset({1}), 1: frozenset({1})}]) == "x = 1 and b"
    assert _dnf(vs, [{0: frozenset({1}), 1: frozenset({1})}, {0: frozenset({2}), 1: frozenset({0})}]) == (
        "(x = 1 and b) or (x = 2 and not b)")
    assert _dnf(vs, [{1: frozenset({1})}, {0: frozenset({2}), 1: frozenset({0})}]) == "b or (x = 2 and not b)"


def test_literal_forms():
    assert _literal(X, frozenset()) == "false"
    assert _literal(X, frozenset({2})) == "x = 2"
    assert _literal(X, frozenset({0, 3})) == "(x = 0 or x = 3)"
    assert (_literal(B, frozenset({1})), _literal(B, frozenset({0}))) == ("b", "not b")
    assert _literal(M, frozenset({1})) == "m.busy"
    assert _literal(M, frozenset({0, 2})) == "(m.idle or m.off)"
    assert _literal(E, frozenset({1})) == "p.e = p.green"


def test_names_escape_keywords_in_every_part():
    assert _name("g.plant.event") == "g.$plant.$event"
    assert _name("a.b") == "a.b"
    assert _literal(Variable("g.plant", "loc", EnumT(("on", "initial")), 0, 1, owner=0),
                    frozenset({1})) == "g.$plant.$initial"
