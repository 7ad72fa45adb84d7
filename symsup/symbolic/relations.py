"""The partitioned transition relation of an EFA, with its initial, marked and bad-state BDDs.

For event σ, P(σ) is the set of automata with σ in their alphabet (the others do not take part and keep
their variables).  With the choices of :func:`symsup.model.semantics.options`, automaton a ∈ P(σ) moves by

    R_a(x, x') = ∨_{edges} [loc_a = src] ∧ guard ∧ [x'_a = updates, loc'_a = tgt]   (∨ stay ∧ x'_a = x_a)

and T_σ = ∧_{a ∈ P(σ)} R_a ∧ plant/requirement state/event exclusions ∧ plant invariants on the targets.
T_σ mentions only the next copies of the variables its participants own (no "unchanged" conjuncts for the
others), so images quantify exactly those.  A plain location automaton (:attr:`EfaAutomaton.is_plain`, every
component of a :class:`~symsup.model.problem.Problem`) contributes ∨ [x_a = q] ∧ [x'_a = q'] built from
cubes.  PE_σ(x), the plant enables σ, is the care set of the guards; the bad states of controllability are
the states where an uncontrollable σ exists in the plant but is not allowed (a requirement blocks it, a
requirement exclusion fails, or an update leaves its range).  Events with the same written variables, support
and controllability are clustered (their relations or-ed) for the fixpoints.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from collections.abc import Callable

from symsup.errors import InputError
from symsup.model.efa import Efa, EfaAutomaton, conjuncts, support
from symsup.model.semantics import options
from symsup.symbolic.backend import Backend, Node
from symsup.symbolic.encoding import Encoding


@dataclass(eq=False)
class EventRelation:
    """T_σ with its support; ``written`` are the variables whose next copies T_σ mentions."""

    event: str
    index: int
    controllable: bool
    written: tuple[int, ...]
    support: tuple[int, ...]
    rel: Node
    plant_enabled: Node
    bad: Node
    qnext: list[str]
    to_next: dict[str, str]
    deterministic: bool  # at most one successor per state (plain participants, one edge per location)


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


@dataclass
class _Move:
    """One automaton's part of an event: its relation, where it has an enabled edge, its runtime errors,
    and whether it stays (monitors) or blocks (requirements) where it has none."""

    ok: Node
    enabled: Node
    error: Node
    stay_ok: bool
    stay_bad: bool
    exists: Node  # ∃x'_a of the moves that exist in the plant (allowed or not)


class Relations:
    """T_σ per event, the clusters, and the initial, marked and bad-state BDDs of a model; ``check`` (the
    budget) is called between the steps of building them."""

    def __init__(self, model: Efa, enc: Encoding, b: Backend, check: Callable[[], None] = lambda: None) -> None:
        self.model, self.enc, self.b = model, enc, b
        check_determinism(model, enc, b, check)
        self.plant_invariants = [(support(c), enc.pred(c)) for c in conjuncts(model.plant_invariants)]
        self.events: dict[str, EventRelation] = {}
        for e, (name, controllable) in enumerate(model.events):
            check()
            self.events[name] = self._event(e, name, controllable)
        self.valid = enc.valid()
        self.initial = self.valid & balanced(b, [enc.pred(c) for c in conjuncts(model.initial)
                                                 + conjuncts(model.plant_invariants)], "and", check)
        self.marked = balanced(b, [enc.pred(c) for c in conjuncts(model.marked)], "and", check)
        bad = [~enc.pred(c) for c in conjuncts(model.requirement_invariants)] + [r.bad for r in self.events.values()]
        self.bad = balanced(b, [u & self.valid for u in bad], "or", check)  # part by part: no pass over the union
        self.clusters = self._cluster(check)

    # -- one event ---------------------------------------------------------------------------------------------
    def _event(self, e: int, name: str, controllable: bool) -> EventRelation:
        model, enc, b = self.model, self.enc, self.b
        parts = model.participants(e)
        written: set[int] = set()
        read: set[int] = set()
        rel, plant_en, req_en, err_any, exists = b.true, b.true, b.true, b.false, b.true
        moves: list[tuple[set[int], _Move]] = []

        def top(a: int) -> int:  # the BDD level of an automaton's first variable
            names = [n for v in _owned(model.automata[a]) for n in enc.components[v].current]
            return min((b.level(n) for n in names), default=-1)
        for a in sorted(parts, key=top, reverse=True):  # bottom-up conjunction keeps intermediate BDDs small
            aut = model.automata[a]
            own = _owned(aut)
            written |= own
            m = self._plain(aut, e) if aut.is_plain else self._general(a, aut, e, own, read)
            moves.append((own, m))
            if aut.loc_var is not None:
                read.add(aut.loc_var)
            rel = rel & ((m.ok | (~m.enabled & self._frame(own))) if m.stay_ok else m.ok)
            if aut.kind != "requirement":
                plant_en = plant_en & (b.true if m.stay_ok else m.enabled)
            elif m.stay_bad:
                req_en = req_en & m.enabled
            err_any = err_any | m.error
            exists = exists & m.exists
        plant_se, req_se = b.true, b.true
        for c in model.plant_needs.get(e, []):
            plant_se = plant_se & enc.pred(c)
            read |= support(c)
        for c in model.requirement_needs.get(e, []):
            req_se = req_se & enc.pred(c)
            read |= support(c)
        inv = b.true
        for sup, u in self.plant_invariants:
            if sup & written:
                inv = inv & enc.primed(u, sup & written)
                read |= sup
        rel = rel & plant_se & req_se & inv if parts else b.false
        bad = b.false
        if parts and not controllable:
            if inv != b.true:  # the plant invariants couple the participants' targets: project jointly
                nexts = [n for i in written for n in enc.components[i].next]
                exists = b.exist(nexts, self._exists_relation(moves) & inv)
            bad = plant_se & ((plant_en & err_any) | (exists & ~(req_se & req_en)))
        w = tuple(sorted(written))
        qcur = [n for i in w for n in enc.components[i].current]
        qnext = [n for i in w for n in enc.components[i].next]
        deterministic = all(model.automata[a].is_plain for a in parts) and all(
            len(sources) == len(set(sources))
            for sources in ([d.source for d in model.automata[a].edges if d.event == e] for a in parts))
        return EventRelation(name, e, controllable, w, tuple(sorted(read | written)), rel,
                             plant_en & plant_se, bad, qnext, dict(zip(qcur, qnext)), deterministic)

    def _plain(self, aut: EfaAutomaton, e: int) -> _Move:
        """A plain location automaton: ∨ [x = q] ∧ [x' = q'] over its σ-edges, from cubes."""
        enc, b, v = self.enc, self.b, aut.loc_var
        assert v is not None  # a plain automaton has a location variable
        ok, en = b.false, b.false
        for edge in aut.edges:
            if edge.event == e:
                cs = enc.code(v, edge.source)
                ok = ok | (cs & enc.code(v, edge.target, primed=True))
                en = en | cs
        blocks = aut.kind == "requirement"  # Ramadge–Wonham: a requirement without a σ-edge blocks σ
        return _Move(ok, en, b.false, False, blocks, b.true if blocks else en)

    def _general(self, a: int, aut: EfaAutomaton, e: int, own: set[int], read: set[int]) -> _Move:
        """Guards, updates (with range errors), input havoc and monitors."""
        model, enc, b = self.model, self.enc, self.b
        ok, en, err = b.false, b.false, b.false
        stay_ok = stay_bad = False
        for o in options(a, aut, e):
            if o.edge is None:
                stay_ok, stay_bad = not o.violates, o.violates
                continue
            edge = o.edge
            read |= support(edge.guard)
            g = (b.true if aut.loc_var is None else enc.code(aut.loc_var, edge.source)) & enc.pred(edge.guard)
            en = en | g
            r, error = g, b.false
            assigned = set()
            for var, val in edge.updates:
                read |= support(val)
                assigned.add(var)
                v = model.variables[var]
                target = b.false
                for value, u in enc.partition(val).items():
                    if v.low <= value <= v.high:
                        target = target | (u & enc.code(var, value, primed=True))
                    else:
                        error = error | u
                r = r & target
            if edge.havoc is not None:
                assigned.add(edge.havoc)
                r = r & ~enc.unchanged(edge.havoc) & enc.valid(edge.havoc, primed=True)
            if aut.loc_var is not None:
                assigned.add(aut.loc_var)
                r = r & enc.code(aut.loc_var, edge.target, primed=True)
            for var in own - assigned:
                r = r & enc.unchanged(var)
            err = err | (g & error)
            ok = ok | (r & ~error)
        nexts = [n for i in own for n in enc.components[i].next]
        exists = b.exist(nexts, ok) | (~en if (stay_ok or stay_bad) else b.false)
        return _Move(ok, en, err, stay_ok, stay_bad, exists)

    def _exists_relation(self, moves: list[tuple[set[int], _Move]]) -> Node:
        """∧_a (R_a ∨ stay_a) over the participants' moves, stays that block included: the moves that exist."""
        u = self.b.true
        for own, m in moves:
            u = u & ((m.ok | (~m.enabled & self._frame(own))) if (m.stay_ok or m.stay_bad) else m.ok)
        return u

    def _frame(self, own: set[int]) -> Node:
        u = self.b.true
        for var in own:
            u = u & self.enc.unchanged(var)
        return u

    # -- clusters ------------------------------------------------------------------------------------------------
    def _cluster(self, check: Callable[[], None]) -> list[Cluster]:
        enc, b = self.enc, self.b
        groups: dict[tuple, list[EventRelation]] = defaultdict(list)
        for r in self.events.values():
            if r.rel != b.false:
                groups[(r.written, r.support, r.controllable)].append(r)
        out = []
        for (written, supp, ctrl), rels in groups.items():
            rel = balanced(b, [r.rel for r in rels], "or", check)
            qcur = [n for i in written for n in enc.components[i].current]
            qnext = [n for i in written for n in enc.components[i].next]
            levels = [b.level(v) for i in supp for v in enc.components[i].current + enc.components[i].next] or [0]
            out.append(Cluster(tuple(r.event for r in rels), ctrl, supp, rel, qcur, qnext,
                               dict(zip(qnext, qcur)), dict(zip(qcur, qnext)), min(levels), max(levels)))
        return out


def balanced(b: Backend, nodes: list[Node], op: str, check: Callable[[], None] = lambda: None) -> Node:
    """∧ (``op="and"``) or ∨ of ``nodes`` as a balanced tree: many local BDDs combine in O(total · log n)
    instead of the O(n · total) of a left fold; ``check`` is called before each operation."""
    nodes = list(nodes)
    if not nodes:
        return b.true if op == "and" else b.false
    while len(nodes) > 1:
        pairs = []
        for i in range(0, len(nodes) - 1, 2):
            check()
            pairs.append((nodes[i] & nodes[i + 1]) if op == "and" else (nodes[i] | nodes[i + 1]))
        nodes = pairs + ([nodes[-1]] if len(nodes) % 2 else [])
    return nodes[0]


def _owned(aut: EfaAutomaton) -> set[int]:
    """The variables an automaton's moves write: its location, its discrete variables, havoced inputs."""
    own = ({aut.loc_var} if aut.loc_var is not None else set()) | set(aut.variables)
    return own | {e.havoc for e in aut.edges if e.havoc is not None}


def check_determinism(model: Efa, enc: Encoding, b: Backend, check: Callable[[], None] = lambda: None) -> None:
    """Reject automata with overlapping guards on edges for one controllable event from one location (data-based
    synthesis does not support that nondeterminism); ``check`` is called before each pair of guards."""
    valid = None
    for aut in model.automata:
        by_key: dict[tuple[int, int], list] = defaultdict(list)
        for e in aut.edges:
            if model.events[e.event][1]:
                by_key[(e.source, e.event)].append(e)
        for (loc, ev), edges in by_key.items():
            if len(edges) < 2:
                continue
            valid = enc.valid() if valid is None else valid
            guards = [enc.pred(e.guard) for e in edges]
            for i in range(len(guards)):
                for j in range(i + 1, len(guards)):
                    check()
                    if (guards[i] & guards[j] & valid) != b.false:
                        where = f", location {aut.locations[loc]!r}" if aut.locations[loc] else ""
                        raise InputError(f"unsupported: nondeterministic controllable event {model.events[ev][0]!r} "
                                         f"in automaton {aut.name!r}{where} (overlapping guards)")
