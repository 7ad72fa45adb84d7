"""Finite automata G = (Q, Σ, δ, q0, Qm) with controllable and uncontrollable events.

An :class:`Automaton` is immutable and integer-indexed: states are ``0..|Q|-1`` (``states`` holds their
names), events are ``0..|Σ|-1`` (``events`` holds their names and controllability), and δ is a partial,
deterministic function given as a list of ``(source, event, target)`` index triples.  ``table()`` gives δ as a
dense array ``next[q, e]`` with ``-1`` where δ(e, q) is undefined, the form the engines work with.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from collections.abc import Iterable, Mapping

import numpy as np

from symsup.errors import InputError


@dataclass(frozen=True)
class Event:
    """An event label σ ∈ Σ; ``controllable`` says σ ∈ Σc (else σ ∈ Σu)."""

    name: str
    controllable: bool


@dataclass(frozen=True, eq=False)
class Automaton:
    """G = (Q, Σ, δ, q0, Qm), deterministic, indices into ``states`` and ``events``."""

    name: str
    events: tuple[Event, ...]
    states: tuple[str, ...]
    initial: int
    marked: frozenset[int]
    transitions: tuple[tuple[int, int, int], ...]
    _checked: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not self._checked:
            _validate(self)

    # -- construction ------------------------------------------------------------------------------------
    @classmethod
    def build(cls, name: str, events: Mapping[str, bool] | Iterable[Event],
              transitions: Iterable[tuple[str, str, str]], initial: str,
              marked: Iterable[str] = (), states: Iterable[str] | None = None) -> Automaton:
        """Build from names: ``events`` maps name → controllable; states default to those mentioned.

        Raises :class:`InputError` on undeclared events, nondeterminism or a missing initial state.
        """
        evs = tuple(Event(n, bool(c)) for n, c in events.items()) if isinstance(events, Mapping) \
            else tuple(events)
        ev_index = {e.name: i for i, e in enumerate(evs)}
        trans = list(transitions)
        state_names: list[str] = list(states) if states is not None else []
        st_index = {s: i for i, s in enumerate(state_names)}
        declared = states is not None

        def sid(s: str) -> int:
            if s not in st_index:
                if declared:
                    raise InputError(f"automaton {name!r}: transition on undeclared state {s!r}")
                st_index[s] = len(state_names)
                state_names.append(s)
            return st_index[s]

        if not declared:
            sid(initial)
        elif initial not in st_index:
            raise InputError(f"automaton {name!r}: initial state {initial!r} is not a state")
        triples = []
        for src, ev, dst in trans:
            if ev not in ev_index:
                raise InputError(f"automaton {name!r}: transition on undeclared event {ev!r}")
            triples.append((sid(src), ev_index[ev], sid(dst)))
        mk = []
        for m in marked:
            if m not in st_index:
                if declared:
                    raise InputError(f"automaton {name!r}: marked state {m!r} is not a state")
                sid(m)
            mk.append(st_index[m])
        unique = tuple(dict.fromkeys(triples))  # a transition listed twice is one transition
        return cls(name, evs, tuple(state_names), st_index[initial], frozenset(mk), unique)

    # -- views ---------------------------------------------------------------------------------------------
    @cached_property
    def event_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.events)

    @cached_property
    def event_index(self) -> dict[str, int]:
        return {e.name: i for i, e in enumerate(self.events)}

    @cached_property
    def controllable(self) -> frozenset[str]:
        """Σc."""
        return frozenset(e.name for e in self.events if e.controllable)

    @cached_property
    def uncontrollable(self) -> frozenset[str]:
        """Σu."""
        return frozenset(e.name for e in self.events if not e.controllable)

    @property
    def num_states(self) -> int:
        return len(self.states)

    @property
    def num_transitions(self) -> int:
        return len(self.transitions)

    def table(self) -> np.ndarray:
        """δ as ``int32[|Q|, |Σ|]``: ``next[q, e]``, −1 where undefined."""
        t = np.full((len(self.states), len(self.events)), -1, dtype=np.int32)
        if self.transitions:
            arr = np.asarray(self.transitions, dtype=np.int64)
            t[arr[:, 0], arr[:, 1]] = arr[:, 2]
        return t

    def marked_mask(self) -> np.ndarray:
        m = np.zeros(len(self.states), dtype=bool)
        m[list(self.marked)] = True
        return m

    def delta(self, event: str, state: str) -> str | None:
        """δ(σ, q) by names, ``None`` where undefined."""
        e, q = self.event_index[event], self.states.index(state)
        for s, ev, d in self.transitions:
            if s == q and ev == e:
                return self.states[d]
        return None

    def renamed(self, name: str) -> Automaton:
        return Automaton(name, self.events, self.states, self.initial, self.marked, self.transitions, True)

    def __repr__(self) -> str:
        return (f"Automaton({self.name!r}, |Q|={len(self.states)}, |Σ|={len(self.events)}, "
                f"|δ|={len(self.transitions)}, |Qm|={len(self.marked)})")


def _validate(a: Automaton) -> None:
    n, m = len(a.states), len(a.events)
    if n == 0:
        raise InputError(f"automaton {a.name!r}: no initial state (it has no states)")
    if not 0 <= a.initial < n:
        raise InputError(f"automaton {a.name!r}: no initial state")
    names = [e.name for e in a.events]
    if len(set(names)) != m:
        dup = next(x for x in names if names.count(x) > 1)
        raise InputError(f"automaton {a.name!r}: event {dup!r} declared twice")
    if len(set(a.states)) != n:
        dup = next(x for x in a.states if a.states.count(x) > 1)
        raise InputError(f"automaton {a.name!r}: state {dup!r} declared twice")
    if any(not 0 <= q < n for q in a.marked):
        raise InputError(f"automaton {a.name!r}: marked state index out of range")
    seen: dict[tuple[int, int], int] = {}
    for s, e, d in a.transitions:
        if not (0 <= s < n and 0 <= d < n):
            raise InputError(f"automaton {a.name!r}: transition on an undeclared state")
        if not 0 <= e < m:
            raise InputError(f"automaton {a.name!r}: transition on an undeclared event")
        prev = seen.setdefault((s, e), d)
        if prev != d:
            raise InputError(f"automaton {a.name!r} is nondeterministic: state {a.states[s]!r} has two "
                             f"{a.events[e].name!r} transitions (to {a.states[prev]!r} and {a.states[d]!r})")
    object.__setattr__(a, "_checked", True)
