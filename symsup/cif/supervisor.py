"""Supervisors of CIF models from either engine, with what the CIF writer needs: for each controllable event
the controlled states where it may occur, and the controlled initial states, as cubes (variable → values)."""
from __future__ import annotations

from typing import Any

import numpy as np

from symsup.cif.efa import Efa
from symsup.errors import SymsupError
from symsup.model.automaton import Automaton, Event
from symsup.supervisor import Supervisor

Cube = dict[int, frozenset[int]]  # variable index -> allowed values (variables not mentioned: any)
MAX_CUBES = 200_000


class CifSupervisor(Supervisor):
    efa: Efa
    problem = None  # type: ignore[assignment]  # CIF models have no Problem of explicit components

    def guard_cubes(self, event: int) -> list[Cube]:
        """Controlled states where controllable ``event`` may occur (on the controlled states)."""
        raise NotImplementedError

    def initial_cubes(self) -> list[Cube]:
        """Controlled initial states."""
        raise NotImplementedError

    def initial_restricted(self) -> bool:
        """True when the supervisor admits fewer initial states than the uncontrolled system."""
        raise NotImplementedError


class ExplicitCifSupervisor(CifSupervisor):
    """supC by enumeration: ``states`` (values per variable) of the kept states, edges among them."""

    method = "explicit"

    def __init__(self, efa: Efa, states: np.ndarray, marked: np.ndarray, src: np.ndarray, event: np.ndarray,
                 dst: np.ndarray, initial: np.ndarray, uncontrolled_initial: int, stats: dict[str, Any]) -> None:
        self.efa, self.states, self.marked = efa, states, marked
        self.src, self.event, self.dst = src, event, dst
        self.initial = initial
        self.uncontrolled_initial = uncontrolled_initial
        self.stats = stats

    @property
    def controlled_states(self) -> int:
        return int(self.states.shape[0])

    @property
    def controlled_transitions(self) -> int:
        return int(len(self.src))

    def guard_cubes(self, event: int) -> list[Cube]:
        rows = np.unique(self.src[self.event == event])
        return [self._cube(r) for r in rows]

    def initial_cubes(self) -> list[Cube]:
        return [self._cube(r) for r in self.initial]

    def initial_restricted(self) -> bool:
        return len(self.initial) < self.uncontrolled_initial

    def _cube(self, row: int) -> Cube:
        return {v: frozenset([int(x)]) for v, x in enumerate(self.states[row])}

    def to_automaton(self, name: str = "S") -> Automaton:
        events = tuple(Event(n, c) for n, c in self.efa.events)
        names = tuple(",".join(f"{v.name}={x}" for v, x in zip(self.efa.variables, row)) or "s"
                      for row in self.states.tolist())
        if not names:
            return Automaton(name, events, ("empty",), 0, frozenset(), (), True)
        marked = frozenset(int(i) for i in np.flatnonzero(self.marked))
        trans = tuple(zip(self.src.tolist(), self.event.tolist(), self.dst.tolist()))
        if len(self.initial) != 1:
            raise SymsupError("this supervisor has several initial states; an Automaton has one")
        return Automaton(name, events, names, int(self.initial[0]), marked, trans)


class SymbolicCifSupervisor(CifSupervisor):
    """supC by BDDs: ``reach`` is the controlled behaviour over the encoding ``enc``."""

    method = "symbolic"

    def __init__(self, efa: Efa, enc: Any, reach: Any, stats: dict[str, Any]) -> None:
        self.efa, self.enc, self.reach, self.stats = efa, enc, reach, stats
        b = enc.s.b
        self._count = b.count(reach, enc.s.current_vars)

    @property
    def controlled_states(self) -> int:
        return self._count

    @property
    def controlled_transitions(self) -> int:
        s, b = self.enc.s, self.enc.s.b
        total = 0
        for ev in self.enc.events:  # per event, not per cluster: events with one support share a cluster
            if ev.rel == b.false:
                continue
            nexts = [n for i in ev.written for n in s.nxt[i]]
            total += b.count(self.reach & ev.rel & s.primed(self.reach, ev.written), s.current_vars + nexts)
        return total

    def _allowed(self, event: int) -> Any:
        s, b = self.enc.s, self.enc.s.b
        ev = self.enc.events[event]
        nexts = [n for i in ev.written for n in s.nxt[i]]
        return b.exist(nexts, ev.rel & s.primed(self.reach, ev.written)) & self.reach

    def guard_cubes(self, event: int) -> list[Cube]:
        b = self.enc.s.b
        allowed = self._allowed(event)
        g = b.restrict(allowed, self.reach) if self.reach != b.false else b.false
        return self._cubes(g)

    def initial_cubes(self) -> list[Cube]:
        b = self.enc.s.b
        init = self.enc.initial & self.reach
        g = b.restrict(init, self.enc.initial) if self.enc.initial != b.false else b.false
        return self._cubes(g)

    def initial_restricted(self) -> bool:
        return (self.enc.initial & ~self.reach) != self.enc.s.b.false

    def _cubes(self, u: Any) -> list[Cube]:
        s, b = self.enc.s, self.enc.s.b
        owner = {n: (i, j) for i in range(len(s.efa.variables)) for j, n in enumerate(s.cur[i])}
        out: list[Cube] = []
        stack: list[tuple[Any, dict[str, bool]]] = [(u, {})]
        while stack:
            w, fixed = stack.pop()
            if w == b.false:
                continue
            if w == b.true:
                if len(out) >= MAX_CUBES:
                    raise SymsupError("supervisor guard too large to write as CIF")
                out.append(self._to_cube(fixed, owner))
                continue
            var, lo, hi = b.cofactors(w)
            stack.append((hi, {**fixed, var: True}))
            stack.append((lo, {**fixed, var: False}))
        return out

    def _to_cube(self, fixed: dict[str, bool], owner: dict[str, tuple[int, int]]) -> Cube:
        s = self.enc.s
        bits: dict[int, dict[int, bool]] = {}
        for name, val in fixed.items():
            i, j = owner[name]
            bits.setdefault(i, {})[j] = val
        cube: Cube = {}
        for i, bs in bits.items():
            v = s.efa.variables[i]
            n = s.bits[i]
            cube[i] = frozenset(x for x in range(v.low, v.high + 1)
                                if all(((x - v.low) >> (n - 1 - j)) & 1 == int(bit) for j, bit in bs.items()))
        return cube

    def to_automaton(self, name: str = "S") -> Automaton:
        raise SymsupError("a symbolic CIF supervisor is not converted to an explicit automaton; "
                          "use --method explicit")
