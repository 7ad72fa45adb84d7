"""Seeded random control problems for differential testing (explicit vs symbolic vs libFAUDES)."""
from __future__ import annotations

import numpy as np

from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem


def random_automaton(rng: np.random.Generator, name: str, events: list[Event], num_states: int,
                     density: float, marked_fraction: float, tolerance: float = 0.0,
                     cyclic: bool = False) -> Automaton:
    """A deterministic automaton: each (state, event) gets a transition with probability ``density``; a
    (state, σ ∈ Σu) pair left without one gets a self-loop with probability ``tolerance`` (a specification
    that mostly follows the uncontrollable events, so supC is rarely empty). ``cyclic`` first lays a cycle
    s0 → s1 → … → s0 on random events and marks s0, so the automaton is strongly connected and nonblocking."""
    succ: dict[tuple[int, int], int] = {}
    if cyclic:
        for q in range(num_states):
            succ[q, int(rng.integers(len(events)))] = (q + 1) % num_states
    for q in range(num_states):
        for e in range(len(events)):
            if (q, e) in succ:
                continue
            if rng.random() < density:
                succ[q, e] = int(rng.integers(num_states))
            elif tolerance and not events[e].controllable and rng.random() < tolerance:
                succ[q, e] = q
    trans = [(q, e, d) for (q, e), d in sorted(succ.items())]
    marked = frozenset(int(q) for q in np.flatnonzero(rng.random(num_states) < marked_fraction)) | (
        {0} if cyclic else set())
    return Automaton(name, tuple(events), tuple(f"s{q}" for q in range(num_states)), 0, marked, tuple(trans))


def random_problem(seed: int, *, plants: int = 2, specs: int = 1, max_states: int = 5, events: int = 5,
                   density: float = 0.6, controllable_fraction: float = 0.6, marked_fraction: float = 0.7,
                   shared_fraction: float = 0.5, tolerance: float = 0.0, cyclic: bool = False) -> Problem:
    """A random problem: ``plants`` plant and ``specs`` specification components over ``events`` events.

    Each plant takes a random subset of Σ (every event belongs to at least one plant); each specification a
    random subset of the plant events of size ≈ ``shared_fraction`` · |Σ|.  Sizes are drawn in
    1..``max_states``; ``tolerance`` (see :func:`random_automaton`) applies to the specifications, ``cyclic`` to every
    component.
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
                                              density, marked_fraction, cyclic=cyclic))
    used = sorted({e.name for a in result_plants for e in a.events})
    by_name = {e.name: e for e in sigma}
    result_specs = []
    for s in range(specs):
        size = max(1, int(round(shared_fraction * len(used))))
        alphabet = [by_name[n] for n in sorted(rng.choice(used, size=min(size, len(used)), replace=False))]
        result_specs.append(random_automaton(rng, f"E{s}", alphabet, int(rng.integers(1, max_states + 1)),
                                             density + 0.2, marked_fraction + 0.2, tolerance, cyclic))
    return Problem(result_plants, result_specs)


def varied_parameters(seed: int) -> dict:
    """Generator parameters that sweep with the seed (1–3 plants, 1–2 specifications, 3–7 states, 3–8 events,
    densities, controllable fractions, tolerances) on cyclic components: ≈ 89% of the first 1,000 seeds have a
    non-empty supC (the tests count and assert it), up to a few thousand states."""
    return dict(plants=1 + seed % 3, specs=1 + (seed // 3) % 2, max_states=3 + seed % 5, events=3 + seed % 6,
                density=(0.4, 0.55, 0.7)[seed % 3], controllable_fraction=(0.3, 0.6, 0.85)[(seed // 2) % 3],
                tolerance=(0.4, 0.7, 0.9)[(seed // 6) % 3], cyclic=True)
