"""Differential tests against libFAUDES' SupCon on seeded random problems.

Both supervisors must have the same state and transition counts and the same closed and marked languages.
"""
from __future__ import annotations

import pytest

from symsup.examples.random_models import random_problem
from symsup.explicit import synthesize

faudes = pytest.importorskip("faudes", reason="libFAUDES (PyPI faudes) is a test dependency")
from symsup.explicit.language import distinguishing_string  # noqa: E402
from symsup.io.faudes_bridge import from_faudes, supcon  # noqa: E402


def case_parameters(seed: int) -> dict:
    """Sizes, densities and controllable fractions vary with the seed; 1–3 plants, 1–2 specifications."""
    return dict(plants=1 + seed % 3, specs=1 + (seed // 3) % 2, max_states=3 + seed % 5, events=3 + seed % 6,
                density=(0.4, 0.55, 0.7)[seed % 3], controllable_fraction=(0.3, 0.6, 0.85)[(seed // 2) % 3])


def check(seed: int) -> None:
    problem = random_problem(seed, **case_parameters(seed))
    ours = synthesize(problem)
    theirs = supcon(problem.plants, problem.specs)
    assert (ours.controlled_states, ours.controlled_transitions) == (theirs.Size(), theirs.TransRelSize()), seed
    if not ours.empty:
        witness = distinguishing_string(ours.to_automaton(), from_faudes(theirs))
        assert witness is None, f"seed {seed}: languages differ on {witness}"


@pytest.mark.parametrize("block", range(10))
def test_against_libfaudes(block):
    for seed in range(block * 100, block * 100 + 100):  # 1,000 cases in all
        check(seed)


@pytest.mark.slow
@pytest.mark.parametrize("block", range(10, 110))
def test_against_libfaudes_many(block):
    for seed in range(block * 100, block * 100 + 100):
        check(seed)
