"""Shared helpers of the symbolic-engine tests: seeded random problems and a guard-driven closed loop."""
from __future__ import annotations

import random
from collections import deque

import numpy as np

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.symbolic import SymbolicSupervisor


def random_problem(seed: int) -> Problem:
    """2–3 plants and 1–2 specifications over a shared alphabet of 3–7 events (mixed controllability).

    Each component is laid on a cycle 0 → 1 → … → 0 (strongly connected, 0 marked) before random edges are
    added, and specifications follow most uncontrollable events they do not constrain (self-loops), so supC is
    non-empty in most cases (``test_random_cases_are_mostly_nonempty`` counts them).
    """
    rng = random.Random(seed)
    events = {f"e{k}": rng.random() < 0.55 for k in range(rng.randint(3, 7))}
    names = list(events)

    def automaton(name: str, alphabet: list[str], n: int, density: float, tolerance: float) -> Automaton:
        succ = {(q, rng.choice(alphabet)): (q + 1) % n for q in range(n)}
        for q in range(n):
            for e in alphabet:
                if (q, e) in succ:
                    continue
                if rng.random() < density:
                    succ[q, e] = rng.randrange(n)
                elif not events[e] and rng.random() < tolerance:
                    succ[q, e] = q
        trans = [(str(q), e, str(d)) for (q, e), d in succ.items()]
        marked = ["0"] + [str(q) for q in range(1, n) if rng.random() < 0.5]
        return Automaton.build(name, {e: events[e] for e in alphabet}, trans, "0", marked,
                               states=[str(q) for q in range(n)])

    plants = []
    for i in range(rng.randint(2, 3)):
        alphabet = rng.sample(names, rng.randint(2, len(names)))
        plants.append(automaton(f"G{i}", alphabet, rng.randint(2, 5), rng.uniform(0.4, 0.9), 0.0))
    if any(not any(e in p.event_index for p in plants) for e in names):  # every event in some plant
        covered = {e for p in plants for e in p.event_names}
        plants.append(automaton("Gx", sorted(set(names) - covered) or names[:1], 2, 0.8, 0.0))
    specs = []
    plant_events = sorted({e for p in plants for e in p.event_names})
    for j in range(rng.randint(1, 2)):
        alphabet = rng.sample(plant_events, rng.randint(1, len(plant_events)))
        specs.append(automaton(f"E{j}", alphabet, rng.randint(2, 6), rng.uniform(0.5, 0.95), 0.95))
    return Problem(plants, specs)


def closed_loop(sup: SymbolicSupervisor) -> tuple[set[tuple[int, ...]], int, bool]:
    """Run the plant under the guards alone: (reached product states, transitions, nonblocking).

    From x0, σ ∈ Σ occurs at x iff every plant with σ enables it and, for σ ∈ Σc, ``sup.enabled(σ, x)``.
    Specifications only track the run; an occurrence they cannot follow raises AssertionError (the guards or
    controllability allowed too much).
    """
    p = sup.problem
    comps = p.components
    tables = [a.table() for a in comps]
    x0 = tuple(a.initial for a in comps)
    seen = {x0}
    edges: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
    queue = deque([x0])
    while queue:
        x = queue.popleft()
        for ev in p.events:
            parts = [i for i, a in enumerate(comps) if ev.name in a.event_index]
            plants = [i for i in parts if i < len(p.plants)]
            if any(tables[i][x[i], comps[i].event_index[ev.name]] < 0 for i in plants):
                continue
            if ev.controllable and not sup.enabled(ev.name, x):
                continue
            y = list(x)
            for i in parts:
                q = tables[i][x[i], comps[i].event_index[ev.name]]
                assert q >= 0, f"{ev.name} occurs at {x} but specification {comps[i].name} cannot follow it"
                y[i] = int(q)
            y_t = tuple(y)
            edges.append((x, y_t))
            if y_t not in seen:
                seen.add(y_t)
                queue.append(y_t)
    marked = {x for x in seen if all(x[i] in comps[i].marked for i in range(len(comps)))}
    back: dict[tuple[int, ...], list[tuple[int, ...]]] = {}
    for x, y in edges:
        back.setdefault(y, []).append(x)
    good, stack = set(marked), list(marked)
    while stack:
        for x in back.get(stack.pop(), []):
            if x not in good:
                good.add(x)
                stack.append(x)
    return seen, len(edges), good == seen


def tuples(sup: SymbolicSupervisor) -> set[tuple[int, ...]]:
    return {tuple(r) for r in np.asarray(sup.state_tuples()).tolist()}
