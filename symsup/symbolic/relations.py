"""Partitioned transition relation of the product G ‖ E.

For σ ∈ Σ, P(σ) is the set of components whose alphabet contains σ (a specification without σ self-loops it,
so it is not in P(σ) and stays unchanged).  The product moves on σ iff every component of P(σ) does:

    T_σ(x, x') = ∧_{c ∈ P(σ)} ∨_{(q, σ, q') ∈ δ_c} [x_c = q] ∧ [x'_c = q']

T_σ mentions only the current and next variables of P(σ) — no "unchanged" conjuncts — so images quantify
exactly those.  PE_σ(x) (the plant enables σ) and SE_σ(x) (every specification with σ enables it) give the
bad states of controllability: ∨_{σ ∈ Σu} PE_σ ∧ ¬SE_σ.  Events with the same support and the same
controllability are clustered (their relations or-ed) for the fixpoints.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

from symsup.model.problem import Problem
from symsup.symbolic.backend import Backend, Node
from symsup.symbolic.encoding import Encoding


@dataclass(eq=False)
class EventRelation:
    """T_σ with its support: ``comps`` = P(σ) sorted top-down by level."""

    event: str
    controllable: bool
    comps: tuple[int, ...]
    plant_comps: tuple[int, ...]
    rel: Node
    plant_enabled: Node
    spec_enabled: Node
    qnext: list[str]
    to_next: dict[str, str]


@dataclass(eq=False)
class Cluster:
    """A set of events with one support; ``rel`` = ∨ T_σ; images quantify ``qcur`` / preimages ``qnext``."""

    events: tuple[str, ...]
    controllable: bool
    comps: tuple[int, ...]
    rel: Node
    qcur: list[str]
    qnext: list[str]
    to_cur: dict[str, str]
    to_next: dict[str, str]
    top: int
    bottom: int


class Relations:
    """T_σ per event, the clusters, initial, marked and bad-state BDDs of a problem."""

    def __init__(self, problem: Problem, enc: Encoding, b: Backend) -> None:
        self.problem = problem
        comps = problem.components
        n_plants = len(problem.plants)
        level = {i: k for k, i in enumerate(enc.order)}
        by_event: dict[str, list[int]] = defaultdict(list)
        for i, a in enumerate(comps):
            for e in a.events:
                by_event[e.name].append(i)
        self._edges: list[dict[int, list[tuple[int, int]]]] = []
        for a in comps:
            edges: dict[int, list[tuple[int, int]]] = defaultdict(list)
            for s, e, d in a.transitions:
                edges[e].append((s, d))
            self._edges.append(edges)
        self.events: dict[str, EventRelation] = {}
        for ev in problem.events:
            parts = tuple(sorted(by_event[ev.name], key=level.__getitem__))
            rel, pe, se = b.true, b.true, b.true
            for i in reversed(parts):  # bottom-up conjunction keeps intermediate BDDs small
                r, en = self._component(enc, b, i, ev.name)
                rel = rel & r
                if i < n_plants:
                    pe = pe & en
                else:
                    se = se & en
            qcur = [v for i in parts for v in enc.components[i].current]
            qnext = [v for i in parts for v in enc.components[i].next]
            self.events[ev.name] = EventRelation(ev.name, ev.controllable, parts,
                                                 tuple(i for i in parts if i < n_plants), rel, pe, se,
                                                 qnext, dict(zip(qcur, qnext)))
        self.initial = enc.state([a.initial for a in comps])
        marked = b.true
        for i in reversed(enc.order):
            m = b.false
            for q in sorted(comps[i].marked):
                m = m | enc.code(i, q)
            marked = marked & m
        self.marked = marked
        bad = b.false
        for r in self.events.values():
            if not r.controllable:
                bad = bad | (r.plant_enabled & ~r.spec_enabled)
        self.bad = bad
        self.clusters = self._cluster(enc, b)

    def _component(self, enc: Encoding, b: Backend, i: int, event: str) -> tuple[Node, Node]:
        """(R_{c,σ}(x_c, x'_c), En_{c,σ}(x_c)) of component i."""
        r, en = b.false, b.false
        for s, d in self._edges[i][enc.problem.components[i].event_index[event]]:
            cs = enc.code(i, s)
            r = r | (cs & enc.code(i, d, primed=True))
            en = en | cs
        return r, en

    def _cluster(self, enc: Encoding, b: Backend) -> list[Cluster]:
        groups: dict[tuple[tuple[int, ...], bool], list[EventRelation]] = defaultdict(list)
        for r in self.events.values():
            if r.rel != b.false:
                groups[(r.comps, r.controllable)].append(r)
        out = []
        for (parts, ctrl), rels in groups.items():
            rel = b.false
            for r in rels:
                rel = rel | r.rel
            qcur = [v for i in parts for v in enc.components[i].current]
            qnext = [v for i in parts for v in enc.components[i].next]
            levels = [b.level(v) for v in qcur + qnext] or [0]
            out.append(Cluster(tuple(r.event for r in rels), ctrl, parts, rel, qcur, qnext,
                               dict(zip(qnext, qcur)), dict(zip(qcur, qnext)), min(levels), max(levels)))
        return out
