"""G ‖ E of a :class:`Problem` stepped one product state at a time.

A product state is a tuple q = (q_1, …, q_n) of component state indices (``problem.components`` order).
δ(σ, q) is defined iff every component with σ in its alphabet defines it (others stay); the plant enables σ at
q iff every plant component does.  A state *violates* the specification when the plant enables some σ ∈ Σu there
that a specification disables (the bad states of controllability).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

from symsup.errors import InputError
from symsup.explain.result import StateNames, Trace
from symsup.explicit.product import global_table, product_graph
from symsup.model.automaton import Event
from symsup.model.problem import Problem

State = tuple[int, ...]


class System(Protocol):
    """What the explanations step through: :class:`ProductSystem` (G ‖ E of a problem) or
    :class:`symsup.explain.cif.CifSystem` (the reachable states of a CIF model)."""

    @property
    def events(self) -> Sequence[Event]: ...
    @property
    def event_index(self) -> Mapping[str, int]: ...
    @property
    def uncontrollable(self) -> Sequence[int]: ...
    @property
    def initial(self) -> State | None: ...  # None: a CIF model without initial states

    def product_graph(self) -> tuple[dict[State, int], Any]: ...
    def event(self, name: str) -> int: ...
    def plant_blockers(self, q: State, e: int) -> list[str]: ...
    def spec_blockers(self, q: State, e: int) -> list[str]: ...
    def step(self, q: State, e: int) -> State | None: ...
    def steps(self, q: State, e: int) -> list[State]: ...
    def successors(self, q: State) -> list[tuple[int, State]]: ...
    def marked(self, q: State) -> bool: ...
    def violations(self, q: State) -> Sequence[tuple[str | None, list[str]]]: ...
    def names(self, q: State) -> StateNames: ...
    def label(self, q: State) -> str: ...
    def trace(self, start: State, steps: Sequence[tuple[int, State]]) -> Trace: ...
    def parse_state(self, text: str) -> State: ...


class ProductSystem:
    """δ of G ‖ E over the global alphabet Σ (``problem.events``), with names for the answers."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.components = problem.components
        self.num_plants = len(problem.plants)
        self.events = problem.events
        self.tables = [global_table(c, problem.events) for c in self.components]
        self.marks = [c.marked_mask() for c in self.components]
        self.initial: State = tuple(c.initial for c in self.components)
        self.uncontrollable = [e for e, ev in enumerate(self.events) if not ev.controllable]
        self.event_index = problem.event_index

    def product_graph(self):
        """(index of each reachable product state, the reachable :class:`ProductGraph` of G ‖ E)."""
        states, g = product_graph(self.problem)
        return {tuple(r): i for i, r in enumerate(states.tolist())}, g

    def event(self, name: str) -> int:
        try:
            return self.problem.event_index[name]
        except KeyError:
            raise InputError(f"unknown event {name!r} (not in any plant's alphabet)") from None

    def plant_blockers(self, q: State, e: int) -> list[str]:
        """The plant components that do not enable σ_e at q (empty: the plant enables σ_e)."""
        return [self.components[c].name for c in range(self.num_plants) if self.tables[c][q[c], e] < 0]

    def spec_blockers(self, q: State, e: int) -> list[str]:
        """The specification components that disable σ_e at q."""
        return [self.components[c].name for c in range(self.num_plants, len(self.components))
                if self.tables[c][q[c], e] < 0]

    def step(self, q: State, e: int) -> State | None:
        """δ(σ_e, q) in G ‖ E, or None where some component disables σ_e."""
        out = []
        for t, s in zip(self.tables, q):
            d = int(t[s, e])
            if d < 0:
                return None
            out.append(d)
        return tuple(out)

    def steps(self, q: State, e: int) -> list[State]:
        """Every δ(σ_e, q) (at most one here; CIF models may have several)."""
        d = self.step(q, e)
        return [] if d is None else [d]

    def successors(self, q: State) -> list[tuple[int, State]]:
        """(e, δ(σ_e, q)) for every σ_e defined at q, in Σ order."""
        out = []
        for e in range(len(self.events)):
            d = self.step(q, e)
            if d is not None:
                out.append((e, d))
        return out

    def marked(self, q: State) -> bool:
        return all(bool(m[s]) for m, s in zip(self.marks, q))

    def violations(self, q: State) -> list[tuple[str, list[str]]]:
        """(σ, specifications disabling σ) for every σ ∈ Σu the plant enables at q but a specification forbids."""
        out = []
        for e in self.uncontrollable:
            if not self.plant_blockers(q, e):
                specs = self.spec_blockers(q, e)
                if specs:
                    out.append((self.events[e].name, specs))
        return out

    # -- names ------------------------------------------------------------------------------------------------
    def names(self, q: State) -> StateNames:
        return tuple((c.name, c.states[s]) for c, s in zip(self.components, q))

    def label(self, q: State) -> str:
        """``q1.q2...``: the component state names joined by dots (the explicit supervisor's state names)."""
        return ".".join(c.states[s] for c, s in zip(self.components, q))

    def trace(self, start: State, steps: Sequence[tuple[int, State]]) -> Trace:
        return Trace(tuple(self.events[e].name for e, _ in steps),
                     tuple(self.names(q) for q in [start] + [d for _, d in steps]))

    def parse_state(self, text: str) -> State:
        """A product state from ``q1.q2...`` (one state name per component, in order; names may contain dots)
        or from ``C1=q1,C2=q2,...`` (every component named once)."""
        comps = self.components
        if "=" in text:
            given = dict(p.split("=", 1) for p in (s.strip() for s in text.split(",")) if p)
            missing = [c.name for c in comps if c.name not in given]
            extra = [k for k in given if k not in {c.name for c in comps}]
            if missing or extra:
                raise InputError(f"state {text!r}: " + (f"missing components {', '.join(missing)}" if missing
                                                         else f"unknown components {', '.join(extra)}"))
            return tuple(self._state_index(c.name, given[c.name]) for c in comps)
        parts = text.split(".")
        found = _split(parts, [set(c.states) for c in comps])
        if found is None:
            raise InputError(f"state {text!r} does not name one state of each of the {len(comps)} components "
                             f"({', '.join(c.name for c in comps)}), joined by dots")
        return tuple(comps[i].states.index(n) for i, n in enumerate(found))

    def _state_index(self, comp: str, state: str) -> int:
        a = next(c for c in self.components if c.name == comp)
        if state not in a.states:
            raise InputError(f"component {comp!r} has no state {state!r}")
        return a.states.index(state)


def _split(parts: list[str], names: list[set[str]]) -> list[str] | None:
    """Split dot-separated ``parts`` into one name of each set in ``names`` (first match wins)."""
    if not names:
        return [] if not parts else None
    for k in range(1, len(parts) - len(names) + 2):
        head = ".".join(parts[:k])
        if head in names[0]:
            rest = _split(parts[k:], names[1:])
            if rest is not None:
                return [head] + rest
    return None
