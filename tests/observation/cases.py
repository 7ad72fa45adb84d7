"""Seeded random partial-observation problems for the peer comparisons: small plants and specifications (TCT's
``supconrobs`` and libFAUDES' ``SupConNorm`` grow fast), each event unobservable with probability 0.5 and at
least one unobservable. For libFAUDES the plant is the trim of G = G1 ‖ G2: its ``SupConNorm`` takes the plant's
language as the closure of Lm(G), which equals L(G) only for a trim G
(:func:`symsup.io.faudes_bridge.trim_plant`)."""
from __future__ import annotations

import numpy as np

from symsup.examples.random_models import random_problem
from symsup.model.problem import Problem


def parameters(seed: int) -> dict:
    return {"plants": 1 + seed % 2, "specs": 1 + seed % 2, "max_states": 3 + seed % 4, "events": 4 + seed % 3,
            "density": 0.5 + 0.1 * (seed % 3), "controllable_fraction": 0.5 + 0.1 * (seed % 4)}


def case(seed: int) -> tuple[Problem, list[str]]:
    problem = random_problem(seed, **parameters(seed))
    rng = np.random.default_rng(10_000 + seed)
    names = [e.name for e in problem.events]
    hidden = [n for n in names if rng.random() < 0.5] or [names[int(rng.integers(len(names)))]]
    return problem, hidden
