"""Modules of local modular synthesis: which specifications each module holds and its local plant.

The plant G = G_1 ‖ … ‖ G_n is first split into *subsystems*: the connected components of the graph whose nodes
are the plant automata and whose edges join two automata with a common event.  Subsystems have pairwise disjoint
alphabets, so G is their asynchronous product (a product system, de Queiroz & Cury 2000).  A module M holds a
set of specifications E_M (by default one each); its local plant G_M is the product of the subsystems whose
alphabet meets Σ(E_M).  Taking whole subsystems, not only the automata that share an event with E_M, is what the
theory needs: then P_M(L(G)) = L(G_M) (the rest of G never blocks an event of G_M), so the local supremal
controllable sublanguage, lifted to G, is the supremal one of E_M over the whole plant.
"""
from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Sequence

from symsup.errors import InputError
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


@dataclass(frozen=True)
class Module:
    """One local problem: specifications ``specs`` (indices into ``problem.specs``) over the local plant
    ``plants`` (indices into ``problem.plants``, in plant order)."""

    name: str
    specs: tuple[int, ...]
    plants: tuple[int, ...]

    def automata(self, problem: Problem) -> tuple[list[Automaton], list[Automaton]]:
        """(local plant automata, specification automata) of this module."""
        return [problem.plants[i] for i in self.plants], [problem.specs[k] for k in self.specs]

    def local_problem(self, problem: Problem) -> Problem:
        """The local problem (G_M, E_M)."""
        return Problem(*self.automata(problem))


def subsystems(plants: Sequence[Automaton]) -> list[int]:
    """The subsystem of each plant automaton (0, 1, … in order of first member): components of the
    shared-event graph, by union–find."""
    parent = list(range(len(plants)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    owner: dict[str, int] = {}
    for i, p in enumerate(plants):
        for e in p.event_names:
            j = owner.setdefault(e, i)
            parent[find(i)] = find(j)
    label: dict[int, int] = {}
    return [label.setdefault(find(i), len(label)) for i in range(len(plants))]


def modules(problem: Problem, groups: Sequence[Sequence[str]] | None = None) -> list[Module]:
    """The modules of ``problem``: one per specification, or one per group of specification names in
    ``groups`` (each specification in exactly one group), each with its local plant (module docstring)."""
    names = [s.name for s in problem.specs]
    if groups is None:
        groups = [[n] for n in names]
    index = {n: k for k, n in enumerate(names)}
    seen: list[str] = []
    for g in groups:
        unknown = [n for n in g if n not in index]
        if unknown or not g:
            raise InputError(f"module {list(g)}: {'empty' if not g else 'unknown specification ' + unknown[0]!r}")
        seen += list(g)
    if sorted(seen) != sorted(names):
        raise InputError("modules: every specification must be in exactly one module")
    sub = subsystems(problem.plants)
    alphabet = [set(p.event_names) for p in problem.plants]
    out = []
    for g in groups:
        events = {e for n in g for e in problem.specs[index[n]].event_names}
        touched = {sub[i] for i, a in enumerate(alphabet) if a & events}
        plants = tuple(i for i in range(len(problem.plants)) if sub[i] in touched)
        out.append(Module("+".join(g), tuple(sorted(index[n] for n in g)), plants))
    return out
