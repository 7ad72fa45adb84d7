"""Seeded random problems on every engine against libFAUDES' SupCon: the same state and transition counts and
the same closed and marked languages.  The generator's parameters sweep sizes, densities and controllable
fractions; cases whose supervisor is empty still compare counts (both must be empty), and each block of cases
must be at least 80% non-empty (so the default run holds over 1,000 language comparisons)."""
from __future__ import annotations

import faudes  # noqa: F401  (a declared test dependency: its absence fails the suite)
import pytest

from symsup.examples.random_models import random_problem, varied_parameters
from symsup.explicit.language import distinguishing_string
from symsup.io.faudes_bridge import from_faudes, supcon

from engines import ENGINES

CASES = {"explicit": 1000, "symbolic-cudd": 400, "symbolic-autoref": 100}  # per default run; more under slow
BLOCK = 50


def larger_parameters(seed: int) -> dict:
    """The slow run's cases: 2–3 plants of up to 12 states (supervisors up to ~10^4 states)."""
    return {**varied_parameters(seed), "plants": 2 + seed % 2, "max_states": 5 + seed % 8}


def check(engine, seed: int, parameters=varied_parameters) -> bool:
    """Compare one case; True when the supervisor is non-empty (so the language check ran)."""
    problem = random_problem(seed, **parameters(seed))
    ours = engine.synthesize(problem)
    theirs = supcon(problem.plants, problem.specs)
    assert (ours.controlled_states, ours.controlled_transitions) == (theirs.Size(), theirs.TransRelSize()), seed
    if ours.empty:
        return False
    witness = distinguishing_string(ours.to_automaton(), from_faudes(theirs))
    assert witness is None, f"seed {seed}: languages differ on {witness}"
    return True


@pytest.mark.parametrize("engine, block", [pytest.param(e, b, id=f"{e.name}-{b}") for e in ENGINES
                                           for b in range(CASES[e.name] // BLOCK)])
def test_against_libfaudes(engine, block):
    nonempty = sum(check(engine, seed) for seed in range(block * BLOCK, (block + 1) * BLOCK))
    assert nonempty >= 0.8 * BLOCK, f"only {nonempty} of {BLOCK} cases have a non-empty supervisor"


@pytest.mark.slow
@pytest.mark.parametrize("block", range(20, 220))
def test_against_libfaudes_many(engine, block):
    nonempty = sum(check(engine, seed, larger_parameters) for seed in range(block * BLOCK, (block + 1) * BLOCK))
    assert nonempty >= 0.7 * BLOCK, f"only {nonempty} of {BLOCK} cases have a non-empty supervisor"
