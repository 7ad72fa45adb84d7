"""Data model: automata G = (Q, Σ, δ, q0, Qm) and control problems (plants, specifications)."""
from symsup.model.automaton import Automaton, Event
from symsup.model.problem import Problem

__all__ = ["Automaton", "Event", "Problem"]
