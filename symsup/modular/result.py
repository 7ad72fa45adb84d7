"""The result of local modular synthesis behind the one :class:`~symsup.supervisor.Supervisor` interface.

For modules M_1 … M_k with local supervisors S_j = (X_j, Σ_j, ξ_j, x0_j, Xm_j) over Σ_j = Σ(G_{M_j}), the
conjunction acts on G ‖ E by Ψ(σ, x) = ∧_j Ψ_j(σ, x|_j), where x|_j is x's part on G_{M_j} and E_{M_j}, and
Ψ_j(σ, ·) = 1 for σ ∉ Σ_j ∩ Σc; Ψ_j(σ, y) = 1 iff y ∈ X_j and ξ_j(σ, y) is defined.  The controlled states X
are the reachable states of C = G ‖ S_1 ‖ … ‖ S_k, written as states of G ‖ E (x|_j determines S_j's state, so
this is one to one).  When the S_j are nonconflicting (every state of X reaches Xm), X is supC(E, G)'s
supervisor; when they conflict, X still is C's reachable part, and ``witness`` a shortest string to a state of
X from which Xm cannot be reached.

Per-state queries (``contains``, ``psi``, ``plant_enables``, ``disabled_events``) use the local supervisors and
the closed loop's BDD; whole-set views (``state_tuples``, ``transitions``, ``psi_nodes``, cubes) enumerate C
explicitly, once, on first use.
"""
from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from symsup.io.gen import write_gen
from symsup.modular.decompose import Module
from symsup.modular.local import LocalResult
from symsup.modular.nonconflict import ClosedLoop
from symsup.model.problem import Problem
from symsup.supervisor import MAX_EXPLICIT_STATES, Cube, PsiNodes, State, Supervisor


class ModularResult(Supervisor):
    """Local supervisors ``local[j]`` of ``modules[j]`` and their conjunction over ``problem`` (module
    docstring); ``closed_loop_check`` is None when some S_j is empty (then X = ∅)."""

    method = "modular"
    problem: Problem  # always given (Supervisor's is None for a model without a problem)

    def __init__(self, problem: Problem, engine: str, modules: list[Module], local: list[LocalResult],
                 check: ClosedLoop | None, stats: dict[str, Any]) -> None:
        self.problem, self.model, self.engine = problem, problem.efa, engine
        self.modules, self.local, self.closed_loop_check = modules, local, check
        self.stats = stats
        self._row_index = [{tuple(r): k for k, r in enumerate(res.rows.tolist())} for res in local]
        self._tables = [res.automaton.table() for res in local]
        self._plant_tables = [p.table() for p in problem.plants]
        self._witness = check.witness() if check is not None else None

    # -- the modular views ---------------------------------------------------------------------------------------
    @property
    def nonconflicting(self) -> bool:
        """The local supervisors are nonconflicting (vacuously when one is empty)."""
        return self.closed_loop_check is None or self.closed_loop_check.nonconflicting

    @property
    def witness(self) -> list[str] | None:
        """A shortest string of the closed loop to a state that cannot reach Xm; None when nonconflicting."""
        return None if self._witness is None else self._witness[0]

    @property
    def blocking_state(self) -> tuple[int, ...] | None:
        """The state of G ‖ E that ``witness`` reaches."""
        return None if self._witness is None else self._original(self._witness[1])

    def write_gen_files(self, directory: str | Path) -> list[Path]:
        """Write each S_j as ``S_<module>.gen`` (libFAUDES token format) into ``directory``; the paths."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        paths = []
        for res in self.local:
            path = out / f"{res.automaton.name}.gen"
            write_gen(res.automaton, path)
            paths.append(path)
        return paths

    def summary(self) -> dict[str, Any]:
        """``method``, ``engine``, ``modules`` (per module: ``name``, ``specs``, ``plants``,
        ``controlled_states``, ``seconds``), ``nonconflicting``, ``witness`` (when conflicting),
        ``controlled_states``, ``controlled_transitions``, ``empty``, ``module_seconds`` (sum over the modules),
        ``nonconflict_seconds``, ``seconds`` (wall time of the whole run)."""
        p = self.problem
        out: dict[str, Any] = {
            "method": self.method, "engine": self.engine,
            "modules": [{"name": m.name, "specs": [p.specs[k].name for k in m.specs],
                         "plants": [p.plants[i].name for i in m.plants],
                         "controlled_states": r.controlled_states, "seconds": round(r.seconds, 6)}
                        for m, r in zip(self.modules, self.local)],
            "nonconflicting": self.nonconflicting}
        if self.witness is not None:
            out["witness"] = self.witness
        out.update(controlled_states=int(self.controlled_states),
                   controlled_transitions=int(self.controlled_transitions), empty=bool(self.empty), **self.stats)
        return out

    # -- sizes ---------------------------------------------------------------------------------------------------
    @property
    def controlled_states(self) -> int:
        return 0 if self.closed_loop_check is None else int(self.closed_loop_check.states)

    @property
    def controlled_transitions(self) -> int:
        return 0 if self.closed_loop_check is None else int(self.closed_loop_check.transitions)

    # -- per state -----------------------------------------------------------------------------------------------
    def _local_states(self, state: State) -> list[int] | None:
        """The state of each S_j at x (None when some x|_j ∉ X_j)."""
        n = len(self.problem.plants)
        out = []
        for m, index in zip(self.modules, self._row_index):
            key = tuple(int(state[i]) for i in m.plants) + tuple(int(state[n + k]) for k in m.specs)
            if key not in index:
                return None
            out.append(index[key])
        return out

    def _original(self, loop_state: tuple[int, ...]) -> tuple[int, ...]:
        """A state of C as the state of G ‖ E it stands for."""
        n = len(self.problem.plants)
        values = list(loop_state[:n]) + [0] * len(self.problem.specs)
        for j, m in enumerate(self.modules):
            row = self.local[j].rows[loop_state[n + j]]
            for pos, k in enumerate(m.specs):
                values[n + k] = int(row[len(m.plants) + pos])
        return tuple(values)

    def contains(self, state: State) -> bool:
        local = self._local_states(state)
        if local is None or self.closed_loop_check is None:
            return False
        n = len(self.problem.plants)
        return self.closed_loop_check.contains([int(q) for q in state[:n]] + local)

    def plant_enables(self, event: str, state: State) -> bool:
        self.event_index(event)
        for p, table, q in zip(self.problem.plants, self._plant_tables, state):
            e = p.event_index.get(event)
            if e is not None and table[int(q), e] < 0:
                return False
        return True

    def psi(self, event: str, state: State) -> bool:
        e = self.event_index(event)
        if not self.model.events[e][1]:
            return True
        local: Sequence[int | None] | None = self._local_states(state)
        for res, table, q in zip(self.local, self._tables, local or [None] * len(self.local)):
            k = res.automaton.event_index.get(event)
            if k is not None and (q is None or table[q, k] < 0):
                return False
        return True

    # -- whole sets: the closed loop enumerated -------------------------------------------------------------------
    @cached_property
    def _explicit(self) -> Supervisor:
        from symsup.explicit.evaluate import Evaluator
        from symsup.explicit.index import StateCoder
        from symsup.explicit.statespace import StateSpace
        from symsup.explicit.step import Stepper
        from symsup.explicit.supervisor import ExplicitSupervisor
        efa = self.model
        coder = StateCoder(np.array([v.low for v in efa.variables]), np.array([v.size for v in efa.variables]))
        stepper = Stepper(efa, Evaluator(efa.variables), coder)
        nv = len(efa.variables)
        if self.closed_loop_check is None:
            z = np.zeros(0, dtype=np.int64)
            return ExplicitSupervisor(efa, self.problem, np.zeros((0, nv), np.int64), z, z.astype(np.int32), z,
                                      np.zeros(0, bool), 0, 1, stepper, coder, {})
        space = StateSpace(self.closed_loop_check.problem.efa)
        rows = np.array([self._original(tuple(r)) for r in space.states.tolist()], dtype=np.int64).reshape(-1, nv)
        return ExplicitSupervisor(efa, self.problem, rows, space.src.astype(np.int64), space.event.astype(np.int32),
                                  space.dst.astype(np.int64), space.marked, 1, 1, stepper, coder, {})

    def _enumerated(self, max_states: int) -> Supervisor:
        if self.controlled_states > max_states:
            from symsup.errors import BudgetExceeded
            raise BudgetExceeded(f"the closed loop has {self.controlled_states} states, more than the "
                                 f"{max_states} that may be listed")
        return self._explicit

    @property
    def guards(self) -> dict[str, Any]:
        """σ ∈ Σc ↦ ``bool[|X|]`` over the rows of ``state_tuples()``: σ may occur there."""
        return self._enumerated(MAX_EXPLICIT_STATES).guards

    def disabled_counts(self) -> dict[str, int]:
        return self._enumerated(MAX_EXPLICIT_STATES).disabled_counts()

    def state_tuples(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        return self._enumerated(max_states).state_tuples(max_states)

    def transitions(self, max_states: int = MAX_EXPLICIT_STATES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._enumerated(max_states).transitions(max_states)

    def marked_rows(self, max_states: int = MAX_EXPLICIT_STATES) -> np.ndarray:
        return self._enumerated(max_states).marked_rows(max_states)

    def initial_count(self) -> int:
        return 0 if self.empty else 1

    def guard_cubes(self, event: int) -> list[Cube]:
        return self._enumerated(MAX_EXPLICIT_STATES).guard_cubes(event)

    def initial_cubes(self) -> list[Cube]:
        return self._enumerated(MAX_EXPLICIT_STATES).initial_cubes()

    def initial_restricted(self) -> bool:
        return self.empty

    def psi_nodes(self, care: str = "controlled") -> PsiNodes:
        return self._enumerated(MAX_EXPLICIT_STATES).psi_nodes(care)
