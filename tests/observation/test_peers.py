"""Partial observation against the trusted peers on seeded random problems (:mod:`cases`): the supremal
controllable normal supervisor against libFAUDES' ``SupConNorm``, normality against ``IsNormal`` (on closed
languages), and the supremal controllable relatively observable supervisor against TCT's ``supconrobs``. The
closed and marked languages must be equal. Each block must hold non-empty results, and over all blocks some
results must differ from the full-observation supervisor (so that observation was tested at all). TCT cases
that run past :data:`TCT_SECONDS` are counted, at most 5% per block."""
from __future__ import annotations

import faudes
import pytest

from symsup.examples.random_models import random_problem
from symsup.explicit import synthesize
from symsup.explicit.language import distinguishing_string
from symsup.io.faudes_bridge import from_faudes, supcon_inputs, supconnorm, to_faudes, trim_plant
from symsup.io.tct_bridge import supconrobs
from symsup.observation import is_normal, supervise

from observation.cases import case

BLOCK = 100
BLOCKS = 10  # 1,000 cases per peer (TCT: fewer, those past TCT_SECONDS are not compared)
TCT_SECONDS = 5.0  # TCT's supconrobs takes minutes on a few cases: those count as unfinished


def _events(names) -> faudes.EventSet:
    out = faudes.EventSet()
    for n in names:
        out.Insert(n)
    return out


def _faudes_inputs(problem):
    plant, spec = supcon_inputs([to_faudes(a) for a in problem.plants], [to_faudes(a) for a in problem.specs])
    both = faudes.Generator()
    faudes.Parallel(plant, spec, both)  # Lm(G) ∩ Lm(E): SupConNorm marks by its specification only
    return plant, both


def _trimmed(seed: int):
    problem, hidden = case(seed)
    plant_trim = trim_plant(problem)
    return plant_trim, [n for n in hidden if n in plant_trim.event_index]


def _differs_from_full(problem, ours) -> bool:
    """Observation mattered: the full-observation supervisor is non-empty and not ``ours``."""
    full = synthesize(problem)
    return not full.empty and (ours.empty or
                               distinguishing_string(ours.closed_loop(), full.to_automaton()) is not None)


def _compare(ours, theirs) -> bool:
    """True when both are empty or both recognise the same languages (asserted)."""
    if theirs is None:
        assert ours.empty
        return False
    assert not ours.empty
    witness = distinguishing_string(ours.closed_loop(), theirs)
    assert witness is None, f"languages differ on {witness}"
    return True


@pytest.mark.parametrize("block", range(BLOCKS))
def test_normal_against_supconnorm(block):
    nonempty = mattered = 0
    for seed in range(block * BLOCK, (block + 1) * BLOCK):
        problem, hidden = _trimmed(seed)
        result = supconnorm(problem, hidden)
        kinds = {e.name: e.controllable for e in problem.events}
        ours = supervise(problem, hidden, "normal")
        nonempty += _compare(ours, None if result.Size() == 0 else from_faudes(result, kinds))
        mattered += _differs_from_full(problem, ours)
    assert nonempty >= 0.3 * BLOCK, f"only {nonempty} of {BLOCK} supervisors are non-empty"
    assert mattered >= 0.05 * BLOCK, f"observation changed only {mattered} supervisors of the block"


@pytest.mark.parametrize("block", range(3))
def test_normality_against_isnormal(block):
    def closed(g):
        h = faudes.Generator(g)
        h.InjectMarkedStates(h.States())
        return h
    verdicts = set()
    for seed in range(block * BLOCK, (block + 1) * BLOCK):
        problem, hidden = _trimmed(seed)
        plant, spec = _faudes_inputs(problem)
        theirs = faudes.IsNormal(closed(plant), _events(e.name for e in problem.events if e.name not in hidden),
                                 closed(spec))
        ours = is_normal(problem, hidden)
        assert ours == theirs, f"seed {seed}"
        verdicts.add(ours)
    assert verdicts == {True, False}


@pytest.mark.parametrize("block", range(BLOCKS))
def test_relative_against_supconrobs(block, tmp_path):
    nonempty = unfinished = mattered = 0
    for seed in range(block * BLOCK, (block + 1) * BLOCK):
        problem, hidden = case(seed)
        try:
            theirs = supconrobs(problem, hidden, str(tmp_path), timeout=TCT_SECONDS)
        except TimeoutError:
            unfinished += 1
            continue
        ours = supervise(problem, hidden, "relative")
        nonempty += _compare(ours, None if not theirs.transitions and not theirs.marked else theirs)
        mattered += _differs_from_full(problem, ours)
    assert unfinished <= 0.05 * BLOCK, f"TCT did not finish {unfinished} of {BLOCK} cases"
    assert nonempty >= 0.3 * BLOCK, f"only {nonempty} of {BLOCK} supervisors are non-empty"
    assert mattered >= 0.05 * BLOCK, f"observation changed only {mattered} supervisors of the block"


# Problems whose fixpoint needs the lookalikes s' ∈ C̄ − K̄ (strings the first rounds removed), found by
# searching random problems for a difference from the variants that take s' ∈ K̄ only: in condition (i) alone
# (seed 79), in condition (ii) alone (seed 25), in both (seed 3, plain observability: 12 states).
OUTSIDE_K = [(3, 2, 2, 4, 5, ["e0", "e1", "e2"], 6), (79, 2, 2, 5, 6, ["e1", "e5", "e2", "e4"], 0),
             (25, 2, 2, 5, 6, ["e0", "e1", "e4", "e5", "e2", "e3"], 0)]


@pytest.mark.parametrize("seed, plants, specs, max_states, events, hidden, states", OUTSIDE_K)
def test_relative_lookalikes_outside_k(seed, plants, specs, max_states, events, hidden, states, tmp_path):
    problem = random_problem(seed, plants=plants, specs=specs, max_states=max_states, events=events)
    ours = supervise(problem, hidden, "relative")
    assert ours.recognizer.num_states == states
    theirs = supconrobs(problem, hidden, str(tmp_path), timeout=60)
    _compare(ours, None if not theirs.transitions and not theirs.marked else theirs)
