"""The model layer: automata G = (Q, Σ, δ, q0, Qm), control problems (plants, specifications), and the one
intermediate form both engines work on, extended finite automata (:class:`Efa`), into which problems
(:attr:`Problem.efa`) and CIF models (:func:`symsup.cif.load`) compile."""
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import Efa
from symsup.model.problem import Problem

__all__ = ["Automaton", "Event", "Efa", "Problem"]
