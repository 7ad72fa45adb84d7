"""The symbolic engine's result: S held as BDDs.

X (the supervisor's states) is the BDD ``controlled`` = R over the current variables of the encoding;
ξ(σ, x) = δ_{G‖E}(σ, x) for x ∈ X whenever that successor is in X.  For σ ∈ Σc, ``guards[σ]`` is g_σ with
Ψ(σ, x) = g_σ(x) for every x ∈ X where the plant enables σ (elsewhere the guard's value is unspecified: it
was simplified against that care set); Ψ(σ, x) = 1 for σ ∈ Σu.  The variable layout is ``encoding``
(:class:`symsup.symbolic.encoding.Encoding`); :meth:`SymbolicSupervisor.psi_functions` and
:attr:`SymbolicSupervisor.state_bits` are what ``jaxsim.des.node_table_from_bdds(sup.backend.bdd, ...)`` takes.
"""
from __future__ import annotations

from functools import cached_property
from typing import Any, Sequence

import numpy as np

from symsup.errors import SymsupError
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor
from symsup.symbolic.backend import Backend, Node
from symsup.symbolic.encoding import Encoding
from symsup.symbolic.relations import Relations

MAX_EXPLICIT_STATES = 200_000


class SymbolicSupervisor(Supervisor):
    """supC computed with BDDs; ``reachable`` is False when the fixpoint order skipped forward reachability
    (then X is every controllable, nonblocking state, not only the reachable ones)."""

    method = "symbolic"

    def __init__(self, problem: Problem, backend: Backend, encoding: Encoding, relations: Relations,
                 controlled: Node, guards: dict[str, Node], stats: dict[str, Any], reachable: bool) -> None:
        self.problem = problem
        self.backend = backend
        self.encoding = encoding
        self.relations = relations
        self.controlled = controlled
        self.guards = guards
        self.stats = stats
        self.reachable = reachable
        self._tables = [a.table() for a in problem.components]
        self._bits = [cv.bits for cv in encoding.components]

    # -- counts ----------------------------------------------------------------------------------------------
    @cached_property
    def controlled_states(self) -> int:
        return self.backend.count(self.controlled, list(self.encoding.current_vars))

    @cached_property
    def controlled_transitions(self) -> int:
        """|ξ| = Σ_σ |X ∧ Pre_{T_σ}(X)| (δ is deterministic, so each (x, σ) is one transition)."""
        b, x = self.backend, self.controlled
        if x == b.false:
            return 0
        cur = list(self.encoding.current_vars)
        return sum(b.count(x & b.preimage(r.rel, x, r.qnext, r.to_next), cur)
                   for r in self.relations.events.values() if r.rel != b.false)

    # -- queries -----------------------------------------------------------------------------------------------
    def contains(self, state: Sequence[int]) -> bool:
        """x ∈ X for a product state tuple (one state index per component of ``problem.components``)."""
        return self.backend.evaluate(self.controlled, self.encoding.assignment(state))

    def guard(self, event: str) -> Node:
        """g_σ of a controllable event (a BDD over current variables of ``encoding``)."""
        try:
            return self.guards[event]
        except KeyError:
            raise SymsupError(f"{event!r} is not a controllable event of the problem") from None

    def psi_functions(self) -> list[Node]:
        """Ψ(σ_e, ·) for the events of ``problem.events`` in order: g_σ for σ ∈ Σc, the constant true for σ ∈ Σu."""
        return [self.guards[e.name] if e.controllable else self.backend.true for e in self.problem.events]

    @property
    def state_bits(self) -> list[tuple[str, ...]]:
        """For each component (``problem.components`` order) its current-state variables, MSB first."""
        return [cv.current for cv in self.encoding.components]

    def plant_enables(self, event: str, state: Sequence[int]) -> bool:
        """δ_G(σ, q)! for the plant part q of a product state tuple."""
        r = self.relations.events[event]
        e = [self.problem.components[i].event_index[event] for i in r.plant_comps]
        return all(self._tables[i][int(state[i]), k] >= 0 for i, k in zip(r.plant_comps, e))

    def enabled(self, event: str, state: Sequence[int]) -> bool:
        """Whether σ may occur at x ∈ X in S/G: the plant enables it and Ψ(σ, x) = 1."""
        if not self.plant_enables(event, state):
            return False
        if not self.problem.events[self.problem.event_index[event]].controllable:
            return True
        return self.backend.evaluate(self.guard(event), self.encoding.assignment(state))

    # -- explicit form -------------------------------------------------------------------------------------------
    def state_tuples(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        """X as an ``int`` array, one row per state (initial state first when it is in X)."""
        n = self.controlled_states
        if n > max_states:
            raise SymsupError(f"the supervisor has {n} states, more than the {max_states} that can be "
                              f"converted to an explicit automaton; raise max_states or keep it symbolic")
        b, enc = self.backend, self.encoding
        rows = [enc.decode(a) for a in b.bdd.pick_iter(self.controlled, care_vars=set(enc.current_vars))]
        x0 = tuple(a.initial for a in self.problem.components)
        rows.sort(key=lambda t: t != x0)
        return np.asarray(rows, dtype=np.int64).reshape(len(rows), len(self.problem.components))

    def to_automaton(self, name: str = "S", max_states: int = MAX_EXPLICIT_STATES) -> Automaton:
        """S as an explicit automaton, states named ``q1.q2...`` like the explicit engine's."""
        events = self.problem.events
        if self.empty:
            return Automaton(name, events, ("empty",), 0, frozenset(), (), True)
        tuples = self.state_tuples(max_states)
        comps = self.problem.components
        index = {tuple(r): k for k, r in enumerate(tuples.tolist())}
        trans: list[tuple[int, int, int]] = []
        for e, ev in enumerate(events):
            parts = self.relations.events[ev.name].comps
            dst = tuples.copy()
            ok = np.ones(len(tuples), dtype=bool)
            for i in parts:
                nxt = self._tables[i][tuples[:, i], comps[i].event_index[ev.name]]
                ok &= nxt >= 0
                dst[:, i] = nxt
            for x in np.flatnonzero(ok).tolist():
                y = index.get(tuple(dst[x].tolist()))
                if y is not None:
                    trans.append((x, e, y))
        marked = frozenset(k for k, r in enumerate(tuples.tolist())
                           if all(r[i] in comps[i].marked for i in range(len(comps))))
        names = tuple(".".join(c.states[q] for c, q in zip(comps, r)) for r in tuples.tolist())
        if len(set(names)) != len(names):
            names = tuple(f"x{k}" for k in range(len(names)))
        return Automaton(name, events, names, 0, marked, tuple(sorted(trans)), True)
