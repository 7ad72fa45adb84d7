"""Seeded random control problems for differential testing (explicit vs symbolic vs libFAUDES)."""
from __future__ import annotations

import numpy as np

from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem


def random_automaton(rng: np.random.Generator, name: str, events: list[Event], num_states: int,
                     density: float, marked_fraction: float) -> Automaton:
    """A deterministic automaton: each (state, event) gets a transition with probability ``density``."""
    trans = []
    for q in range(num_states):
        for e in range(len(events)):
            if rng.random() < density:
                trans.append((q, e, int(rng.integers(num_states))))
    marked = frozenset(int(q) for q in np.flatnonzero(rng.random(num_states) < marked_fraction))
    return Automaton(name, tuple(events), tuple(f"s{q}" for q in range(num_states)), 0, marked, tuple(trans))


def random_problem(seed: int, *, plants: int = 2, specs: int = 1, max_states: int = 5, events: int = 5,
                   density: float = 0.6, controllable_fraction: float = 0.6, marked_fraction: float = 0.7,
                   shared_fraction: float = 0.5) -> Problem:
    """A random problem: ``plants`` plant and ``specs`` specification components over ``events`` events.

    Each plant takes a random subset of Σ (every event belongs to at least one plant); each specification a
    random subset of the plant events of size ≈ ``shared_fraction`` · |Σ|.  Sizes are drawn in
    1..``max_states``.
    """
    rng = np.random.default_rng(seed)
    sigma = [Event(f"e{k}", bool(rng.random() < controllable_fraction)) for k in range(events)]
    owner = rng.integers(plants, size=events)
    result_plants = []
    for p in range(plants):
        alphabet = [e for k, e in enumerate(sigma) if owner[k] == p or rng.random() < shared_fraction]
        if not alphabet:
            alphabet = [sigma[int(rng.integers(events))]]
        result_plants.append(random_automaton(rng, f"G{p}", alphabet, int(rng.integers(1, max_states + 1)),
                                              density, marked_fraction))
    used = sorted({e.name for a in result_plants for e in a.events})
    by_name = {e.name: e for e in sigma}
    result_specs = []
    for s in range(specs):
        size = max(1, int(round(shared_fraction * len(used))))
        alphabet = [by_name[n] for n in sorted(rng.choice(used, size=min(size, len(used)), replace=False))]
        result_specs.append(random_automaton(rng, f"E{s}", alphabet, int(rng.integers(1, max_states + 1)),
                                             density + 0.2, marked_fraction + 0.2))
    return Problem(result_plants, result_specs)
