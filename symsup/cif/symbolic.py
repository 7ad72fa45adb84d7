"""Symbolic encoding of an EFA for the BDD engine, and synthesis with its fixpoints.

Each variable (location, discrete, input) is a block of ⌈log2 n⌉ BDD variables holding ``value - low`` (MSB
first), current and next copies interleaved, the blocks in a static order from :mod:`symsup.cif.ordering`;
unused codes are excluded. Integer and enumeration expressions
become partitions ``{value: BDD}``. Each event gets one relation over the variables of the automata that take
part (its edges' guards, updates and the frame of the participants' own variables); updates that leave a
range are runtime errors. The relations, initial, marked and bad-state BDDs feed
:func:`symsup.symbolic.fixpoints.supc` as clusters (events with one support, or-ed).
"""
from __future__ import annotations

import time
from collections import defaultdict
from typing import Callable

from symsup.cif.efa import Const, Efa, Expr, VarRef, trunc_div, trunc_mod
from symsup.cif.ordering import DEFAULT_ORDER, conjuncts, support, variable_order
from symsup.cif.semantics import options
from symsup.errors import InputError
from symsup.symbolic.backend import Backend, Node, make_backend
from symsup.symbolic.fixpoints import Budget, Explorer, supc
from symsup.symbolic.relations import Cluster

_ARITH = {"add": lambda a, b: a + b, "sub": lambda a, b: a - b, "mul": lambda a, b: a * b,
          "div": trunc_div, "mod": trunc_mod, "min": min, "max": max}
_CMP = {"eq": lambda a, b: a == b, "ne": lambda a, b: a != b, "lt": lambda a, b: a < b,
        "le": lambda a, b: a <= b, "gt": lambda a, b: a > b, "ge": lambda a, b: a >= b}


class SymbolicEfa:
    """The BDD encoding of an EFA."""

    def __init__(self, efa: Efa, backend: str = "cudd", order: str = DEFAULT_ORDER) -> None:
        self.efa = efa
        self.order = variable_order(efa, order)
        self.bits = [max(0, (v.size - 1).bit_length()) for v in efa.variables]
        self.cur = [[f"v{i}_{j}" for j in range(self.bits[i])] for i in range(len(efa.variables))]
        self.nxt = [[f"v{i}_{j}'" for j in range(self.bits[i])] for i in range(len(efa.variables))]
        names = [n for i in self.order for pair in zip(self.cur[i], self.nxt[i]) for n in pair]
        self.b: Backend = make_backend(backend, names)
        self.current_vars = [n for i in self.order for n in self.cur[i]]
        self._codes: dict[tuple[int, int, bool], Node] = {}
        self._parts: dict[int, dict[int, Node]] = {}

    # -- encoding ---------------------------------------------------------------------------------------------
    def code(self, var: int, value: int, primed: bool = False) -> Node:
        key = (var, value, primed)
        u = self._codes.get(key)
        if u is None:
            v = self.efa.variables[var]
            c = value - v.low
            names = self.nxt[var] if primed else self.cur[var]
            u = self.b.true
            n = len(names)
            for j in reversed(range(n)):
                x = self.b.var(names[j])
                u = u & (x if (c >> (n - 1 - j)) & 1 else ~x)
            self._codes[key] = u
        return u

    def valid_var(self, var: int, primed: bool = False) -> Node:
        """The codes of ``var`` in use."""
        v = self.efa.variables[var]
        if v.size == 1 << self.bits[var]:
            return self.b.true
        d = self.b.false
        for val in range(v.low, v.high + 1):
            d = d | self.code(var, val, primed)
        return d

    def valid(self) -> Node:
        u = self.b.true
        for i in reversed(self.order):
            u = u & self.valid_var(i)
        return u

    def unchanged(self, var: int) -> Node:
        u = self.b.true
        for c, n in zip(reversed(self.cur[var]), reversed(self.nxt[var])):
            u = u & self.b.bdd.apply("equiv", self.b.var(c), self.b.var(n))
        return u

    # -- expressions ------------------------------------------------------------------------------------------
    def pred(self, e: Expr) -> Node:
        """The BDD of a boolean expression (over current variables)."""
        part = self.partition(e)
        return part.get(1, self.b.false)

    def partition(self, e: Expr) -> dict[int, Node]:
        """``{value: BDD}``: the states where ``e`` has each value (values with an empty BDD omitted)."""
        b = self.b
        if isinstance(e, Const):
            return {int(e.value): b.true}  # type: ignore[arg-type]
        if isinstance(e, VarRef):
            p = self._parts.get(e.var)
            if p is None:
                v = self.efa.variables[e.var]
                p = {val: self.code(e.var, val) for val in range(v.low, v.high + 1)}
                self._parts[e.var] = p
            return p
        op = e.op
        if op in ("not", "and", "or", "=>", "<=>"):
            args = [self.pred(a) for a in e.args]
            if op == "not":
                r = ~args[0]
            elif op == "and":
                r = args[0] & args[1]
            elif op == "or":
                r = args[0] | args[1]
            elif op == "=>":
                r = ~args[0] | args[1]
            else:
                r = b.bdd.apply("equiv", args[0], args[1])
            return _bool(b, r)
        if op == "ite":
            c = self.pred(e.args[0])
            t, f = self.partition(e.args[1]), self.partition(e.args[2])
            out: dict[int, Node] = defaultdict(lambda: b.false)
            for v, u in t.items():
                out[v] = out[v] | (c & u)
            for v, u in f.items():
                out[v] = out[v] | (~c & u)
            return _clean(b, out)
        parts = [self.partition(a) for a in e.args]
        out = defaultdict(lambda: b.false)
        if op in ("neg", "abs"):
            for v, u in parts[0].items():
                k = -v if op == "neg" else abs(v)
                out[k] = out[k] | u
            return _clean(b, out)
        if op in _CMP:
            f = _CMP[op]
            r = b.false
            for va, ua in parts[0].items():
                for vb, ub in parts[1].items():
                    if f(va, vb):
                        r = r | (ua & ub)
            return _bool(b, r)
        f = _ARITH[op]
        for va, ua in parts[0].items():
            for vb, ub in parts[1].items():
                both = ua & ub
                if both != b.false:
                    k = f(va, vb)
                    out[k] = out[k] | both
        return _clean(b, out)

    def primed(self, u: Node, variables: set[int]) -> Node:
        """``u`` with the current copies of ``variables`` renamed to their next copies."""
        ren = {c: n for i in variables for c, n in zip(self.cur[i], self.nxt[i])}
        if not ren:
            return u
        return self.b.bdd.let({c: self.b.var(n) for c, n in ren.items()}, u)


def _bool(b: Backend, r: Node) -> dict[int, Node]:
    out = {}
    if r != b.false:
        out[1] = r
    if r != b.true:
        out[0] = ~r
    return out


def _clean(b: Backend, d: dict[int, Node]) -> dict[int, Node]:
    return {k: v for k, v in d.items() if v != b.false}


class EventEncoding:
    """Per event: the allowed relation, its support and, for uncontrollable events, the bad states."""

    def __init__(self, s: SymbolicEfa, event: int, plant_invs: list[tuple[set[int], Node]]) -> None:
        efa, b = s.efa, s.b
        self.event = event
        self.controllable = efa.events[event][1]
        parts = efa.participants(event)
        self.written: set[int] = set()
        read: set[int] = set()
        for a in parts:
            aut = efa.automata[a]
            own = ([aut.loc_var] if aut.loc_var is not None else []) + list(aut.variables)
            self.written |= set(own)
            for e in aut.edges:
                if e.havoc is not None:
                    self.written.add(e.havoc)
        allowed = b.true
        exists = b.true
        plant_en = b.true
        err_any = b.false
        req_en = b.true
        for a in parts:
            aut = efa.automata[a]
            own = ([aut.loc_var] if aut.loc_var is not None else []) + list(aut.variables)
            ok, en, err = b.false, b.false, b.false
            stay_ok = stay_bad = False
            for o in options(a, aut, event):
                if o.edge is None:
                    stay_ok, stay_bad = not o.violates, o.violates
                    continue
                e = o.edge
                read |= support(e.guard) | ({aut.loc_var} if aut.loc_var is not None else set())
                g = self._at(s, aut, e.source) & s.pred(e.guard)
                en = en | g
                rel, error = g, b.false
                assigned = set()
                for var, val in e.updates:
                    read |= support(val)
                    assigned.add(var)
                    v = efa.variables[var]
                    r = b.false
                    for value, u in s.partition(val).items():
                        if v.low <= value <= v.high:
                            r = r | (u & s.code(var, value, primed=True))
                        else:
                            error = error | u
                    rel = rel & r
                if e.havoc is not None:
                    assigned.add(e.havoc)
                    rel = rel & ~s.unchanged(e.havoc) & s.valid_var(e.havoc, primed=True)
                if aut.loc_var is not None:
                    assigned.add(aut.loc_var)
                    rel = rel & s.code(aut.loc_var, e.target, primed=True)
                for var in own:
                    if var not in assigned:
                        rel = rel & s.unchanged(var)
                err = err | (g & error)
                ok = ok | (rel & ~error)
            frame = b.true
            for var in own:
                frame = frame & s.unchanged(var)
            stay = ~en & frame
            allowed = allowed & ((ok | stay) if stay_ok else ok)
            exists = exists & ((ok | stay) if (stay_ok or stay_bad) else ok)
            if aut.kind != "requirement":
                plant_en = plant_en & (b.true if stay_ok else en)
            elif stay_bad:
                req_en = req_en & en
            err_any = err_any | err
        plant_se = b.true
        for c in efa.plant_needs.get(event, []):
            plant_se = plant_se & s.pred(c)
            read |= support(c)
        req_se = b.true
        for c in efa.requirement_needs.get(event, []):
            req_se = req_se & s.pred(c)
            read |= support(c)
        inv = b.true
        for sup, u in plant_invs:
            if sup & self.written:
                inv = inv & s.primed(u, sup & self.written)
                read |= sup
        self.rel = allowed & plant_se & req_se & inv if parts else b.false
        self.support = read | self.written
        self.bad = b.false
        if parts and not self.controllable:
            nexts = [n for i in self.written for n in s.nxt[i]]
            x = b.exist(nexts, exists & inv)
            self.bad = plant_se & ((plant_en & err_any) | (x & ~(req_se & req_en)))

    @staticmethod
    def _at(s: SymbolicEfa, aut, loc: int) -> Node:
        return s.b.true if aut.loc_var is None else s.code(aut.loc_var, loc)


class Encoded:
    """Everything the fixpoints need: clusters, valid, initial, marked and bad-state BDDs."""

    def __init__(self, efa: Efa, backend: str = "cudd", order: str = DEFAULT_ORDER) -> None:
        s = self.s = SymbolicEfa(efa, backend, order)
        b = s.b
        check_determinism(s)
        plant_invs = [(support(c), s.pred(c)) for c in conjuncts(efa.plant_invariants)]
        self.events = [EventEncoding(s, e, plant_invs) for e in range(len(efa.events))]
        self.valid = s.valid()
        init = self.valid
        for c in conjuncts(efa.initial) + conjuncts(efa.plant_invariants):
            init = init & s.pred(c)
        self.initial = init
        marked = b.true
        for c in conjuncts(efa.marked):
            marked = marked & s.pred(c)
        self.marked = marked
        bad = b.false
        for c in conjuncts(efa.requirement_invariants):
            bad = bad | ~s.pred(c)
        for ev in self.events:
            bad = bad | ev.bad
        self.bad = bad & self.valid
        self.clusters = self._cluster()

    def _cluster(self) -> list[Cluster]:
        s, b = self.s, self.s.b
        groups: dict[tuple, list[EventEncoding]] = defaultdict(list)
        for ev in self.events:
            if ev.rel != b.false:
                groups[(tuple(sorted(ev.written)), tuple(sorted(ev.support)), ev.controllable)].append(ev)
        out = []
        for (written, support, ctrl), evs in groups.items():
            rel = b.false
            for ev in evs:
                rel = rel | ev.rel
            qcur = [n for i in written for n in s.cur[i]]
            qnext = [n for i in written for n in s.nxt[i]]
            levels = [b.level(v) for i in support for v in s.cur[i] + s.nxt[i]] or [0]
            out.append(Cluster(tuple(self.s.efa.events[ev.event][0] for ev in evs), ctrl, support, rel, qcur,
                               qnext, dict(zip(qnext, qcur)), dict(zip(qcur, qnext)), min(levels), max(levels)))
        return out


def check_determinism(s: SymbolicEfa) -> None:
    """Reject automata with overlapping guards on edges for one controllable event from one location (data-based
    synthesis does not support that nondeterminism)."""
    efa = s.efa
    for aut in efa.automata:
        by_key: dict[tuple[int, int], list] = defaultdict(list)
        for e in aut.edges:
            if efa.events[e.event][1]:
                by_key[(e.source, e.event)].append(e)
        for (loc, ev), edges in by_key.items():
            guards = [s.pred(e.guard) for e in edges]
            for i in range(len(guards)):
                for j in range(i + 1, len(guards)):
                    if (guards[i] & guards[j] & s.valid()) != s.b.false:
                        where = f", location {aut.locations[loc]!r}" if aut.locations[loc] else ""
                        raise InputError(f"unsupported: nondeterministic controllable event {efa.events[ev][0]!r} "
                                         f"in automaton {aut.name!r}{where} (overlapping guards)")


def synthesize_symbolic(efa: Efa, *, backend: str = "cudd", order: str = DEFAULT_ORDER, reorder: bool = False,
                        max_nodes: int | None = None, time_limit: float | None = None,
                        progress: Callable[[str], None] | None = None,
                        fixpoint_order: str = "reach-ctrl-nb-reach", strategy: str = "saturation"):
    """supC of the EFA with BDDs; returns a :class:`symsup.cif.supervisor.SymbolicCifSupervisor`.

    ``order``: the static variable order (:data:`symsup.cif.ordering.ORDERS`); ``reorder``: also let the BDD
    package sift variables dynamically during the fixpoints."""
    from symsup.cif.supervisor import SymbolicCifSupervisor

    t0 = time.perf_counter()
    enc = Encoded(efa, backend, order)
    b = enc.s.b
    if reorder:
        b.configure_reordering(True)
    budget = Budget(b, max_nodes, time_limit, progress)
    seconds = {"encode": time.perf_counter() - t0}
    budget.tick("encoding", 0, force=True, image=False)
    explorer = Explorer(b, strategy, budget)
    try:
        reach, *_, rounds = supc(b, explorer, enc.clusters, enc.valid, enc.initial, enc.marked, enc.bad,
                                fixpoint_order, seconds)
    finally:
        if reorder:
            b.configure_reordering(False)
    stats = {"peak_nodes": max(budget.peak, b.peak_nodes()), "images": budget.images,
             "iterations": {"supc": rounds, **explorer.iterations}, "phase_seconds": seconds,
             "bdd_vars": len(b.variables), "clusters": len(enc.clusters), "backend": b.name,
             "order": order, "reorder": reorder, "fixpoint_order": fixpoint_order, "strategy": strategy}
    return SymbolicCifSupervisor(efa, enc, reach, stats)
