"""The components of the discrete-event system a supervisor's model runs as, and the map between its states.

A model state x is one value per variable of the :class:`~symsup.model.efa.Efa`; a DES state is
q = (q_0, …, q_{C−1}), q_c ∈ 0..|Q_c|−1, each component c a deterministic automaton with transition function
``next[c, q, e]`` = δ_c(σ_e, q) (−1 where undefined), a plant (``plant[c]``) or a specification. Events are the
model's, in order. Two forms:

- **Location components**, for models of plain automata whose initial and marked predicates are conjunctions
  of per-automaton predicates (every ``.gen`` problem, CIF models without data): component c is automaton
  a_c — the plants and supervisors, then the requirements (the specifications), each in model order — and
  q_c is the value of its location variable. δ_c(σ, l) is the target of a_c's σ-edge from l, undefined where
  σ ∈ Σ_{a_c} has none, l itself where σ ∉ Σ_{a_c}; ``marked[c, l]``/q0_c from the conjuncts reading that
  variable. For a :class:`~symsup.model.problem.Problem`, component c is ``problem.components[c]``.
- **Reachable components**, for every other model (guards, updates, data, invariants): the model's reachable
  state spaces, enumerated by the explicit engine (:class:`symsup.explicit.statespace.StateSpace`).
  Component 0 (plant) is the reachable part of the plant G (``Efa.plant_part()``), its states identified by the
  values P(x) of the variables no requirement owns and numbered in their lexicographic order; component 1
  (specification) is the reachable part of the uncontrolled system G ‖ E, its states the model states x
  themselves, numbered in order of discovery (the initial states first).
  δ_0(σ, P(x)) is the plant's successor, defined exactly where the plant enables σ (as
  :meth:`Supervisor.plant_enables <symsup.supervisor.Supervisor.plant_enables>` says), and P(x) itself where it
  enables σ without a move of its own (an event only requirements have, or a move with a runtime error);
  δ_1(σ, x) = y where G ‖ E moves x →σ y (plants and requirements allow σ, no runtime error) and y satisfies
  the requirement invariants, undefined elsewhere. So the runtime counts a model mismatch exactly where the
  plant does not enable σ, and a specification violation exactly where it does and G ‖ E forbids the move. Xm is
  read from component 1: ``marked[0] ≡ 1``, ``marked[1, x]`` = x ∈ Xm of the model. The DES state of x is (P(x), x).

A model state maps to q and back with :meth:`Components.des_states` and :meth:`Components.model_states`. q0 is
x0, the model's initial state or, where the model has several, the supervisor's single controlled initial
state. Every event must be deterministic in every component (:class:`ValueError` naming the event otherwise),
and in the reachable form the plant must follow G ‖ E: P(y) = δ_0(σ, P(x)) for every move x →σ y.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass
from collections.abc import Callable

import numpy as np

from symsup.explicit.evaluate import holds_all, value_rows
from symsup.explicit.index import SortedIndex, StateCoder
from symsup.explicit.statespace import StateSpace
from symsup.model.efa import Efa, Expr, conjuncts, support
from symsup.supervisor import State, Supervisor

InitialState = Callable[[int], State]
"""x0 where the model has ``n`` > 1 initial states (raises where there is none to choose)."""


class StateMap(abc.ABC):
    """Model states x (``int[n, |variables|]``) ↔ DES states q (``int32[n, C]``)."""

    @abc.abstractmethod
    def des_states(self, rows: np.ndarray) -> np.ndarray:
        """q of each model state; −1 in every component of a state that is none of the DES's."""

    @abc.abstractmethod
    def model_states(self, q: np.ndarray) -> np.ndarray:
        """``int64[n, |variables|]``: x of each DES state."""


@dataclass(frozen=True)
class LocationMap(StateMap):
    """q_c = x_{variables[c]} ∈ 0..sizes[c]−1: every model variable is the location variable of one component."""

    variables: np.ndarray
    sizes: np.ndarray

    def des_states(self, rows: np.ndarray) -> np.ndarray:
        q = np.asarray(rows, dtype=np.int64)[:, self.variables]
        q[((q < 0) | (q >= self.sizes)).any(axis=1)] = -1
        return q.astype(np.int32)

    def model_states(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=np.int64)
        out = np.zeros((q.shape[0], self.variables.shape[0]), dtype=np.int64)
        out[:, self.variables] = q
        return out


@dataclass(frozen=True)
class RowIndex:
    """Distinct rows ``rows[i]`` ↦ i, the rows of variables with domains ``low + 0..size−1`` (codes: ``coder``)."""

    coder: StateCoder
    index: SortedIndex

    @classmethod
    def of(cls, rows: np.ndarray, low: np.ndarray, size: np.ndarray) -> RowIndex:
        coder = StateCoder(low, size)
        return cls(coder, SortedIndex.of(coder.encode(rows)))

    def __call__(self, rows: np.ndarray) -> np.ndarray:
        """``int64[len(rows)]``: the number of each row, −1 for rows not numbered."""
        rows = np.asarray(rows, dtype=np.int64)
        inside = ((rows >= self.coder.low) & (rows < self.coder.low + self.coder.size)).all(axis=1)
        out = np.full(rows.shape[0], -1, dtype=np.int64)
        out[inside] = self.index.lookup(self.coder.encode(rows[inside]))
        return out


@dataclass(frozen=True)
class ReachableMap(StateMap):
    """q = (P(x), x): ``plant`` numbers the plant states P(x) = x_{plant_vars}, ``system`` the states
    ``states`` of G ‖ E."""

    states: np.ndarray
    system: RowIndex
    plant: RowIndex
    plant_vars: np.ndarray

    def des_states(self, rows: np.ndarray) -> np.ndarray:
        rows = np.asarray(rows, dtype=np.int64)
        q = np.stack([self.plant(rows[:, self.plant_vars]), self.system(rows)], axis=1)
        q[(q < 0).any(axis=1)] = -1
        return q.astype(np.int32)

    def model_states(self, q: np.ndarray) -> np.ndarray:
        return self.states[np.asarray(q)[:, 1]].astype(np.int64)


@dataclass(frozen=True)
class Components:
    """The component automata (numpy arrays of :class:`~jaxsim.des.tables.DESTables`, ``next`` padded to
    max_c |Q_c|) with their names, sizes and state map; ``locations[c]`` names the states of a location
    component (empty for reachable components)."""

    events: tuple[str, ...]
    names: tuple[str, ...]
    locations: tuple[tuple[str, ...], ...]
    sizes: np.ndarray
    next: np.ndarray
    plant: np.ndarray
    marked: np.ndarray
    initial: np.ndarray
    controllable: np.ndarray
    state_map: StateMap

    def arrays(self) -> dict[str, np.ndarray]:
        """``next``, ``plant``, ``marked``, ``initial`` and ``controllable``."""
        return {"next": self.next, "plant": self.plant, "marked": self.marked, "initial": self.initial,
                "controllable": self.controllable}

    def des_states(self, rows: np.ndarray) -> np.ndarray:
        """``int32[n, C]``: the DES state of each model state (rows of variable values)."""
        return self.state_map.des_states(rows)

    def model_states(self, q: np.ndarray) -> np.ndarray:
        """``int64[n, |variables|]``: the model state of each DES state."""
        return self.state_map.model_states(q)


def des_components(model: Efa, supervisor: Supervisor | None = None) -> Components:
    """The components of ``model`` (module docstring); ``supervisor`` chooses x0 where the model has several
    initial states (its X0 must be one state)."""
    def initial(n: int) -> State:
        if supervisor is None or supervisor.initial_count() != 1:
            kept = "no supervisor chooses one" if supervisor is None else f"X0 has {supervisor.initial_count()}"
            raise ValueError(f"the DES runtime starts from one state: the model has {n} initial states and {kept}")
        return supervisor.state_tuples()[0]

    if location_form(model):
        return location_components(model, initial)
    return reachable_components(model, initial)


# -- location components -------------------------------------------------------------------------------------------
def location_form(model: Efa) -> bool:
    """Plain automata, every variable the location of one of them, and initial and marked predicates whose
    conjuncts each read at most one variable."""
    locations = sorted(a.loc_var for a in model.automata if a.loc_var is not None)
    return (model.plain and locations == list(range(len(model.variables)))
            and all(len(support(c)) <= 1 for c in conjuncts(model.initial + model.marked)))


def _per_value(model: Efa, predicate: list[Expr], var: int) -> np.ndarray:
    """``bool[size]``: the conjuncts of ``predicate`` that read at most variable ``var``, at each of its values."""
    v = model.variables[var]
    probe = value_rows(len(model.variables), var, np.arange(v.low, v.high + 1))
    return holds_all([c for c in conjuncts(predicate) if support(c) <= {var}], probe)


def location_components(model: Efa, initial: InitialState) -> Components:
    """Location components (module docstring) of a model in :func:`location_form`."""
    order = [a for a in model.automata if a.restricting] + [a for a in model.automata if not a.restricting]
    variables = np.array([a.loc_var for a in order], dtype=np.int64)
    sizes = np.array([model.variables[v].size for v in variables], dtype=np.int64)
    names = [n for n, _ in model.events]
    nxt = np.full((len(order), int(sizes.max(initial=1)), len(names)), -1, dtype=np.int32)
    marked = np.zeros(nxt.shape[:2], dtype=bool)
    starts = []
    for c, a in enumerate(order):
        n, table = int(sizes[c]), nxt[c]
        table[:n, [e for e in range(len(names)) if e not in a.alphabet]] = np.arange(n, dtype=np.int32)[:, None]
        for edge in a.edges:
            if table[edge.source, edge.event] not in (-1, edge.target):
                raise ValueError(f"event {names[edge.event]!r} is nondeterministic in {a.name!r} at location "
                                 f"{a.locations[edge.source]!r}: the DES runtime needs one successor")
            table[edge.source, edge.event] = edge.target
        marked[c, :n] = _per_value(model, model.marked, a.loc_var)
        starts.append(np.flatnonzero(_per_value(model, model.initial, a.loc_var)))
    if all(len(s) == 1 for s in starts):
        q0 = np.array([int(s[0]) for s in starts], dtype=np.int32)
    else:
        q0 = np.asarray(initial(int(np.prod([len(s) for s in starts]))), dtype=np.int32)[variables]
    return Components(events=tuple(names), names=tuple(a.name for a in order),
                      locations=tuple(tuple(str(n) for n in a.locations) for a in order), sizes=sizes, next=nxt,
                      plant=np.array([a.restricting for a in order]), marked=marked, initial=q0,
                      controllable=np.array([c for _, c in model.events], dtype=bool),
                      state_map=LocationMap(variables, sizes))


# -- reachable components ------------------------------------------------------------------------------------------
def successor_table(num_states: int, names: list[str], src: np.ndarray, event: np.ndarray, dst: np.ndarray,
                    what: str) -> np.ndarray:
    """``int32[num_states, |Σ|]``: dst[i] at (src[i], event[i]), −1 elsewhere; :class:`ValueError` where one
    (state, event) has two targets."""
    order = np.lexsort((dst, event, src))
    s, e, d = src[order], event[order], dst[order]
    split = (s[1:] == s[:-1]) & (e[1:] == e[:-1]) & (d[1:] != d[:-1])
    if split.any():
        k = int(np.flatnonzero(split)[0])
        raise ValueError(f"event {names[e[k]]!r} is nondeterministic in {what} (state {int(s[k])} has several "
                         "successors): the DES runtime needs one")
    out = np.full((num_states, len(names)), -1, dtype=np.int32)
    out[s, e] = d
    return out


def plant_component(model: Efa, system: StateSpace, plant_vars: np.ndarray) -> tuple[RowIndex, np.ndarray]:
    """The plant states P(x) (indexed) and δ_0: the plant part's moves; P(x) itself where the plant enables σ
    at P(x) without a move there (an event only requirements have, or a runtime error)."""
    names = [n for n, _ in model.events]
    plant = StateSpace(model.plant_part())
    rows, number = np.unique(plant.states[:, plant_vars], axis=0, return_inverse=True)
    number = number.reshape(-1)
    nxt = successor_table(len(rows), names, number[plant.src], plant.event, number[plant.dst], "the plant")
    enabled = np.zeros(nxt.shape, dtype=bool)
    enabled[number] = system.stepper.plant_enabled(plant.states)
    nxt = np.where((nxt < 0) & enabled, np.arange(len(rows), dtype=np.int32)[:, None], nxt)
    return RowIndex.of(rows, system.low[plant_vars], system.size[plant_vars]), nxt


def system_component(model: Efa, system: StateSpace) -> tuple[RowIndex, np.ndarray]:
    """The states of G ‖ E (indexed) and δ_1: its moves into states that satisfy the requirement invariants."""
    nxt = successor_table(system.num_states, [n for n, _ in model.events], system.src, system.event, system.dst,
                          "G||E")
    keeps = system.evaluator.holds_all(model.requirement_invariants, system.states)
    return (RowIndex.of(system.states, system.low, system.size),
            np.where((nxt >= 0) & keeps[np.maximum(nxt, 0)], nxt, -1).astype(np.int32))


def reachable_components(model: Efa, initial: InitialState) -> Components:
    """Reachable components (module docstring) of any model."""
    system = StateSpace(model)
    owned = set(model.requirement_variables())
    plant_vars = np.array([v for v in range(len(model.variables)) if v not in owned], dtype=np.int64)
    plant_index, plant_next = plant_component(model, system, plant_vars)
    system_index, spec_next = system_component(model, system)
    of_plant = plant_index(system.states[:, plant_vars])
    if (of_plant < 0).any() or (plant_next[of_plant[system.src], system.event] != of_plant[system.dst]).any():
        raise ValueError("the plant's reachable moves do not follow those of G||E (do plant automata read "
                         "requirement variables?)")
    n0 = len(system.initial_index)
    x0 = system_index(np.asarray([system.states[0] if n0 == 1 else initial(n0)]))[0]
    if x0 < 0:
        raise ValueError("the supervisor's initial state is not an initial state of the model")
    sizes = np.array([len(plant_next), system.num_states], dtype=np.int64)
    nxt = np.full((2, int(sizes.max()), len(model.events)), -1, dtype=np.int32)
    nxt[0, :sizes[0]], nxt[1, :sizes[1]] = plant_next, spec_next
    marked = np.zeros(nxt.shape[:2], dtype=bool)
    marked[0, :sizes[0]], marked[1, :sizes[1]] = True, system.marked
    return Components(events=tuple(n for n, _ in model.events), names=("G", "G||E"), locations=((), ()),
                      sizes=sizes, next=nxt, plant=np.array([True, False]), marked=marked,
                      initial=np.array([of_plant[x0], x0], dtype=np.int32),
                      controllable=np.array([c for _, c in model.events], dtype=bool),
                      state_map=ReachableMap(system.states.astype(np.int64), system_index, plant_index, plant_vars))
