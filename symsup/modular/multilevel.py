"""Multilevel synthesis (Goorden, van de Mortel-Fronczak, Reniers, Fokkink, Rooda): a tree of plant clusters
from a dependency-structure matrix, one supervisor per node.

The atoms are the plant subsystems (:func:`symsup.modular.decompose.subsystems`: automata that share events
stay together).  The DSM D has D[a, b] = the number of specifications whose alphabet meets both subsystems a and
b (a ≠ b).  The tree is built bottom-up: starting from one leaf per subsystem, the two clusters with the largest
coupling Σ_{a ∈ A, b ∈ B} D[a, b] are merged (ties: the smaller merged cluster, then the first in order), until
one root remains.  Each specification E_k is placed at the smallest node whose subsystems hold every plant
automaton sharing an event with E_k; a node with specifications is a module, its supervisor supC(E_node,
G_node).  G_node is the subsystems of the node that its specifications touch: the rest of the subtree shares no
event with them, so taking it in would leave the lifted supervisor the same and only enlarge it.  The node
supervisors are then checked for nonconflict as in local modular synthesis; where nonconflicting, their
conjunction equals supC(E, G) (G_node is whole subsystems, so the conditions of :mod:`.decompose` hold).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from symsup.modular.decompose import Module, subsystems
from symsup.modular.result import ModularResult
from symsup.modular.synthesis import check_problem, run_modules
from symsup.model.problem import Problem


@dataclass(frozen=True)
class Node:
    """A node of the tree: its subsystems, children (none for a leaf) and specifications (indices)."""

    subsystems: frozenset[int]
    children: tuple[Node, ...]
    specs: tuple[int, ...]

    def as_dict(self, problem: Problem, sub: list[int]) -> dict[str, Any]:
        """The node as plain data: its plant automata, specifications and children."""
        return {"plants": [p.name for p, s in zip(problem.plants, sub) if s in self.subsystems],
                "specs": [problem.specs[k].name for k in self.specs],
                "children": [c.as_dict(problem, sub) for c in self.children]}


def dsm(problem: Problem) -> tuple[list[int], np.ndarray, list[set[int]]]:
    """(subsystem of each plant automaton, D, the subsystems each specification touches)."""
    sub = subsystems(problem.plants)
    n = max(sub, default=-1) + 1
    touched = [{sub[i] for i, p in enumerate(problem.plants) if set(p.event_names) & set(s.event_names)}
               for s in problem.specs]
    d = np.zeros((n, n), dtype=np.int64)
    for t in touched:
        for a in t:
            for b in t:
                if a != b:
                    d[a, b] += 1
    return sub, d, touched


def tree(problem: Problem) -> tuple[Node, list[int]]:
    """The multilevel tree of ``problem`` (module docstring) and the subsystem of each plant automaton."""
    sub, d, touched = dsm(problem)
    clusters: list[frozenset[int]] = [frozenset([a]) for a in range(d.shape[0])]
    made: dict[frozenset[int], tuple[frozenset[int], ...]] = {c: () for c in clusters}
    w = d.copy()  # w[i, j]: the coupling of clusters i and j, kept as clusters merge
    while len(clusters) > 1:
        iu, ju = np.triu_indices(len(clusters), 1)
        size = np.array([len(c) for c in clusters])
        b = np.lexsort((ju, iu, size[iu] + size[ju], -w[iu, ju]))[0]
        i, j = int(iu[b]), int(ju[b])
        merged = clusters[i] | clusters[j]
        made[merged] = (clusters[i], clusters[j])
        clusters = [c for k, c in enumerate(clusters) if k not in (i, j)] + [merged]
        row = np.delete(w[i] + w[j], [i, j])
        w = np.delete(np.delete(w, [i, j], axis=0), [i, j], axis=1)
        w = np.block([[w, row[:, None]], [row[None, :], np.zeros((1, 1), dtype=w.dtype)]])
    place: dict[frozenset[int], list[int]] = {}
    for k, t in enumerate(touched):
        node = min((c for c in made if t <= c), key=len)
        place.setdefault(node, []).append(k)

    def build(c: frozenset[int]) -> Node:
        return Node(c, tuple(build(x) for x in made[c]), tuple(place.get(c, [])))
    return build(clusters[0]) if clusters else Node(frozenset(), (), tuple(range(len(problem.specs)))), sub


def nodes_with_specs(root: Node) -> list[Node]:
    """The nodes holding specifications, children before parents."""
    out: list[Node] = []
    for c in root.children:
        out += nodes_with_specs(c)
    return out + ([root] if root.specs else [])


def synthesize_multilevel(problem: Problem, method: str = "symbolic", scheduler: str | None = None,
                          workers: int | None = None, parallel: bool = True, time_limit: float | None = None,
                          **options: Any) -> ModularResult:
    """One supervisor per node of the multilevel tree that holds specifications (over the node's subsystems
    that they touch), then their nonconflict check; arguments as for :func:`symsup.modular.synthesize_modular`.  The
    result's ``stats["tree"]`` is the tree as plain data."""
    check_problem(problem, method)
    root, sub = tree(problem)
    _, _, touched = dsm(problem)
    mods = []
    for n in nodes_with_specs(root):
        used = set().union(*(touched[k] for k in n.specs))
        mods.append(Module("+".join(problem.specs[k].name for k in n.specs), tuple(sorted(n.specs)),
                           tuple(i for i, s in enumerate(sub) if s in used)))
    result = run_modules(problem, mods, method, scheduler, workers, parallel, time_limit, options)
    result.method = "multilevel"
    result.stats["tree"] = root.as_dict(problem, sub)
    return result
