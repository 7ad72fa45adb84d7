"""Sensor selection: which events must a supervisor observe to keep the full-observation closed loop?

With K* = supC(E, G) under full observation, a supervisor that sees only Σo achieves exactly K* iff K* is
controllable (it is) and observable w.r.t. (G, P_Σo) (Lin & Wonham). Observability only gets easier as Σo
grows, so the sets D ⊆ ``candidates`` that may go unobserved form a down-closed family; its maximal members
are the minimal sensor sets (``candidates − D``). They are found by a depth-first search that extends D one
candidate at a time and prunes at the first infeasible D, after a greedy pass that drops the costliest
candidates first (one minimal set in |candidates| tests, reported even when ``max_tests`` stops the search
before it is exhaustive). Each test is a twin-plant search
(:func:`~symsup.observation.checks.twin_search`) on one G' of K* built once; only Σo changes between tests.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from symsup.errors import InputError
from symsup.model.problem import Problem
from symsup.observation.checks import observable_mask, observed_product, twin_search


@dataclass(frozen=True)
class SensorChoice:
    """A minimal set of sensors (``observed`` candidates), the candidates it leaves unobserved, its cost."""

    observed: tuple[str, ...]
    unobserved: tuple[str, ...]
    cost: float

    def as_json(self) -> dict:
        return {"sensors": list(self.observed), "dropped": list(self.unobserved), "cost": self.cost}


@dataclass(frozen=True)
class SensorReport:
    """The minimal sensor sets (cheapest first), how many sets were tested, and whether the search was
    exhaustive (it stops after ``max_tests``)."""

    candidates: tuple[str, ...]
    choices: tuple[SensorChoice, ...]
    tests: int
    exhaustive: bool
    supervisor_states: int

    @property
    def cheapest(self) -> SensorChoice | None:
        return self.choices[0] if self.choices else None

    def as_json(self) -> dict:
        return {"candidates": list(self.candidates), "supervisor_states": self.supervisor_states,
                "minimal_sensor_sets": [c.as_json() for c in self.choices],
                "cheapest": None if self.cheapest is None else self.cheapest.as_json(),
                "tests": self.tests, "exhaustive": self.exhaustive}


def select_sensors(problem: Problem, candidates: Iterable[str] | None = None,
                   costs: Mapping[str, float] | None = None, max_tests: int = 4096) -> SensorReport:
    """The minimal sensor sets for ``problem`` among ``candidates`` (default: the uncontrollable events; the
    other events are observed always). ``costs``: per candidate, default 1."""
    from symsup.explicit import synthesize  # noqa: PLC0415 — the explicit engine only when selecting
    names = [e.name for e in problem.events if not e.controllable] if candidates is None else list(candidates)
    unknown = sorted(set(names) - set(problem.event_index))
    if unknown:
        raise InputError(f"sensor candidates that no plant has: {', '.join(unknown)}")
    cost = {n: float((costs or {}).get(n, 1.0)) for n in names}
    star = synthesize(problem)
    closed = Problem(problem.plants, [star.to_automaton()]) if not star.empty else None
    g = observed_product(closed, ()) if closed is not None else None  # G' once; each test sets Σo only
    tests = 0
    feasible: dict[frozenset[str], bool] = {}

    def ok(dropped: frozenset[str]) -> bool:
        nonlocal tests
        if dropped not in feasible:
            tests += 1
            if g is None:
                feasible[dropped] = True
            else:
                g.observable = observable_mask(problem, dropped)
                feasible[dropped] = twin_search(g, g.inside, "observable") is None
        return feasible[dropped]

    greedy: frozenset[str] = frozenset()  # the costliest sensors dropped first: one maximal D in |candidates| tests
    for n in sorted(names, key=lambda n: -cost[n]):
        if ok(greedy | {n}):
            greedy |= {n}
    maximal: list[frozenset[str]] = [greedy]
    stack: list[tuple[frozenset[str], int]] = [(frozenset(), 0)]
    while stack and tests < max_tests:
        dropped, start = stack.pop()
        grown = False
        for i in range(len(names)):
            if names[i] in dropped:
                continue
            more = dropped | {names[i]}
            if ok(more):
                grown = True
                if i >= start:
                    stack.append((more, i + 1))
        if not grown:
            maximal.append(dropped)
    exhaustive = not stack
    unique = {d for d in maximal if not any(d < other for other in maximal)}
    choices = sorted((SensorChoice(tuple(n for n in names if n not in d), tuple(n for n in names if n in d),
                                   sum(cost[n] for n in names if n not in d)) for d in unique),
                     key=lambda c: (c.cost, c.observed))
    return SensorReport(tuple(names), tuple(choices), tests, exhaustive,
                        0 if star.empty else star.controlled_states)
