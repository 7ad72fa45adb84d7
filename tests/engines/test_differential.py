"""Seeded random problems on every engine against libFAUDES' SupCon: the same state and transition counts and
the same closed and marked languages.  The generator's parameters sweep sizes, densities and controllable
fractions; cases whose supervisor is empty still compare counts (both must be empty)."""
from __future__ import annotations

import faudes  # noqa: F401  (a declared test dependency: its absence fails the suite)
import pytest

from symsup.examples.random_models import random_problem
from symsup.explicit.language import distinguishing_string
from symsup.io.faudes_bridge import from_faudes, supcon

from engines import ENGINES

CASES = {"explicit": 1000, "symbolic-cudd": 400, "symbolic-autoref": 100}  # per default run; more under slow
BLOCK = 50


def case_parameters(seed: int) -> dict:
    """Sizes, densities and controllable fractions vary with the seed; 1–3 plants, 1–2 specifications."""
    return dict(plants=1 + seed % 3, specs=1 + (seed // 3) % 2, max_states=3 + seed % 5, events=3 + seed % 6,
                density=(0.4, 0.55, 0.7)[seed % 3], controllable_fraction=(0.3, 0.6, 0.85)[(seed // 2) % 3])


def check(engine, seed: int) -> bool:
    """Compare one case; True when the supervisor is non-empty (so the language check ran)."""
    problem = random_problem(seed, **case_parameters(seed))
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
    assert nonempty >= BLOCK // 4, f"only {nonempty} of {BLOCK} cases have a non-empty supervisor"


@pytest.mark.slow
@pytest.mark.parametrize("block", range(20, 220))
def test_against_libfaudes_many(engine, block):
    for seed in range(block * BLOCK, (block + 1) * BLOCK):
        check(engine, seed)
