"""Ψ as a shared ROBDD built from listed rows (symsup.explicit.psi), against the function it must be: every
code of every variable evaluated through the node table (care="all": exactly Ψ_e = always[e] ∨ ∃i (c = codes[i]
∧ allowed[i, e]); care="listed": equal to it on the listed codes)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from symsup.explicit.psi import psi_nodes_from_rows, variable_bits

from explicit.test_efa import evaluate_nodes


def _all_codes(sizes):
    return np.array(list(itertools.product(*(range(int(n)) for n in sizes))), dtype=np.int64).reshape(-1, len(sizes))


def _expected(codes, allowed, always, grid):
    listed = {tuple(c): i for i, c in enumerate(codes.tolist())}
    out = np.zeros((len(grid), len(always)), dtype=bool)
    for k, c in enumerate(grid.tolist()):
        i = listed.get(tuple(c))
        out[k] = always | (allowed[i] if i is not None else False)
    return out


def _assert_reduced_ordered(nodes):
    """A shared ROBDD: terminals 0 and 1 first, every inner node's children in the table and testing later
    variables, no node with equal children, no two nodes alike, every root in the table."""
    var, low, high, top = nodes.var, nodes.low, nodes.high, len(nodes.var_comp)
    assert var[:2].tolist() == [top, top] and (var[2:] < top).all()
    assert ((0 <= nodes.roots) & (nodes.roots < len(var))).all()
    for child in (low[2:], high[2:]):
        assert ((0 <= child) & (child < len(var))).all() and (var[child] > var[2:]).all()
    assert (low[2:] != high[2:]).all()
    assert len(set(zip(var[2:].tolist(), low[2:].tolist(), high[2:].tolist()))) == len(var) - 2


def _check(sizes, codes, allowed, always):
    always = np.asarray(always, dtype=bool)
    sizes, codes = np.asarray(sizes), np.asarray(codes, dtype=np.int64).reshape(-1, len(sizes))
    allowed = np.asarray(allowed, dtype=bool).reshape(len(codes), len(always))
    grid = _all_codes(sizes)
    want = _expected(codes, allowed, always, grid)
    exact = psi_nodes_from_rows(sizes, codes, allowed, always)  # care="all" is the default
    assert (evaluate_nodes(exact, grid) == want).all()
    restricted = psi_nodes_from_rows(sizes, codes, allowed, always, care="listed")
    if len(codes):
        rows = [grid.tolist().index(c) for c in codes.tolist()]
        assert (evaluate_nodes(restricted, codes) == want[rows]).all()
    for nodes in (exact, restricted):
        _assert_reduced_ordered(nodes)
        assert all(a.dtype == np.int64 for a in (nodes.var, nodes.low, nodes.high, nodes.roots, nodes.var_comp,
                                                  nodes.var_bit))
    return exact


def test_variable_bits_most_significant_first_and_none_for_one_value():
    comp, bit = variable_bits(np.array([3, 1, 4, 2]))
    assert comp.tolist() == [0, 0, 2, 2, 3] and bit.tolist() == [1, 0, 1, 0, 0]
    comp, bit = variable_bits(np.array([1, 1]))
    assert comp.shape == bit.shape == (0,) and comp.dtype == bit.dtype == np.int64


def test_edge_cases():
    # nothing listed: Ψ_e = always[e] everywhere
    n = _check([2, 3], np.zeros((0, 2)), np.zeros((0, 2)), [True, False])
    assert n.roots.tolist() == [1, 0]
    # every listed state allows everything the others do not: nothing to build
    _check([2, 2], [[0, 1], [1, 0]], [[True, True], [True, True]], [False, False])
    # one listed state (a single leaf of the code tree), one event allowed there, the other nowhere
    n = _check([2, 2], [[1, 0]], [[True, False]], [False, False])
    assert n.roots[1] == 0 and len(n.var) > 2
    # variables of one value have no bits: a one-state model that disables its event
    n = _check([1, 1], [[0, 0]], [[False, True]], [False, False])
    assert n.roots.tolist() == [0, 1] and n.var_comp.shape == (0,)
    with pytest.raises(ValueError, match=r"^unknown care set 'some' \(choose from all, listed\)$"):
        psi_nodes_from_rows(np.array([2]), np.zeros((0, 1), dtype=np.int64), np.zeros((0, 1), dtype=bool),
                            np.zeros(1, dtype=bool), care="some")


@pytest.mark.parametrize("seed", range(40))
def test_random_rows(seed):
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 6, size=rng.integers(1, 4))
    grid = _all_codes(sizes)
    codes = grid[rng.random(len(grid)) < rng.uniform(0.2, 1.0)]
    ne = int(rng.integers(1, 5))
    _check(sizes, codes, rng.random((len(codes), ne)) < 0.5, rng.random(ne) < 0.2)
