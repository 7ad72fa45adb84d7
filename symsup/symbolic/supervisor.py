"""The symbolic engine's result: S held as BDDs, for any model (problems and CIF alike).

X (the supervisor's states) is the BDD ``controlled`` over the current variables of the encoding;
ξ(σ, x) = T_σ(x, x') for x, x' ∈ X.  For σ ∈ Σc, ``guards[σ]`` is g_σ with Ψ(σ, x) = g_σ(x) for every x ∈ X
where the plant enables σ (elsewhere its value is unspecified: it was simplified against that care set);
Ψ(σ, x) = 1 for σ ∈ Σu.  The variable layout is ``encoding`` (:class:`symsup.symbolic.encoding.Encoding`).
"""
from __future__ import annotations

import time
from functools import cached_property
from typing import Any
from collections.abc import Sequence

import numpy as np

from symsup.errors import BudgetExceeded, SymsupError
from symsup.model.efa import Efa
from symsup.model.problem import Problem
from symsup.supervisor import MAX_EXPLICIT_STATES, Cube, PsiNodes, State, Supervisor
from symsup.symbolic.backend import Backend, Node
from symsup.symbolic.encoding import Encoding
from symsup.symbolic.export import export_nodes
from symsup.symbolic.guards import allowed, compute_guards, guard_of
from symsup.symbolic.relations import Relations
from symsup.symbolic.saturation import Saturation

MAX_CUBES = 200_000


class SymbolicSupervisor(Supervisor):
    """supC computed with BDDs; ``reachable`` is False when the fixpoint order skipped forward reachability
    (then X is every controllable, nonblocking state, not only the reachable ones)."""

    method = "symbolic"

    def __init__(self, model: Efa, problem: Problem | None, backend: Backend, encoding: Encoding,
                 relations: Relations, controlled: Node, guards: dict[str, Node] | None, stats: dict[str, Any],
                 reachable: bool) -> None:
        """``guards``: the g_σ, or None to derive them on first use (their seconds then join
        ``stats["phase_seconds"]["guards"]``)."""
        self.model, self.problem = model, problem
        self.backend, self.encoding, self.relations = backend, encoding, relations
        self.controlled = controlled
        self._guards = guards
        self._allowed: dict[str, Node] = {}
        self._single: dict[str, Node] = {}  # guards derived one at a time, before all of them were asked for
        self._steps: Saturation | None = None  # the one-walk X ∧ Pre_σ(X), built on first use
        self.stats = stats
        self.reachable = reachable

    # -- counts ----------------------------------------------------------------------------------------------
    @cached_property
    def controlled_states(self) -> int:
        return self.backend.count(self.controlled, list(self.encoding.current_vars))

    @cached_property
    def controlled_transitions(self) -> int:
        """|ξ| = Σ_σ |{(x, x') : x, x' ∈ X, T_σ(x, x')}| (per event: events of one cluster count apart)."""
        b, x = self.backend, self.controlled
        if x == b.false:
            return 0
        cur = list(self.encoding.current_vars)
        total = 0
        for r in self.relations.events.values():
            if r.rel == b.false:
                continue
            if r.deterministic:  # one successor per (x, σ): count the sources
                total += b.count(self.allowed(r.event), cur)
            else:
                total += b.count(x & r.rel & self.encoding.primed(x, r.written), cur + r.qnext)
        return total

    # -- queries -----------------------------------------------------------------------------------------------
    def _holds(self, u: Node, state: State) -> bool:
        return self.backend.evaluate(u, self.encoding.assignment(state))

    def contains(self, state: State) -> bool:
        return self._holds(self.controlled, state)

    def allowed(self, event: str) -> Node:
        """X ∧ Pre_{T_σ}(X), the states of X where σ leads into X (cached: the guards and ξ share it)."""
        u = self._allowed.get(event)
        if u is None:
            if self._steps is None:
                self._steps = Saturation(self.backend, [], forward=False, tick=lambda fires: None)
            u = self._allowed[event] = allowed(self.backend, self.relations, event, self.controlled, self._steps)
        return u

    @property
    def guards(self) -> dict[str, Node]:
        if self._guards is None:
            t = time.perf_counter()
            self._guards = compute_guards(self.backend, self.relations, self.controlled, self.allowed)
            self.stats.setdefault("phase_seconds", {})["guards"] = time.perf_counter() - t
        return self._guards

    def guard(self, event: str) -> Node:
        """g_σ of a controllable event (a BDD over current variables of ``encoding``); derived alone when the
        guards have not all been derived yet (one walk of X on a model with thousands of events)."""
        if self._guards is not None:
            try:
                return self._guards[event]
            except KeyError:
                pass
        else:
            r = self.relations.events.get(event)
            if r is not None and r.controllable:
                g = self._single.get(event)
                if g is None:
                    g = self._single[event] = guard_of(self.backend, self.relations, event, self.controlled,
                                                       self.allowed(event))
                return g
        raise SymsupError(f"{event!r} is not a controllable event of the model")

    def plant_enables(self, event: str, state: State) -> bool:
        self.event_index(event)
        return self._holds(self.relations.events[event].plant_enabled, state)

    def psi(self, event: str, state: State) -> bool:
        e = self.event_index(event)
        return not self.model.events[e][1] or self._holds(self.guard(event), state)

    def disabled_counts(self) -> dict[str, int]:
        b, x, cur = self.backend, self.controlled, list(self.encoding.current_vars)
        counts = {n: b.count(x & self.relations.events[n].plant_enabled & ~g, cur) for n, g in self.guards.items()}
        return {n: c for n, c in counts.items() if c}

    def psi_functions(self) -> list[Node]:
        """Ψ(σ_e, ·) for the events of the model in order: g_σ for σ ∈ Σc, the constant true for σ ∈ Σu."""
        guards = self.guards
        return [guards[n] if c else self.backend.true for n, c in self.model.events]

    @property
    def state_bits(self) -> list[tuple[str, ...]]:
        """For each model variable its current-state BDD variables, MSB first."""
        return [vb.current for vb in self.encoding.components]

    def psi_nodes(self, care: str = "controlled") -> PsiNodes:
        if care not in ("controlled", "all"):
            raise ValueError(f"unknown care set {care!r} (choose from controlled, all)")
        functions = self.psi_functions()
        if care == "all":
            functions = [f & self.controlled if c else f for f, (_, c) in zip(functions, self.model.events)]
        return export_nodes(self.backend.bdd, functions, self.state_bits)

    # -- explicit form -------------------------------------------------------------------------------------------
    def _pick(self, u: Node, variables: Sequence[str]) -> list[dict[str, bool]]:
        return list(self.backend.bdd.pick_iter(u, care_vars=set(variables)))

    def _check_size(self, max_states: int) -> None:
        """A resource limit (:class:`BudgetExceeded`, exit status 3), not bad input: S is fine, only too large to
        enumerate (its states, transitions, an automaton such as a ``.gen`` file) within ``max_states``."""
        n = self.controlled_states
        if n > max_states:
            raise BudgetExceeded(f"the supervisor has {n} states, more than the limit of {max_states} for listing "
                                 "it explicitly (states, transitions, a .gen automaton); keep it symbolic (for a "
                                 "CIF model, -o writes the controlled system as CIF), synthesize with "
                                 "the explicit engine (--method explicit), or, from Python, pass a larger max_states")

    @cached_property
    def _rows(self) -> np.ndarray:
        enc, init = self.encoding, self.relations.initial
        first = {enc.decode(a) for a in self._pick(self.controlled & init, enc.current_vars)}
        rows = sorted((enc.decode(a) for a in self._pick(self.controlled, enc.current_vars)),
                      key=lambda t: t not in first)
        return np.asarray(rows, dtype=np.int64).reshape(len(rows), len(self.model.variables))

    def state_tuples(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        self._check_size(max_states)
        return self._rows

    def marked_rows(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        enc = self.encoding
        marked = {enc.decode(a) for a in self._pick(self.controlled & self.relations.marked, enc.current_vars)}
        return np.array([tuple(r) in marked for r in self.state_tuples(max_states).tolist()], dtype=bool)

    def initial_count(self) -> int:
        return self.backend.count(self.controlled & self.relations.initial, list(self.encoding.current_vars))

    def transitions(self, max_states: int = MAX_EXPLICIT_STATES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rows = self.state_tuples(max_states)
        index = {tuple(r): k for k, r in enumerate(rows.tolist())}
        enc, b, x = self.encoding, self.backend, self.controlled
        src, ev, dst = [], [], []
        for r in self.relations.events.values():
            if r.rel == b.false:
                continue
            pairs = x & r.rel & enc.primed(x, r.written)
            for a in self._pick(pairs, enc.current_vars + tuple(r.qnext)):
                s = enc.decode(a)
                d = list(s)
                for i in r.written:
                    d[i] = enc.components[i].value_of(a, primed=True)
                src.append(index[s])
                ev.append(r.index)
                dst.append(index[tuple(d)])
        return (np.asarray(src, dtype=np.int64), np.asarray(ev, dtype=np.int64), np.asarray(dst, dtype=np.int64))

    # -- cubes (the CIF writer) ------------------------------------------------------------------------------------
    def guard_cubes(self, event: int) -> list[Cube]:
        return self._cubes(self.guard(self.model.events[event][0]))

    def initial_cubes(self) -> list[Cube]:
        b, init = self.backend, self.relations.initial
        g = b.restrict(init & self.controlled, init) if init != b.false else b.false
        return self._cubes(g)

    def initial_restricted(self) -> bool:
        return (self.relations.initial & ~self.controlled) != self.backend.false

    def _cubes(self, u: Node) -> list[Cube]:
        """The paths of ``u`` to ⊤ as cubes (variable → the values its fixed bits admit)."""
        b, enc = self.backend, self.encoding
        owner = {n: (vb.index, j) for vb in enc.components for j, n in enumerate(vb.current)}
        out: list[Cube] = []
        stack: list[tuple[Node, dict[str, bool]]] = [(u, {})]
        while stack:
            w, fixed = stack.pop()
            if w == b.false:
                continue
            if w == b.true:
                if len(out) >= MAX_CUBES:
                    raise SymsupError("supervisor guard too large to write as cubes")
                out.append(self._to_cube(fixed, owner))
                continue
            var, lo, hi = b.cofactors(w)
            stack.append((hi, {**fixed, var: True}))
            stack.append((lo, {**fixed, var: False}))
        return out

    def _to_cube(self, fixed: dict[str, bool], owner: dict[str, tuple[int, int]]) -> Cube:
        bits: dict[int, dict[int, bool]] = {}
        for name, val in fixed.items():
            i, j = owner[name]
            bits.setdefault(i, {})[j] = val
        cube: Cube = {}
        for i, bs in bits.items():
            vb = self.encoding.components[i]
            cube[i] = frozenset(x for x in range(vb.low, vb.low + vb.size)
                                if all(((x - vb.low) >> (vb.bits - 1 - j)) & 1 == int(bit) for j, bit in bs.items()))
        return cube
