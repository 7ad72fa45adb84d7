"""Name resolution and flattening: AST specification (with imports) to the flat :class:`~symsup.model.efa.Efa`.

Scopes follow CIF: the specification, groups, automata and component instantiations. A name's first part is
looked up in the current scope and then outwards (a definition's body looks outwards from where the
definition is declared); further parts look inside the component found. ``.a`` and ``^a`` start at the root.
Instantiations elaborate the definition's body with its parameters bound to the arguments.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from symsup.cif import ast
from symsup.cif.build import parse_specification
from symsup.model.efa import (BOOL, TRUE, BoolT, Const, Efa, EfaAutomaton, EfaEdge, EnumT, Expr, IntT, ListT, Op,
                            Type, Variable, VarRef, any_of, compatible, support)
from symsup.cif.typecheck import Typer, error, fold, substitute
from symsup.errors import InputError


@dataclass(eq=False)
class Scope:
    name: str  # absolute dotted path ("" for the root)
    kind: str  # "root" | "group" | "automaton"
    decls: tuple
    lookup_parent: Scope | None
    symbols: dict[str, Any] = field(default_factory=dict)
    aut_kind: str | None = None
    locations: tuple[ast.Location, ...] = ()
    definition: Any = None  # the Automaton/Group definition this scope instantiates
    index: int | None = None  # EfaAutomaton index

    def child_path(self, name: str) -> str:
        return f"{self.name}.{name}" if self.name else name


@dataclass(eq=False)
class Sym:
    """A declared name; ``what`` tells the kind, ``node`` the declaration, ``scope`` where it lives."""

    what: str  # event enum literal type const alg var scope def location param
    node: Any
    scope: Scope
    value: Any = None  # resolved value (memoized)
    busy: bool = False


class Resolver:
    def __init__(self, spec: ast.Specification) -> None:
        self.root = Scope("", "root", spec.decls, None)
        self.variables: list[Variable] = []
        self.events: list[tuple[str, bool]] = []
        self.event_index: dict[int, int] = {}  # id(EventDecl) -> event index
        self.scopes: list[Scope] = []
        self.aut_loc_var: dict[int, int] = {}  # id(automaton scope) -> its location variable
        self.channels: dict[int, tuple[ast.EventDecl, Scope]] = {}  # event index -> its channel declaration
        self.comm: dict[int, list] = {}  # channel event -> [(kind "!"/"?", automaton, edge, sent value)]
        self.channel_enabling: dict[int, Expr] = {}  # split channel event -> its sender and receiver can move
        self.channel_pairs: dict[int, list[int]] = {}  # channel event -> the pair events it was split into

    # -- phase 1: scopes and names --------------------------------------------------------------------------
    def declare(self, scope: Scope) -> None:
        self.scopes.append(scope)
        insts = []
        for d in scope.decls:
            if isinstance(d, ast.Instantiation):
                insts.append(d)
                continue
            for name, sym in self._symbols_of(d, scope):
                self._add(scope, name, sym, d.pos)
        for loc_i, loc in enumerate(scope.locations):
            if loc.name is not None:
                self._add(scope, loc.name, Sym("location", loc_i, scope), loc.pos)
        for inst in insts:
            defsym = self.lookup(inst.definition, scope, inst.pos)
            if defsym.what != "def":
                raise error(f"{inst.definition!r} is not a component definition", inst.pos)
            d = defsym.node
            child = Scope(scope.child_path(inst.name), "automaton" if isinstance(d, ast.Automaton) else "group",
                          d.decls, defsym.scope, aut_kind=getattr(d, "kind", None),
                          locations=getattr(d, "locations", ()), definition=d)
            if len(inst.args) != len(d.params):
                raise error(f"{inst.definition} takes {len(d.params)} argument(s), {len(inst.args)} given",
                            inst.pos)
            for p, arg in zip(d.params, inst.args):
                self._add(child, p.name, Sym("param", (p, arg), scope), p.pos)
            self._add(scope, inst.name, Sym("scope", child, scope), inst.pos)
            self.declare(child)

    def _symbols_of(self, d: Any, scope: Scope) -> list[tuple[str, Sym]]:
        if isinstance(d, ast.EventDecl):
            self.event_index[id(d)] = len(self.events)
            self.events.append((scope.child_path(d.name), d.controllable))
            if d.channel:
                self.channels[len(self.events) - 1] = (d, scope)
            return [(d.name, Sym("event", d, scope, value=len(self.events) - 1))]
        if isinstance(d, ast.EnumDecl):
            t = EnumT(d.literals, scope.name)
            out = [(d.name, Sym("type", d, scope, value=t))]
            out += [(lit, Sym("literal", d, scope, value=Const(i, t))) for i, lit in enumerate(d.literals)]
            return out
        if isinstance(d, ast.TypeDecl):
            return [(d.name, Sym("type", d, scope))]
        if isinstance(d, ast.ConstDecl):
            return [(d.name, Sym("const", d, scope))]
        if isinstance(d, ast.AlgDecl):
            return [(d.name, Sym("alg", d, scope))]
        if isinstance(d, ast.FuncDecl):
            return [(d.name, Sym("func", d, scope))]
        if isinstance(d, (ast.InputDecl, ast.DiscDecl)):
            return [(d.name, Sym("var", d, scope))]
        if isinstance(d, (ast.Automaton, ast.Group)):
            if d.params is not None:
                return [(d.name, Sym("def", d, scope))]
            kind = "automaton" if isinstance(d, ast.Automaton) else "group"
            child = Scope(scope.child_path(d.name), kind, d.decls, scope, aut_kind=getattr(d, "kind", None),
                          locations=getattr(d, "locations", ()), definition=d)
            self.declare(child)
            return [(d.name, Sym("scope", child, scope))]
        return []

    @staticmethod
    def _add(scope: Scope, name: str, sym: Sym, pos: ast.Pos) -> None:
        if name in scope.symbols:
            raise error(f"duplicate declaration of {name!r}", pos)
        scope.symbols[name] = sym

    # -- lookup ------------------------------------------------------------------------------------------------
    def lookup(self, name: str, scope: Scope, pos: ast.Pos) -> Sym:
        s: Scope | None
        if name.startswith((".", "^")):
            parts, s = name[1:].split("."), self.root
            sym = s.symbols.get(parts[0])
        else:
            parts = name.split(".")
            s = scope
            sym = None
            while s is not None:
                sym = s.symbols.get(parts[0])
                if sym is not None:
                    break
                s = s.lookup_parent
        if sym is None:
            raise error(f"unknown name {parts[0]!r}" + (f" (in {name!r})" if len(parts) > 1 else ""), pos)
        for part in parts[1:]:
            inner = self.component_of(sym, pos)
            if inner is None:
                raise error(f"{name!r}: {part!r} cannot be looked up inside a {sym.what}", pos)
            sym = inner.symbols.get(part)
            if sym is None:
                raise error(f"unknown name {part!r} in {inner.name or 'the specification'!r}", pos)
        return self.deref(sym, pos)

    def component_of(self, sym: Sym, pos: ast.Pos) -> Scope | None:
        sym = self.deref(sym, pos)
        return sym.node if sym.what == "scope" else None

    def deref(self, sym: Sym, pos: ast.Pos) -> Sym:
        """Parameters of kind event/location/component stand for the symbol their argument names."""
        if sym.what != "param":
            return sym
        p, arg = sym.node
        if p.kind == "alg":
            return sym
        if not isinstance(arg, ast.NameRef):
            raise error(f"argument for parameter {p.name!r} must be a name", arg.pos)
        if sym.busy:
            raise error(f"cyclic parameter binding of {p.name!r}", arg.pos)
        sym.busy = True
        try:
            target = self.lookup(arg.name, sym.scope, arg.pos)
        finally:
            sym.busy = False
        want = {"event": "event", "location": "location", "component": "scope"}[p.kind]
        if target.what != want:
            raise error(f"argument {arg.name!r} for {p.kind} parameter {p.name!r} is a {target.what}", arg.pos)
        if p.kind == "event" and p.controllable is not None:
            if self.events[target.value][1] != p.controllable:
                raise error(f"event {arg.name!r} does not have the controllability of parameter {p.name!r}",
                            arg.pos)
        return target

    # -- values -------------------------------------------------------------------------------------------------
    def typer(self, scope: Scope) -> Typer:
        return Typer(lambda ref: self.value(ref, scope), call=lambda node, args: self.call(node, args, scope),
                     automaton=lambda ref: self.switch_automaton(ref, scope))

    def switch_automaton(self, ref: ast.NameRef, scope: Scope) -> Any:
        """For ``switch ref: ...`` in ``scope``: None when ``ref`` is not a component (a value: the cases are
        values), else, for an automaton, the function from a case key to "the automaton is in that location"
        (values/if-and-switch.asciidoc: the cases have to be locations of that automaton). A key is a location
        name of the automaton, or a name that refers to one of its locations from ``scope``."""
        sym = self.lookup(ref.name, scope, ref.pos)
        if sym.what != "scope":
            return None
        aut: Scope = sym.node
        if aut.kind != "automaton":
            raise error(f"cannot switch on {ref.name!r}: a group, not a value or an automaton", ref.pos)

        def at(key: ast.Expr) -> Expr:
            loc = None
            if isinstance(key, ast.NameRef):
                own = aut.symbols.get(key.name)
                if own is not None:
                    loc = self.deref(own, key.pos)
                if loc is None or loc.what != "location" or loc.scope is not aut:
                    try:
                        loc = self.lookup(key.name, scope, key.pos)
                    except InputError:
                        loc = None
            if loc is None or loc.what != "location" or loc.scope is not aut:
                raise error(f"switch case is not a location of automaton {aut.name!r} (a switch on an automaton "
                            f"has its locations as cases)", key.pos)
            return self._at(aut, loc.node)
        return at

    def call(self, node: ast.FuncCall, args: list[Expr], scope: Scope, depth: int = 0) -> Expr:
        """A call of an internal function, evaluated statically (:mod:`symsup.cif.functions`)."""
        from symsup.cif.functions import evaluate
        if not isinstance(node.function, ast.NameRef):
            raise error("unsupported: call of a computed function value", node.pos)
        sym = self.lookup(node.function.name, scope, node.function.pos)
        if sym.what != "func":
            raise error(f"{node.function.name!r} is a{'n' if sym.what[0] in 'aeiou' else ''} {sym.what}, not a "
                        "function", node.function.pos)
        return evaluate(self, sym.node, sym.scope, args, node.pos, depth)

    def value(self, ref: ast.NameRef, scope: Scope) -> Expr:
        sym = self.lookup(ref.name, scope, ref.pos)
        w = sym.what
        if w == "literal":
            return sym.value
        if w in ("const", "alg") or (w == "param" and sym.node[0].kind == "alg"):
            return self._computed(sym, ref)
        if w == "var":
            return VarRef(sym.value, self.variables[sym.value].type)
        if w == "location":
            aut = sym.scope
            return self._at(aut, sym.node)
        raise error(f"{ref.name!r} is a{'n' if w[0] in 'aeiou' else ''} {w}, not a value", ref.pos)

    def _at(self, aut: Scope, loc: int) -> Expr:
        v = self.aut_loc_var.get(id(aut))
        if v is None:
            return TRUE
        t = self.variables[v].type
        return Op("eq", (VarRef(v, t), Const(loc, t)), BOOL)

    def _computed(self, sym: Sym, ref: ast.NameRef) -> Expr:
        if sym.value is not None:
            return sym.value
        if sym.busy:
            raise error(f"cyclic definition of {ref.name!r}", ref.pos)
        sym.busy = True
        try:
            if sym.what == "param":
                p, arg = sym.node
                v = self.typer(sym.scope).expr(arg)
                declared = self.type_of(p.type, sym.scope)
            elif getattr(sym.node, "value", 0) is None:  # an algebraic variable defined by equations
                d = sym.node
                declared = self.type_of(d.type, sym.scope)
                v = self._by_equations(d, sym.scope, declared)
            else:
                d = sym.node
                v = self.typer(sym.scope).expr(d.value)
                declared = self.type_of(d.type, sym.scope)
                if sym.what == "const" and not isinstance(v, Const):
                    raise error(f"the value of constant {d.name!r} cannot be computed statically", d.value.pos)
            check_value(v, declared, getattr(sym.node, "value", None) or
                        (sym.node if sym.what != "param" else sym.node[1]))
        finally:
            sym.busy = False
        sym.value = v
        return v

    def _by_equations(self, d: ast.AlgDecl, scope: Scope, declared: Type) -> Expr:
        """The value of algebraic variable ``d`` (declared without one) from its equation in ``scope``, or
        from one equation in every location of its automaton (an ``if`` over the locations)."""
        typer = self.typer(scope)
        own = [e for e in scope.decls if isinstance(e, ast.Equation) and e.name == d.name]
        per_loc = [[e for e in loc.equations if e.name == d.name] for loc in scope.locations]
        if len(own) > 1:
            raise error(f"algebraic variable {d.name!r} has more than one equation", own[1].pos)
        if own:
            if any(per_loc):
                raise error(f"algebraic variable {d.name!r} has an equation in its scope and in a location",
                            next(e for es in per_loc for e in es).pos)
            v = typer.expr(own[0].value)
            check_value(v, declared, own[0].value)
            return v
        if scope.kind != "automaton" or not scope.locations:
            raise error(f"algebraic variable {d.name!r} has no value and no equation", d.pos)
        values: list[Expr] = []
        for loc, es in zip(scope.locations, per_loc):
            if not es:
                raise error(f"algebraic variable {d.name!r} has no equation in location "
                            f"{loc.name or '(nameless)'!r} of {scope.name!r}", loc.pos)
            if len(es) > 1:
                raise error(f"algebraic variable {d.name!r} has more than one equation in location "
                            f"{loc.name or '(nameless)'!r}", es[1].pos)
            v = typer.expr(es[0].value)
            check_value(v, declared, es[0].value)
            values.append(v)
        out = values[-1]
        for li in range(len(values) - 2, -1, -1):
            out = fold("ite", (self._at(scope, li), values[li], out), declared if not isinstance(declared, IntT)
                       else IntT(None, None))
        return out

    def _check_equations(self, s: Scope) -> None:
        """Every equation defines an algebraic variable of its own scope that was declared without a value."""
        def check(e: ast.Equation) -> None:
            sym = s.symbols.get(e.name)
            if sym is None or sym.what != "alg" or sym.scope is not s or sym.node.value is not None:
                raise error(f"equation for {e.name!r}: not an algebraic variable declared without a value in "
                            f"{s.name or 'the specification'!r}", e.pos)
        for d in s.decls:
            if isinstance(d, ast.Equation):
                check(d)
        for loc in s.locations:
            for e in loc.equations:
                check(e)

    def type_of(self, t: ast.TypeSyn, scope: Scope) -> Type:
        if isinstance(t, ast.BoolTypeSyn):
            return BOOL
        if isinstance(t, ast.IntTypeSyn):
            if t.low is None:
                return IntT(None, None)
            typer = self.typer(scope)
            assert t.high is not None  # the syntax gives both bounds or none
            lo, hi = typer.int_constant(t.low), typer.int_constant(t.high)
            if lo > hi:
                raise error(f"empty integer range int[{lo}..{hi}]", t.pos)
            return IntT(lo, hi)
        if isinstance(t, ast.ListTypeSyn):
            n = self.typer(scope).int_constant(t.size)
            return ListT(self.type_of(t.element, scope), n)
        sym = self.lookup(t.name, scope, t.pos)
        if sym.what != "type":
            raise error(f"{t.name!r} is not a type", t.pos)
        if sym.value is None:
            if sym.busy:
                raise error(f"cyclic type definition {t.name!r}", t.pos)
            sym.busy = True
            sym.value = self.type_of(sym.node.type, sym.scope)
            sym.busy = False
        return sym.value

    def event_of(self, ref: ast.NameRef, scope: Scope) -> int:
        sym = self.lookup(ref.name, scope, ref.pos)
        if sym.what != "event":
            raise error(f"{ref.name!r} is not an event", ref.pos)
        return sym.value

    # -- phase 2/3: variables, automata, predicates ---------------------------------------------------------------
    def flatten(self) -> Efa:
        self.declare(self.root)
        automata_scopes = [s for s in self.scopes if s.kind == "automaton"]
        for s in automata_scopes:
            if not s.locations:
                raise error(f"automaton {s.name!r} has no locations", s.definition.pos)
            names = [loc.name for loc in s.locations]
            if len(names) > 1 and None in names:
                raise error(f"automaton {s.name!r}: only a single location may be nameless",
                            s.locations[names.index(None)].pos)
            if len(names) > 1:
                loc_t = EnumT(tuple(n for n in names if n is not None), s.name)  # none is None (checked above)
                self.aut_loc_var[id(s)] = len(self.variables)
                self.variables.append(Variable(s.name, "loc", loc_t, 0, len(names) - 1))
        for s in self.scopes:
            for d in s.decls:
                if isinstance(d, (ast.DiscDecl, ast.InputDecl)):
                    if isinstance(d, ast.DiscDecl) and s.kind != "automaton":
                        raise error("discrete variables must be declared in automata", d.pos)
                    t = self.type_of(d.type, s)
                    if isinstance(t, IntT) and t.low is None:
                        raise error(f"unsupported: variable {d.name!r} of unbounded type int", d.type.pos)
                    if isinstance(t, ListT):
                        raise error(f"unsupported: variable {d.name!r} of list type", d.type.pos)
                    lo, hi = (0, 1) if isinstance(t, BoolT) else (0, len(t.literals) - 1) \
                        if isinstance(t, EnumT) else (t.low, t.high)
                    assert lo is not None and hi is not None  # a bounded int (an IntT has both bounds or none)
                    s.symbols[d.name].value = len(self.variables)
                    kind = "disc" if isinstance(d, ast.DiscDecl) else "input"
                    self.variables.append(Variable(s.child_path(d.name), kind, t, lo, hi))
        efa = Efa(self.variables, self.events, [], [], [], [], [], {}, {})
        for s in automata_scopes:
            s.index = len(efa.automata)
            efa.automata.append(self._automaton(s, efa))
        self._expand_channels(efa)
        for s in self.scopes:
            self._scope_predicates(s, efa)
        for v_i, v in enumerate(self.variables):
            if v.kind == "input":
                ev = len(self.events)
                self.events.append((v.name, False))
                efa.automata.append(EfaAutomaton(v.name, "input", (None,), None, frozenset([ev]), frozenset(),
                                                 [EfaEdge(ev, 0, 0, TRUE, (), havoc=v_i)], ()))
        return efa

    def _automaton(self, s: Scope, efa: Efa) -> EfaAutomaton:
        kind = s.aut_kind
        assert kind is not None  # an automaton scope: the builder rejects automata without a supervisory kind
        typer = self.typer(s)
        loc_var = self.aut_loc_var.get(id(s))
        own = tuple(sym.value for sym in s.symbols.values()
                    if sym.what == "var" and isinstance(sym.node, ast.DiscDecl) and sym.scope is s)
        for v in own:
            self.variables[v].owner = len(efa.automata)
        edges: list[EfaEdge] = []
        init_loc: Expr = Const(0, BOOL)
        marked_loc: Expr = Const(0, BOOL)
        loc_names = [loc.name for loc in s.locations]
        for li, loc in enumerate(s.locations):
            at = self._at(s, li)
            if loc.initial is not None:
                init_loc = fold("or", (init_loc, fold("and", (at, typer.conjunction(loc.initial)), BOOL)), BOOL)
            if loc.marked is not None:
                marked_loc = fold("or", (marked_loc, fold("and", (at, typer.conjunction(loc.marked)), BOOL)), BOOL)
            for inv in loc.invariants:
                self._invariant(inv, s, efa, at)
            for e in loc.edges:
                guard = typer.conjunction(e.guards)
                received = None
                if "?" in e.comms:
                    ev = self.event_of(e.events[e.comms.index("?")], s)
                    received = self._received(ev, e.events[e.comms.index("?")])
                utyper = typer if received is None else Typer(typer.lookup, received, typer.call, typer.automaton)
                if e.target is None:
                    tgt = li
                elif e.target in loc_names:
                    tgt = loc_names.index(e.target)
                else:
                    raise error(f"unknown location {e.target!r} in automaton {s.name!r}", e.pos)
                updates = []
                seen = set()
                for a in e.updates:
                    sym = self.lookup(a.target.name, s, a.target.pos)
                    if sym.what != "var" or self.variables[sym.value].kind != "disc":
                        raise error(f"cannot assign {a.target.name!r}: not a discrete variable", a.target.pos)
                    if sym.value not in own:
                        raise error(f"cannot assign {a.target.name!r}: a discrete variable may only be assigned "
                                    f"by its own automaton", a.target.pos)
                    if sym.value in seen:
                        raise error(f"variable {a.target.name!r} assigned twice on one edge", a.target.pos)
                    seen.add(sym.value)
                    val = utyper.expr(a.value)
                    var = self.variables[sym.value]
                    if not compatible(val.type, var.type):
                        raise error(f"type error: cannot assign {val.type} to {a.target.name!r} of type {var.type}",
                                    a.value.pos)
                    updates.append((sym.value, val))
                for j, ev_ref in enumerate(e.events):
                    ev = self.event_of(ev_ref, s)
                    comm = e.comms[j] if e.comms else None
                    if comm is None:
                        edges.append(EfaEdge(ev, li, tgt, guard, tuple(updates)))
                        continue
                    self._communication(s, ev, ev_ref, comm, e.sent[j], EfaEdge(ev, li, tgt, guard, tuple(updates)),
                                        typer, len(efa.automata))
        alphabet = {e.event for e in edges}
        monitors: set[int] = set()
        for d in s.decls:
            if isinstance(d, ast.EventSet):
                if d.kind == "alphabet":
                    declared = {self.event_of(r, s) for r in d.events or ()}
                    extra = alphabet - declared
                    if extra:
                        raise error(f"automaton {s.name!r}: edge event {self.events[min(extra)][0]!r} is not in its "
                                    f"alphabet", d.pos)
                    alphabet = declared
        for d in s.decls:
            if isinstance(d, ast.EventSet) and d.kind == "monitor":
                mons = alphabet if d.events is None else {self.event_of(r, s) for r in d.events}
                if not mons <= alphabet:
                    raise error(f"automaton {s.name!r}: monitored event not in its alphabet", d.pos)
                monitors |= mons
        if kind == "supervisor":
            unc = [self.events[e][0] for e in sorted(alphabet) if not self.events[e][1]]
            if unc:
                raise error(f"unsupported: supervisor automaton {s.name!r} with uncontrollable event {unc[0]!r}",
                            s.definition.pos)
        efa.initial.append(init_loc)
        efa.marked.append(marked_loc)
        return EfaAutomaton(s.name, kind, tuple(loc_names), loc_var, frozenset(alphabet), frozenset(monitors),
                            edges, own)

    # -- channels --------------------------------------------------------------------------------------------------
    def _received(self, ev: int, ref: ast.NameRef) -> Expr:
        """The placeholder for ``?`` on a receiving edge of channel ``ev`` (variable -1 of its data type)."""
        if ev not in self.channels:
            raise error(f"cannot receive on {ref.name!r}: not a channel (an event with a data type)", ref.pos)
        d, scope = self.channels[ev]
        if d.data is None:
            return VarRef(-1, BOOL)  # void: a ``?`` in the updates is reported by the type checks below
        return VarRef(-1, self.type_of(d.data, scope))

    def _communication(self, s: Scope, ev: int, ref: ast.NameRef, comm: str, sent: ast.Expr | None,
                       edge: EfaEdge, typer: Typer, aut: int) -> None:
        """Record a send (``!``) or receive (``?``) edge of channel ``ev`` for :meth:`_expand_channels`."""
        if ev not in self.channels:
            raise error(f"cannot {'send' if comm == '!' else 'receive'} on {ref.name!r}: not a channel (an event "
                        f"with a data type)", ref.pos)
        if s.aut_kind != "plant":
            raise error(f"unsupported: channel communication (send/receive) in a {s.aut_kind} automaton", ref.pos)
        d, scope = self.channels[ev]
        value = None
        if comm == "!":
            if d.data is None and sent is not None:
                raise error(f"channel {ref.name!r} is void: it sends no value", sent.pos)
            if d.data is not None:
                if sent is None:
                    raise error(f"sending on channel {ref.name!r} needs a value ({ref.name}!value)", ref.pos)
                value = typer.expr(sent)
                want = self.type_of(d.data, scope)
                if not compatible(value.type, want):
                    raise error(f"type error: sending {value.type} over channel {ref.name!r} of type {want}",
                                sent.pos)
        elif d.data is None:
            for _v, u in edge.updates:
                if -1 in support(u):
                    raise error(f"channel {ref.name!r} is void: there is no received value", ref.pos)
        self.comm.setdefault(ev, []).append((comm, aut, edge, value, ref.pos))

    def _expand_channels(self, efa: Efa) -> None:
        """Channels as ESCET's linearization sees them: each transition of channel c has one sender edge,
        one receiving automaton (a different one) and every automaton that synchronises on c. Each
        (sender edge, receiver automaton) pair becomes an event of its own, named ``c!sender?receiver`` when
        there are several (the first keeps c's index), on which the sender takes just that edge, the receiver any
        of its receiving edges (``?`` replaced by the sent value) and each synchronising automaton any of its
        c-edges."""
        for ev, comms in sorted(self.comm.items()):
            syncers = [i for i, a in enumerate(efa.automata) if ev in a.alphabet]
            for _k, a_i, _e, _v, pos in comms:
                if a_i in syncers:
                    raise error(f"unsupported: automaton {efa.automata[a_i].name!r} both synchronises on and "
                                f"sends or receives over channel {self.events[ev][0]!r}", pos)
            senders = [(a, e, v) for k, a, e, v, _p in comms if k == "!"]
            receivers: dict[int, list[EfaEdge]] = {}
            for k, a, e, _v, _p in comms:
                if k == "?":
                    receivers.setdefault(a, []).append(e)
            variants = [(a, e, v, b) for a, e, v in senders for b in receivers if b != a]
            if not variants:  # no sender/receiver pair: the channel never communicates
                a = efa.automata[comms[0][1]]
                a.alphabet = a.alphabet | {ev}
                continue
            if self.events[ev][1] and len(variants) > 1:
                self._check_channel_determinism(efa, ev, variants, receivers, syncers, comms[0][4])
            base, controllable = self.events[ev]
            labels: list[str] = []
            for a, _e, _v, b in variants:  # ``c!sender?receiver`` (no CIF name has ``!``; the writer cuts it off)
                label = f"{base}!{efa.automata[a].name}?{efa.automata[b].name}"
                k = 1
                while (label if k == 1 else f"{label}#{k}") in labels:
                    k += 1
                labels.append(label if k == 1 else f"{label}#{k}")
            pairs = self.channel_pairs.setdefault(ev, [])
            for j, (a, e, v, b) in enumerate(variants):
                pairs.append(ev if j == 0 else len(self.events))
                if len(variants) > 1:
                    label = labels[j]
                    rb_ = efa.automata[b]
                    self.channel_enabling[ev if j == 0 else len(self.events)] = Op("and", (
                        Op("and", (efa.automata[a].at(e.source), e.guard), BOOL),
                        any_of([Op("and", (rb_.at(r.source), r.guard), BOOL) for r in receivers[b]])), BOOL)
                if j == 0:
                    eid = ev
                    if len(variants) > 1:
                        self.events[ev] = (label, controllable)
                else:
                    eid = len(self.events)
                    self.events.append((label, controllable))
                    for table in (efa.plant_needs, efa.requirement_needs):
                        if ev in table:
                            table[eid] = list(table[ev])
                    for i in syncers:
                        sy = efa.automata[i]
                        sy.edges.extend(EfaEdge(eid, x.source, x.target, x.guard, x.updates)
                                        for x in list(sy.edges) if x.event == ev)
                        sy.alphabet = sy.alphabet | {eid}
                        if ev in sy.monitors:
                            sy.monitors = sy.monitors | {eid}
                sa = efa.automata[a]
                sa.edges.append(EfaEdge(eid, e.source, e.target, e.guard, e.updates))
                sa.alphabet = sa.alphabet | {eid}
                rb = efa.automata[b]
                for r in receivers[b]:
                    ups = r.updates if v is None else tuple((x, substitute(u, -1, v)) for x, u in r.updates)
                    rb.edges.append(EfaEdge(eid, r.source, r.target, r.guard, ups))
                rb.alphabet = rb.alphabet | {eid}

    def _check_channel_determinism(self, efa: Efa, ev: int, variants: list, receivers: dict, syncers: list,
                                   pos: ast.Pos) -> None:
        """ESCET rejects controllable events whose linearized edges overlap; for a channel, two sender/receiver
        pairs that can both communicate in one state are such an overlap (the supervisor could not tell them
        apart: it has one guard per event). Checked with BDDs over the model's variables."""
        from symsup.symbolic.backend import make_backend
        from symsup.symbolic.encoding import Encoding

        def enabled(a: int, edges: list[EfaEdge]) -> Expr:
            aut = efa.automata[a]
            return any_of([Op("and", (aut.at(x.source), x.guard), BOOL) for x in edges])

        sync: Expr = TRUE
        for i in syncers:
            sy = efa.automata[i]
            if ev not in sy.monitors:
                sync = Op("and", (sync, enabled(i, [x for x in sy.edges if x.event == ev])), BOOL)
        guards = [Op("and", (Op("and", (enabled(a, [e]), enabled(b, receivers[b])), BOOL), sync), BOOL)
                  for a, e, _v, b in variants]
        probe = Efa(self.variables, self.events, [], [], [], [], [], {}, {})
        enc = Encoding(probe, list(range(len(self.variables))))
        bdd = make_backend("cudd" if _has_cudd() else "autoref", enc.variables)
        enc.bind(bdd)
        valid = enc.valid()
        preds = [enc.pred(g) & valid for g in guards]
        for i in range(len(preds)):
            for j in range(i + 1, len(preds)):
                if (preds[i] & preds[j]) != bdd.false:
                    names = [efa.automata[x].name for x in (variants[i][0], variants[i][3], variants[j][0],
                                                            variants[j][3])]
                    raise error(f"unsupported: nondeterministic controllable channel {self.events[ev][0]!r} (sender "
                                f"{names[0]!r} to {names[1]!r} and sender {names[2]!r} to {names[3]!r} can both "
                                f"communicate in one state)", pos)

    def _scope_predicates(self, s: Scope, efa: Efa) -> None:
        typer = self.typer(s)
        self._check_equations(s)
        for d in s.decls:
            if isinstance(d, ast.Predicates):
                (efa.initial if d.kind == "initial" else efa.marked).append(typer.conjunction(d.preds))
            elif isinstance(d, ast.Invariant):
                self._invariant(d, s, efa, TRUE)
            elif isinstance(d, ast.DiscDecl):
                v = s.symbols[d.name].value
                var = self.variables[v]
                ref = VarRef(v, var.type)
                if d.init is None:
                    efa.initial.append(Op("eq", (ref, Const(_default(var), var.type)), BOOL))
                elif d.init:
                    cond: Expr = Const(0, BOOL)
                    for e in d.init:
                        val = typer.expr(e)
                        if not compatible(val.type, var.type):
                            raise error(f"type error: initial value of type {val.type} for {d.name!r} of type "
                                        f"{var.type}", e.pos)
                        if isinstance(val, Const) and not var.low <= val.as_int() <= var.high:
                            raise error(f"initial value {val.value} of {d.name!r} is out of range {var.type}", e.pos)
                        cond = fold("or", (cond, fold("eq", (ref, val), BOOL)), BOOL)
                    efa.initial.append(cond)
            elif isinstance(d, (ast.ConstDecl, ast.AlgDecl)):
                self._computed(s.symbols[d.name], ast.NameRef(d.name, d.pos))  # type-check unused ones too

    def _invariant(self, inv: ast.Invariant, s: Scope, efa: Efa, at: Expr) -> None:
        if inv.kind == "supervisor":
            raise error("unsupported: supervisor invariant", inv.pos)
        pred = self.typer(s).predicate(inv.pred)
        if not inv.events:
            (efa.plant_invariants if inv.kind == "plant" else efa.requirement_invariants).append(
                fold("=>", (at, pred), BOOL))
            return
        table = efa.plant_needs if inv.kind == "plant" else efa.requirement_needs
        for r in inv.events:
            ev = self.event_of(r, s)
            for pair in self.channel_pairs.get(ev, [ev]):  # a split channel: every (sender, receiver) pair
                table.setdefault(pair, []).append(fold("=>", (at, pred), BOOL))


def check_value(v: Expr, declared: Type, src: Any) -> None:
    """A constant or algebraic value must fit its declared type (ranges checked where the value is known)."""
    pos = src.pos if hasattr(src, "pos") else ast.Pos(None, None, None)
    if not compatible(v.type, declared):
        raise error(f"type error: value of type {v.type} for declared type {declared}", pos)
    if isinstance(v, Const) and isinstance(declared, IntT) and declared.low is not None:
        assert declared.high is not None  # an IntT has both bounds or none
        if not declared.low <= v.as_int() <= declared.high:
            raise error(f"value {v.value} is out of range {declared}", pos)


def _default(var: Variable) -> int:
    if isinstance(var.type, IntT):
        return min(range(var.low, var.high + 1), key=abs)
    return 0


def load_specification(path: Path) -> tuple[ast.Specification, list[ast.Specification]]:
    """Parse ``path`` and everything it imports (each file once); the imported declarations are spliced in
    where their ``import`` stands. Returns the merged specification and the list of files read."""
    files: list[ast.Specification] = []
    seen: set[Path] = set()

    def read(p: Path, at: ast.Pos | None) -> ast.Specification:
        try:
            text = p.read_text(encoding="utf-8", errors="strict")
        except (OSError, UnicodeDecodeError) as exc:
            if at is None:
                reason = (exc.strerror if isinstance(exc, OSError) else
                          f"not UTF-8 text (byte {exc.start}: {exc.reason})")
                raise InputError(f"cannot read: {reason}", str(p)) from None
            raise error(f"cannot import {str(p)!r}: {exc.__class__.__name__}", at) from None
        try:
            spec = parse_specification(text, str(p))
        except InputError as exc:
            if at is None and (p.suffix == ".gen" or text.lstrip().startswith("<")):
                exc.message += (" (this looks like a libFAUDES .gen automaton, not a CIF model: give .gen files "
                                "as --plant P.gen ... --spec E.gen ...)")
            raise
        files.append(spec)
        return spec

    def expand(decls: tuple, base: Path) -> tuple:
        out: list = []
        for d in decls:
            if isinstance(d, ast.Import):
                if ":" in d.path or d.path.startswith("/"):
                    raise error(f"unsupported: import of {d.path!r} (only relative CIF file imports)", d.pos)
                target = (base / d.path).resolve()
                if target in seen:
                    continue
                seen.add(target)
                out.extend(expand(read(target, d.pos).decls, target.parent))
            elif isinstance(d, ast.Group) and d.params is None:
                out.append(ast.Group(d.name, expand(d.decls, base), d.pos, None))
            else:
                out.append(d)
        return tuple(out)

    path = Path(path)
    top = read(path, None)
    seen.add(path.resolve())
    merged = ast.Specification(top.file, top.text, expand(top.decls, path.resolve().parent))
    return merged, files


def resolve(spec: ast.Specification) -> Efa:
    """The flat EFA of a (merged) specification; raises InputError on any resolution or type error."""
    return Resolver(spec).flatten()


def resolve_with_channels(spec: ast.Specification) -> tuple[Efa, dict[int, Expr]]:
    """:func:`resolve`, and for each event a channel was split into (``c!sender?receiver``) the condition
    under which its sender edge and its receiver can move (the writer tells the pairs apart by it)."""
    r = Resolver(spec)
    efa = r.flatten()
    return efa, r.channel_enabling


def _has_cudd() -> bool:
    try:
        import dd.cudd  # noqa: F401
    except ImportError:  # pragma: no cover - depends on the installation
        return False
    return True
