"""ESCET's automatic ordering chain (sorted → DCSH → FORCE → sliding window) and the orders around it: valid
permutations, the metrics' values, and the properties each step promises."""
from __future__ import annotations

import itertools
import random

import numpy as np
import pytest
import scipy.sparse as sp

from symsup.examples.textbook import dining_philosophers, small_factory, transfer_line
from symsup.model.efa import BOOL, Efa, IntT, Op, Variable, VarRef
from symsup.symbolic import ordering
from symsup.symbolic.ordering import (ORDERS, dcsh, force_converged, incidence, model_order, sliding_window, sloan,
                                      sorted_order, span, variable_order, weighted_cuthill_mckee, wes)


def inc_of(edges: list[set[int]], n: int) -> sp.csr_matrix:
    rows = [r for r, h in enumerate(edges) for _ in h]
    cols = [v for h in edges for v in h]
    return sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(edges), n))


def random_hypergraph(rng: random.Random, n: int, m: int, max_size: int = 4) -> list[set[int]]:
    return [set(rng.sample(range(n), rng.randint(1, min(max_size, n)))) for _ in range(m)]


def pair_efa(n: int, pairs: list[tuple[int, int]], names: list[str]) -> Efa:
    """``n`` unowned integer variables (model order = index order) and one invariant ``x_a ≠ x_b`` per pair:
    the hyperedges are exactly the pairs."""
    t = IntT(0, 1)
    variables = [Variable(names[i], "disc", t, 0, 1) for i in range(n)]
    invs = [Op("ne", (VarRef(a, t), VarRef(b, t)), BOOL) for a, b in pairs]
    return Efa(variables, [], [], [], [], [], invs, {}, {})


def naive_sliding_window(inc: sp.csr_matrix, start: list[int], w: int) -> list[int]:
    """ESCET's algorithm with the full span recomputed for every permutation."""
    order = list(start)
    w = min(w, len(order))
    for s in range(len(order) - w + 1):
        best, best_span = order, span(inc, order)
        for p in itertools.permutations(order[s:s + w]):
            cand = order[:s] + list(p) + order[s + w:]
            c = span(inc, cand)
            if c < best_span:
                best, best_span = cand, c
        order = best
    return order


# -- every order -------------------------------------------------------------------------------------------
@pytest.mark.parametrize("problem", [small_factory(1), transfer_line(3, 1), dining_philosophers(5)],
                         ids=["small_factory", "transfer_line", "dining5"])
@pytest.mark.parametrize("method", ORDERS)
def test_every_order_is_a_permutation(method: str, problem) -> None:
    efa = problem.efa
    got = variable_order(efa, method)
    assert sorted(got) == list(range(len(efa.variables)))


@pytest.mark.parametrize("method", ORDERS)
@pytest.mark.parametrize("n", [1, 2, 3])
def test_tiny_models(method: str, n: int) -> None:
    efa = pair_efa(n, [(i, i + 1) for i in range(n - 1)], [f"v{n - i}" for i in range(n)])
    assert sorted(variable_order(efa, method)) == list(range(n))


def test_sorted_is_by_name() -> None:
    efa = pair_efa(4, [(0, 1), (2, 3)], ["c", "a", "d", "b"])
    assert sorted_order(efa) == [1, 3, 0, 2]
    assert variable_order(efa, "sorted") == [1, 3, 0, 2]


# -- WES and DCSH -------------------------------------------------------------------------------------------
def test_wes_by_hand() -> None:
    """Hyperedges {0}, {0}, {1, 2} over n = 3, |E| = 3, terms (2·b/n)·(b − t + 1) over n·|E| = 9: identity
    (2/3 + 2/3 + 2·2) / 9 = 16/27; reversed (2 + 2 + (4/3)·2) / 9 = 20/27; the span is 1 either way."""
    inc = inc_of([{0}, {0}, {1, 2}], 3)
    assert wes(inc, [0, 1, 2]) == pytest.approx(16 / 27)
    assert wes(inc, [2, 1, 0]) == pytest.approx(20 / 27)
    assert span(inc, [0, 1, 2]) == span(inc, [2, 1, 0]) == 1


def test_dcsh_picks_least_wes_candidate(monkeypatch: pytest.MonkeyPatch) -> None:
    """With the two orderers fixed, DCSH returns the least-WES of them and their reverses: here the reverse
    of the weighted Cuthill–McKee order (the busy variable 0 on top)."""
    edges = [{0}, {0}, {0, 1}, {2, 3}]
    inc = inc_of(edges, 4)
    cands = {"sloan": [1, 2, 3, 0], "wcm": [3, 2, 1, 0]}
    monkeypatch.setattr(ordering, "sloan", lambda sub: list(cands["sloan"]))
    monkeypatch.setattr(ordering, "weighted_cuthill_mckee", lambda sub: list(cands["wcm"]))
    all4 = [cands["sloan"], cands["wcm"], cands["sloan"][::-1], cands["wcm"][::-1]]
    w = [wes(inc, o) for o in all4]
    assert int(np.argmin(w)) == 3 and len(set(w)) == 4  # the case discriminates
    assert dcsh(inc, [0, 1, 2, 3]) == [0, 1, 2, 3]
    # the candidates are computed on the columns in the given order, and mapped back
    assert dcsh(inc, [3, 2, 1, 0]) == min(([[3, 2, 1, 0][k] for k in o] for o in all4), key=lambda o: wes(inc, o))


def test_dcsh_real_orderers_least_wes() -> None:
    rng = random.Random(3)
    for _ in range(20):
        n = rng.randint(3, 12)
        inc = inc_of(random_hypergraph(rng, n, rng.randint(2, 15)), n)
        cands = [sloan(inc), weighted_cuthill_mckee(inc)]
        cands += [c[::-1] for c in cands]
        got = dcsh(inc, list(range(n)))
        assert sorted(got) == list(range(n))
        assert wes(inc, got) == pytest.approx(min(wes(inc, c) for c in cands))


def test_weighted_cuthill_mckee_follows_heavy_path() -> None:
    """A path 0 - 1 - 2 - 3 given with scrambled columns: breadth first from an end is the path."""
    inc = inc_of([{2, 0}, {0, 3}, {3, 1}], 4)  # path 2 - 0 - 3 - 1
    got = weighted_cuthill_mckee(inc)
    assert got in ([2, 0, 3, 1], [1, 3, 0, 2])


# -- FORCE --------------------------------------------------------------------------------------------------
def _force_until_no_gain(inc: sp.csr_matrix, start: list[int]) -> int:
    n = inc.shape[1]
    size = np.maximum(np.asarray(inc.sum(axis=1)).ravel(), 1)
    deg = np.asarray(inc.sum(axis=0)).ravel()
    order, best = list(start), span(inc, start)
    for _ in range(10 * int(np.ceil(np.log(n)))):
        pos = np.empty(n)
        pos[order] = np.arange(n)
        new = np.where(deg > 0, (inc.T @ ((inc @ pos) / size)) / np.maximum(deg, 1), pos)
        order = list(np.lexsort((pos, new)))
        if span(inc, order) >= best:
            break
        best = span(inc, order)
    return best


def test_force_converged_keeps_best_through_increases() -> None:
    rng = random.Random(5)
    strictly = 0
    for _ in range(60):
        n = rng.randint(4, 25)
        inc = inc_of(random_hypergraph(rng, n, rng.randint(3, 30)), n)
        start = rng.sample(range(n), n)
        got = force_converged(inc, start)
        assert sorted(got) == list(range(n))
        assert span(inc, got) <= _force_until_no_gain(inc, start) <= span(inc, start)
        strictly += span(inc, got) < _force_until_no_gain(inc, start)
    assert strictly > 0  # continuing past a non-improving iteration pays off somewhere
    assert force_converged(inc, start, max_iter=0) == start


# -- sliding window -----------------------------------------------------------------------------------------
def test_sliding_window_matches_full_recomputation_and_never_increases_span() -> None:
    rng = random.Random(7)
    for _ in range(80):
        n = rng.randint(1, 11)
        inc = inc_of(random_hypergraph(rng, n, rng.randint(1, 12)), n)
        start = rng.sample(range(n), n)
        w = rng.choice([2, 3, 4])
        got = sliding_window(inc, start, w)
        assert got == naive_sliding_window(inc, start, w)
        assert span(inc, got) <= span(inc, start)


def test_sliding_window_optimum_by_hand() -> None:
    """Four variables, hyperedges {0, 3} twice and {1, 2}: the one window is the whole order, and the best
    arrangement puts 0 next to 3 and 1 next to 2 (span 1 + 1 + 1 = 3, from 3 + 3 + 1 = 7); a chain whose
    neighbours are swapped pairwise, 1 0 3 2 5 4, is straightened to span n − 1 = 5 by windows of 4."""
    inc = inc_of([{0, 3}, {0, 3}, {1, 2}], 4)
    assert span(inc, [0, 1, 2, 3]) == 7
    got = sliding_window(inc, [0, 1, 2, 3])
    assert span(inc, got) == 3
    assert got == [0, 3, 1, 2]  # the first least-span arrangement, in lexicographic order
    chain = inc_of([{i, i + 1} for i in range(5)], 6)
    start = [1, 0, 3, 2, 5, 4]
    assert span(chain, start) == 9  # 1 + 3 + 1 + 3 + 1
    assert span(chain, sliding_window(chain, start)) == 5
    with pytest.raises(ValueError):
        sliding_window(chain, start, 13)


def test_sliding_window_large_window_chunks_permutations() -> None:
    """w = 9 (9! permutations, evaluated in chunks) still finds the chain's optimum."""
    n = 9
    chain = inc_of([{i, i + 1} for i in range(n - 1)], n)
    start = [4, 0, 7, 2, 8, 1, 6, 3, 5]
    assert span(chain, sliding_window(chain, start, 9)) == n - 1


# -- the chain ----------------------------------------------------------------------------------------------
def test_escet_recovers_scrambled_chain() -> None:
    """Hyperedges {c0, c1}, {c1, c2}, … over variables whose indices and names are both scrambled: sorted,
    model and the hyperedge listing all disagree with the chain, and ``escet`` finds span n − 1."""
    n = 30
    rng = random.Random(11)
    chain = rng.sample(range(n), n)  # chain[k]: the variable at chain position k
    names = [f"x{rng.randrange(10 ** 6):06d}" for _ in range(n)]
    pairs = [(chain[k], chain[k + 1]) for k in range(n - 1)]
    rng.shuffle(pairs)
    efa = pair_efa(n, pairs, names)
    inc = incidence(efa, list(range(n)))
    sort = sorted_order(efa)
    assert span(inc, sort) > 3 * n and span(inc, model_order(efa)) > 3 * n
    got = variable_order(efa, "escet")
    assert sorted(got) == list(range(n))
    assert span(inc, got) == n - 1
