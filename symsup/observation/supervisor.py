"""A supervisor under partial observation: K's recognizer and the feedback map Ψ over observations.

The supervisor sees only P(s). Its state after s is the observer state Y_{P(s)} of K's recognizer
(:func:`~symsup.observation.observer.observer`), the set of states K̄ may be in; it enables the controllable
σ that some state of Y allows, Ψ(Y) = {σ ∈ Σc : ∃y ∈ Y. δ_K(σ, y)!}. As an automaton S over Σ
(:meth:`ObservedSupervisor.to_automaton`): the observer's states and observable transitions, a self-loop of
every unobservable event it enables (every unobservable uncontrollable one), marked where Y holds a state of
K. For K controllable and observable, L(S ‖ G) = K̄ and Lm(S ‖ G) = K.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.observation.graph import LabeledGraph
from symsup.observation.observer import Observer, observer


class ObservedSupervisor:
    """The result of :func:`symsup.observation.supervise`: K (``recognizer``, tied to G' by ``base``), its
    observer, Ψ, and the automata of both."""

    def __init__(self, problem: Problem, plant: LabeledGraph, recognizer: LabeledGraph, observation: str,
                 stats: dict) -> None:
        self.problem = problem
        self.plant = plant
        self.recognizer = recognizer
        self.observation = observation
        self.stats = stats

    # -- sizes and events ------------------------------------------------------------------------------------
    @property
    def empty(self) -> bool:
        return self.recognizer.num_states == 0

    @property
    def observable_events(self) -> tuple[str, ...]:
        return tuple(e.name for e, o in zip(self.problem.events, self.plant.observable) if o)

    @property
    def unobservable_events(self) -> tuple[str, ...]:
        return tuple(e.name for e, o in zip(self.problem.events, self.plant.observable) if not o)

    @cached_property
    def observer(self) -> Observer:
        """The observer of K's recognizer: the supervisor's states (class 0 is the initial one)."""
        if self.empty:
            return Observer([], np.zeros((0, len(self.problem.events)), dtype=np.int64))
        return observer(self.recognizer)

    @cached_property
    def enabled(self) -> np.ndarray:
        """``enabled[c, e]``: some state of class c allows σ_e."""
        k, obs = self.recognizer, self.observer
        table = k.successor_table() >= 0
        return np.array([table[m].any(axis=0) for m in obs.members], dtype=bool).reshape(-1, table.shape[1])

    def psi(self) -> list[frozenset[str]]:
        """Ψ per supervisor state: the controllable events it enables."""
        names = self.plant.event_names
        return [frozenset(names[e] for e in np.flatnonzero(row & self.plant.controllable)) for row in self.enabled]

    # -- automata ---------------------------------------------------------------------------------------------
    def closed_loop(self) -> Automaton:
        """K's recognizer over Σ: L = K̄, Lm = K (empty: one state, nothing marked)."""
        k = self.recognizer
        if self.empty:
            return Automaton("K", self.problem.events, ("empty",), 0, frozenset(), (), True)
        states = tuple(f"k{i}" for i in range(k.num_states))
        triples = tuple(zip(k.src.tolist(), k.event.tolist(), k.dst.tolist()))
        return Automaton("K", self.problem.events, states, k.initial, frozenset(np.flatnonzero(k.marked).tolist()),
                         triples)

    def to_automaton(self, name: str = "S") -> Automaton:
        """The supervisor S over Σ: its state is the observer's, Σuo self-looped where enabled (Σu ∩ Σuo always)."""
        events = self.problem.events
        if self.empty:
            return Automaton(name, events, ("empty",), 0, frozenset(), (), True)
        obs, enabled, k = self.observer, self.enabled, self.recognizer
        hidden = ~self.plant.observable
        triples = []
        for c in range(obs.num_classes):
            for e in range(len(events)):
                if hidden[e]:
                    if enabled[c, e] or not self.plant.controllable[e]:
                        triples.append((c, e, c))
                elif obs.next[c, e] >= 0:
                    triples.append((c, e, int(obs.next[c, e])))
        marked = frozenset(c for c, m in enumerate(obs.members) if k.marked[m].any())
        return Automaton(name, events, tuple(f"y{c}" for c in range(obs.num_classes)), 0, marked, tuple(triples))

    def summary(self) -> dict:
        """The JSON summary: sizes, Σo, and the kind of observation."""
        return {"observation": self.observation, "empty": self.empty,
                "observable_events": list(self.observable_events),
                "unobservable_events": list(self.unobservable_events),
                "controlled_states": self.recognizer.num_states,
                "controlled_transitions": self.recognizer.num_edges,
                "supervisor_states": 0 if self.empty else self.observer.num_classes,
                "plant_states": self.plant.num_states, **self.stats}
