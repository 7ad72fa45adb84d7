"""Supervisor reduction (``symsup.reduce``): R is control-equivalent to S — L(R) ∩ L(G) = L(S/G) and
Lm(R) ∩ Lm(G) = Lm(S/G) — by our language equality and independently by libFAUDES (its SupCon, Parallel and
LanguageEquality), its cells form a control congruence (checked pair by pair), and it is no larger than TCT's
``supreduce`` (pitct) run on TCT's own supervisor."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from symsup import Automaton, Problem, synthesize
from symsup.examples.random_models import random_problem
from symsup.examples.textbook import dining_philosophers, small_factory, small_factory_chain, transfer_line
from symsup.reduction import closed_loop, control_equivalent, distinguishing_string, reduce

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))

RANDOM = dict(plants=2, specs=2, max_states=6, events=6, tolerance=0.5, cyclic=True)


def tct_size(problem: Problem, workdir: Path) -> int:
    """States of TCT's supreduce(PLANT, SUP, condat(PLANT, SUP)), SUP = TCT's own supcon."""
    import pitct
    from symsup.io.tct_bridge import supcon
    supcon(problem, str(workdir))
    pitct.condat("DAT", "PLANT", "SUP")
    pitct.supreduce("SIM", "PLANT", "SUP", "DAT")
    return int(pitct.statenum("SIM"))


def test_small_factory_matches_tct(tmp_path):
    pytest.importorskip("pitct")
    sup = synthesize(small_factory(), method="explicit")
    red = reduce(sup)
    assert sup.controlled_states == 12
    assert red.num_states == tct_size(small_factory(), tmp_path / "tct")
    assert red.num_states < sup.controlled_states
    assert control_equivalent(sup, red.automaton)


@pytest.mark.parametrize("name,problem", [("transfer_line", transfer_line()), ("small_factory(2)", small_factory(2)),
                                          ("small_factory_chain(3,2)", small_factory_chain(3, 2)),
                                          ("dining_philosophers(4)", dining_philosophers(4))])
def test_textbook_no_larger_than_tct(name, problem, tmp_path):
    pytest.importorskip("pitct")
    sup = synthesize(problem, method="explicit")
    red = reduce(sup)
    assert red.num_states <= tct_size(problem, tmp_path / "tct"), name
    assert red.num_states < sup.controlled_states, name
    assert control_equivalent(sup, red.automaton), name


def _control_data_by_api(sup):
    """E, D, M, T per row of S from the Supervisor interface alone (no reduction code)."""
    rows = sup.state_tuples().tolist()
    src, ev, dst = sup.transitions()
    names = [n for n, _ in sup.model.events]
    ctrl = [n for n, c in sup.model.events if c]
    has = {(int(s), names[int(e)]) for s, e in zip(src, ev)}
    enabled = [{n for n in ctrl if (x, n) in has} for x in range(len(rows))]
    disabled = [{n for n in ctrl if (x, n) not in has and sup.plant_enables(n, r)} for x, r in enumerate(rows)]
    marked = sup.marked_rows()
    plant_marked = [all(q in c.marked for c, q in zip(sup.problem.plants, r)) for r in rows]
    return enabled, disabled, marked, plant_marked, (src, ev, dst)


def test_cells_are_a_control_congruence():
    checked = 0
    for seed in range(20):
        problem = random_problem(seed, **RANDOM)
        sup = synthesize(problem, method="explicit")
        if sup.empty:
            continue
        red = reduce(sup)
        cells = red.cells
        assert np.array_equal(red.rows, sup.state_tuples())
        enabled, disabled, marked, plant_marked, (src, ev, dst) = _control_data_by_api(sup)
        n = len(cells)
        for x in range(n):
            for y in range(n):
                if cells[x] == cells[y]:
                    assert not enabled[x] & disabled[y], (seed, x, y)
                    assert not (plant_marked[x] and plant_marked[y] and marked[x] != marked[y]), (seed, x, y)
        target: dict[tuple[int, int], int] = {}
        for s, e, d in zip(src.tolist(), ev.tolist(), dst.tolist()):
            assert target.setdefault((int(cells[s]), e), int(cells[d])) == cells[d], seed
        checked += int(red.num_states < sup.controlled_states)
    assert checked >= 12


@pytest.mark.parametrize("seeds", [pytest.param(range(60), id="60"),
                                   pytest.param(range(1000, 1600), id="600", marks=pytest.mark.slow)])
def test_random_control_equivalent_and_no_larger_than_tct(seeds, tmp_path):
    pytest.importorskip("pitct")
    empty = smaller = 0
    for seed in seeds:
        problem = random_problem(seed, **RANDOM)
        sup = synthesize(problem, method="explicit")
        if sup.empty:
            empty += 1
            assert reduce(sup).num_states == 0
            continue
        red = reduce(sup)
        assert distinguishing_string(sup, red.automaton) is None, seed
        assert red.num_states <= tct_size(problem, tmp_path / f"tct{seed}"), seed
        smaller += int(red.num_states < sup.controlled_states)
    assert empty <= len(seeds) // 3 and smaller >= len(seeds) // 2, (empty, smaller)


def _faudes_closed(g):
    import faudes
    h = faudes.System(g)
    faudes.PrefixClosure(h)
    return h


@pytest.mark.parametrize("seeds", [pytest.param(range(120, 170), id="50"),
                                   pytest.param(range(2000, 2600), id="600", marks=pytest.mark.slow)])
def test_random_against_libfaudes(seeds):
    """S by libFAUDES' SupCon, R ‖ G by libFAUDES' Parallel, equality by its LanguageEquality (marked and
    closed). (Sizes against libFAUDES' SupReduce are in benchmarks/reduction.py, each run in its own process:
    SupReduce crashes on some of these models, e.g. seed 160, and keeps L(S/G) but not always Lm(S/G).)"""
    faudes = pytest.importorskip("faudes")
    from symsup.io.faudes_bridge import compose, supcon, to_faudes
    nontrivial = 0
    for seed in seeds:
        problem = random_problem(seed, **RANDOM)
        sup_f = supcon(problem.plants, problem.specs)
        sup = synthesize(problem, method="explicit")
        assert (sup_f.Size() == 0) == sup.empty, seed
        if sup.empty:
            continue
        red = reduce(sup)
        plant = compose([to_faudes(a) for a in problem.plants])
        loop = faudes.System()
        faudes.Parallel(to_faudes(red.automaton), plant, loop)
        assert faudes.LanguageEquality(loop, sup_f), seed
        assert faudes.LanguageEquality(_faudes_closed(loop), _faudes_closed(sup_f)), seed
        nontrivial += int(red.num_states < sup.controlled_states)
    assert nontrivial >= len(seeds) // 2, nontrivial


def test_checker_rejects_a_wrong_reduction():
    """The language check fails when R allows too much (one state, every event: R ∩ G = G) or too little."""
    wrong = 0
    for seed in range(20):
        problem = random_problem(seed, **RANDOM)
        sup = synthesize(problem, method="explicit")
        if sup.empty:
            continue
        red = reduce(sup, tries=1).automaton
        ev = red.events
        everything = Automaton("ALL", ev, ("x",), 0, frozenset([0]), tuple((0, e, 0) for e in range(len(ev))))
        plant_all = closed_loop(everything, sup.model)
        too_much = not control_equivalent(sup, everything)
        assert too_much == (distinguishing_string(sup, plant_all) is not None)
        dropped = Automaton("R-", ev, red.states, red.initial, red.marked, red.transitions[1:])
        assert not control_equivalent(sup, dropped) or sup.controlled_transitions == 0, seed
        wrong += too_much
    assert wrong >= 8


def test_symbolic_supervisor_same_reduction():
    for problem in (small_factory(), transfer_line(), dining_philosophers(3)):
        sym, exp = synthesize(problem), synthesize(problem, method="explicit")
        rs, re = reduce(sym), reduce(exp)
        assert rs.num_states == re.num_states and rs.num_transitions == re.num_transitions
        assert control_equivalent(sym, rs.automaton)


def test_bad_options():
    from symsup.errors import SymsupError
    sup = synthesize(small_factory(), method="explicit")
    for kw in ({"tries": 0}, {"max_states": -1}, {"tries": 1.5}):
        with pytest.raises(SymsupError, match="reduce: "):
            reduce(sup, **kw)
