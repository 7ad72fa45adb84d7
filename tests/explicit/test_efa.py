"""The explicit engine on EFA state spaces: multi-word state codes beyond 2^63, the three indices agreeing, the
memory/state/time budget, CIF models against their expected counts, and the supervisor interface (Ψ as nodes)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from symsup.errors import BudgetExceeded
from symsup.examples.textbook import small_factory_chain
from symsup.examples.towers import cat_mouse_tower
from symsup.explicit import equivalent, plant_states, synchronous_product, synthesize
from symsup.explicit import index as index_module
from symsup.explicit.language import distinguishing_string
from symsup.explicit.supervisor import ExplicitSupervisor
from symsup.supervisor import PsiNodes, Supervisor

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "models" / "cif"
# controlled-system states of ESCET benchmark models (benchmarks/results/cif_models.md, both engines agreeing)
BENCHMARK_COUNTS = {"agv/agv.cif": 4406, "cat_mouse_tower/cat_mouse_tower_v1_n5_k1.cif": 579,
                    "dining_philosophers/dining_philosophers.cif": 241, "festo/station6.cif": 13824,
                    "multi_agent_formation/multi_agent_formation.cif": 304, "swarm/swarm_formation.cif": 138,
                    "wafer_scanner/wafer_scanner_n1/Wafer0.cif": 358}


def counts(sup: ExplicitSupervisor) -> tuple[int, int, int, int]:
    return (sup.stats["product_states"], sup.stats["product_transitions"], sup.controlled_states,
            sup.controlled_transitions)


# -- state codes beyond one word ----------------------------------------------------------------------------------
def test_tower_beyond_one_word_matches_libfaudes():
    import faudes  # a declared test dependency
    from symsup.io.faudes_bridge import compose, from_faudes, to_faudes
    problem = cat_mouse_tower(8, 1)  # 40 rooms: 40² · 3⁴⁰ ≈ 1.9e22 product codes, 1544 reachable states
    sup = synthesize(problem)
    assert sup.coder.space >= 2 ** 63 and sup.coder.words > 1
    plant = compose([to_faudes(a) for a in problem.plants])
    spec = compose([plant] + [to_faudes(a) for a in problem.specs])  # G ‖ E: small, unlike ‖ E alone
    theirs = faudes.System()
    faudes.SupCon(plant, spec, theirs)
    assert (sup.controlled_states, sup.controlled_transitions) == (theirs.Size(), theirs.TransRelSize())
    assert distinguishing_string(sup.to_automaton(), from_faudes(theirs)) is None


@pytest.mark.parametrize("make", [lambda: small_factory_chain(4, 3), lambda: cat_mouse_tower(3, 2)],
                         ids=["factory-4x3", "tower-3x2"])
@pytest.mark.parametrize("word_bits", [6, 12])
def test_multi_word_index_agrees_with_single_word(make, word_bits):
    single, multi = synthesize(make()), synthesize(make(), word_bits=word_bits)
    assert single.coder.words == 1 and multi.coder.words > 1
    assert counts(multi) == counts(single)
    assert equivalent(multi.to_automaton(), single.to_automaton())
    assert all(multi.contains(r) for r in single.state_tuples()[::97].tolist())


def test_hash_collisions_are_resolved(monkeypatch):
    reference = synthesize(small_factory_chain(4, 3), word_bits=6)
    monkeypatch.setattr(index_module, "hash_words", lambda codes: codes[:, 0] % 5)  # collides all the time
    colliding = synthesize(small_factory_chain(4, 3), word_bits=6)
    assert counts(colliding) == counts(reference)
    assert all(colliding.contains(r) for r in reference.state_tuples()[::37].tolist())


def test_sorted_single_word_index_agrees_with_dense(monkeypatch):
    dense = synthesize(small_factory_chain(4, 3))
    monkeypatch.setattr(index_module, "DENSE_INDEX_LIMIT", 0)
    assert counts(synthesize(small_factory_chain(4, 3))) == counts(dense)


# -- the budget -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("limit", [{"max_bytes": 100_000}, {"max_states": 1000}, {"time_limit": 1e-9}],
                         ids=["memory", "states", "time"])
def test_budget_exceeded(limit):
    with pytest.raises(BudgetExceeded) as info:
        synthesize(small_factory_chain(4, 3), **limit)
    assert info.value.exit_status == 3 and str(info.value).startswith("explicit: ")


def test_budget_suffices():
    assert synthesize(small_factory_chain(4, 3), max_states=5184, max_bytes=1 << 26).controlled_states == 3000


# -- CIF models -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(BENCHMARK_COUNTS))
def test_cif_benchmark_counts(name, require):
    path = SHARED / "benchmarks" / name
    require(path.exists(), "../shared (ESCET benchmark models) is not available")
    from symsup.cif import load
    sup = synthesize(load(path).efa)
    assert sup.controlled_states == BENCHMARK_COUNTS[name]
    check_interface(sup)


# -- the supervisor interface -----------------------------------------------------------------------------------------
def evaluate_nodes(nodes: PsiNodes, codes: np.ndarray) -> np.ndarray:
    """``bool[len(codes), |Σ|]``: Ψ read from the node table at the given variable codes."""
    node = np.broadcast_to(nodes.roots, (len(codes), len(nodes.roots))).copy()
    rows = np.arange(len(codes))[:, None]
    for _ in range(len(nodes.var_comp)):
        v = nodes.var[node]
        inner = v < len(nodes.var_comp)
        vv = np.where(inner, v, 0)
        bit = (codes[rows, nodes.var_comp[vv]] >> nodes.var_bit[vv]) & 1
        node = np.where(inner, np.where(bit == 1, nodes.high[node], nodes.low[node]), node)
    return node == 1


def check_interface(sup: ExplicitSupervisor) -> None:
    """Ψ's node tables against ``psi``, guards against edges and cubes, X0 first, membership."""
    rows = sup.state_tuples()
    events = sup.model.events
    controllable = np.array([c for _, c in events])
    psi = ~sup.disabled
    sample = range(0, len(rows), max(1, len(rows) // 200))
    assert all(sup.psi(n, rows[x].tolist()) == psi[x, e] for x in sample for e, (n, _) in enumerate(events))
    low = np.array([v.low for v in sup.model.variables])
    for care in ("controlled", "all"):
        assert (evaluate_nodes(sup.psi_nodes(care), rows - low) == psi).all()
    assert psi[:, ~controllable].all()
    rng = np.random.default_rng(0)
    high = np.array([v.high for v in sup.model.variables])
    some = rng.integers(low, high + 1, size=(500, len(low)))
    off = some[sup.rows_of(some) < 0]  # off X, Ψ(σ) = 0 for σ ∈ Σc under care="all"
    assert len(off) and (evaluate_nodes(sup.psi_nodes("all"), off - low) == ~controllable).all()
    src, ev, _ = sup.transitions()
    for e, (n, c) in enumerate(events):
        if c:
            assert set(np.flatnonzero(sup.guards[n]).tolist()) == set(src[ev == e].tolist())
            assert len(sup.guard_cubes(e)) == int(sup.guards[n].sum())
    assert [tuple(sorted(c.items())) for c in sup.initial_cubes()] == \
        [tuple((v, frozenset([x])) for v, x in enumerate(r)) for r in rows[:sup.initial_count()].tolist()]
    assert (sup.rows_of(rows) == np.arange(len(rows))).all()
    for x in sample[::20]:
        for e, (n, c) in enumerate(events):
            assert sup.disabled[x, e] == (c and sup.plant_enables(n, rows[x].tolist()) and not sup.guards[n][x])


def test_problem_interface():
    sup = synthesize(small_factory_chain(3, 2))
    check_interface(sup)
    assert len(sup.psi_nodes("controlled").var) < len(sup.psi_nodes("all").var)  # restricted to X: smaller
    assert not sup.initial_restricted() and sup.initial_count() == 1
    assert sup.disabled_counts() == Supervisor.disabled_counts(sup) != {}  # the interface's per-state definition
    assert sup.stats["seconds_product"] >= 0 and sup.stats["iterations"]["supc"] >= 1


def test_plant_states_ignore_requirements():
    p = cat_mouse_tower(2, 1)  # the room specifications keep cat and mouse apart, the plant does not
    expected = synchronous_product(p.plants).num_states
    assert plant_states(p) == expected > synthesize(p).stats["product_states"]
    free = dataclasses.replace(p.efa, initial=p.efa.initial[:len(p.plants)])  # any initial room counts
    assert plant_states(free) == expected
