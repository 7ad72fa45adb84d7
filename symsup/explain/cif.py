"""Explanations for CIF models: the explicit engine's enumerated state graph of the model as the system.

A state is one value per state variable of the flat EFA (location variables of automata with several
locations, discrete and input variables), written ``name=value,...`` with absolute names: ``p1=left`` (an
automaton and one of its locations), ``agv.x=3``, ``b=true``, ``e=LIT`` (an enumeration literal).  A partial
assignment is enough when it matches exactly one reachable state.

**Minimal behaviour in a CIF model**: top-level automata named ``minimal_*`` (and those named by
``--minimal NAME ...``) are taken out of the specification before resolution; A is made of the named ones, or
else of all the ``minimal_*`` ones, read as plain automata over
the model's events (locations, ``initial;``/``marked;``, edges with events and ``goto``; no guards, updates
or declarations); A is the closed language of their synchronous product.  Without them, the model is the
same as for ``symsup synth``.

The regions (supC's fixpoint C, the uncontrollable layers to D_viol / D_block) are computed on the enumerated
graph for both engines; X, the states of S/G, comes from the supervisor itself (a set of rows, or the
symbolic supervisor's BDD evaluated per state), so the two engines' supervisors are checked against each other
whenever both are explained.
"""
from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from symsup.model.efa import INFIX_TEXT, BoolT, Const, Efa, EnumT, Expr, VarRef
from symsup.explicit.evaluate import evaluate, holds_all as _all, move
from symsup.explicit.statespace import explore
from symsup.cif.minimal import MINIMAL_PREFIX
from symsup.cif.model import CifModel
from symsup.supervisor import Supervisor
from symsup.errors import InputError
from symsup.explain import disabled, minimal
from symsup.explain.blocking import blocking_witness
from symsup.explain.explicit import ExplicitRegions
from symsup.explain.result import Explanation, MinimalResult, StateNames, Trace
from symsup.model.automaton import Automaton, Event

State = tuple[int, ...]


# -- the system --------------------------------------------------------------------------------------------------
def expr_text(e: Expr, efa: Efa) -> str:
    """A CIF-like rendering of an EFA expression (for requirement invariants in answers)."""
    if isinstance(e, Const):
        return value_text(e.type, int(e.value)) if isinstance(e.value, (int, np.integer)) else str(e.value)
    if isinstance(e, VarRef):
        return efa.variables[e.var].name
    if e.op in ("=>", "and") and isinstance(e.args[0], Const) and e.args[0].value == 1:
        return expr_text(e.args[1], efa)  # an invariant of a location that always holds: "true => p"
    args = [expr_text(x, efa) for x in e.args]
    if e.op in INFIX_TEXT and len(args) == 2:
        return f"({args[0]} {INFIX_TEXT[e.op]} {args[1]})"
    if e.op == "not":
        return f"not {args[0]}"
    if e.op == "neg":
        return f"-{args[0]}"
    if e.op == "ite":
        return f"(if {args[0]}: {args[1]} else {args[2]} end)"
    return f"{e.op}({', '.join(args)})"


def value_text(t, x: int) -> str:
    if isinstance(t, BoolT):
        return "true" if x else "false"
    if isinstance(t, EnumT):
        return t.literals[x]
    return str(x)


class CifSystem:
    """The reachable states of a CIF model (plant and requirement moves that are allowed), stepped one state at
    a time, with the same interface as :class:`symsup.explain.system.ProductSystem`."""

    def __init__(self, model: CifModel, max_states: int | None = None) -> None:
        efa = model.efa
        self.model, self.efa = model, efa
        self.events = [Event(n, c) for n, c in efa.events]
        self.event_index = {n: i for i, (n, _) in enumerate(efa.events)}
        self.uncontrollable = [e for e, (_, c) in enumerate(efa.events) if not c]
        self.enumeration, self.graph = explore(efa, max_states=max_states)
        g = self.graph
        self.root = g.num_states - 1
        self.rows: list[State] = [tuple(r) for r in self.enumeration.states.tolist()]
        self.index = {r: i for i, r in enumerate(self.rows)}
        self._succ: dict[tuple[int, int], list[int]] = {}
        for s, e, d in zip(g.src.tolist(), g.event.tolist(), g.dst.tolist()):
            if s != self.root:
                lst = self._succ.setdefault((s, e), [])
                if d not in lst:
                    lst.append(d)
        self.initials = [int(i) for i in dict.fromkeys(self.enumeration.initial_index.tolist())]
        self.initial: State | None = self.rows[self.initials[0]] if self.initials else None
        self.names_of = [v.name for v in efa.variables]

    # -- the graph the explicit regions work on -------------------------------------------------------------------
    def product_graph(self):
        return self.index, self.graph

    # -- stepping ------------------------------------------------------------------------------------------------
    def event(self, name: str) -> int:
        try:
            return self.event_index[name]
        except KeyError:
            raise InputError(f"unknown event {name!r} (not an event of the model; use absolute names)") from None

    def _i(self, q: State) -> int:
        try:
            return self.index[tuple(q)]
        except KeyError:
            raise InputError(f"state {self.label(q)} is not reachable in the uncontrolled model") from None

    def steps(self, q: State, e: int) -> list[State]:
        return [self.rows[d] for d in self._succ.get((self._i(q), e), [])]

    def step(self, q: State, e: int) -> State | None:
        out = self.steps(q, e)
        if len(out) > 1:
            raise InputError(f"event {self.events[e].name!r} has several successors at {self.label(q)} "
                             f"(an input variable or nondeterministic plant): not supported here")
        return out[0] if out else None

    def successors(self, q: State) -> list[tuple[int, State]]:
        i = self._i(q)
        return [(e, self.rows[d]) for e in range(len(self.events)) for d in self._succ.get((i, e), [])]

    def marked(self, q: State) -> bool:
        return bool(self.graph.marked[self._i(q)])

    def _analyse(self, q: State, e: int) -> tuple[list[str], list[str]]:
        """(why the plant cannot do σ_e at q, why the requirements forbid it) — both empty: allowed."""
        efa, en = self.efa, self.enumeration
        st = np.array([q], dtype=np.int64)
        opts = en.event_options[e]
        if not opts:
            return ["no automaton has it in its alphabet"], []
        plants: list[str] = []
        specs: list[str] = []
        if not _all(efa.plant_needs.get(e, []), st)[0]:
            plants.append("a plant state/event exclusion invariant")
        enabled: dict[int, bool] = {}
        for per_aut in opts:
            aut = efa.automata[per_aut[0].automaton]
            any_edge = False
            for o in per_aut:
                if o.edge is not None:
                    ok = bool(evaluate(aut.at(o.edge.source), st)[0]) and bool(evaluate(o.edge.guard, st)[0])
                    enabled[id(o)] = ok
                    any_edge |= ok
            for o in per_aut:
                if o.edge is None:
                    enabled[id(o)] = not any_edge
            if not any(enabled[id(o)] for o in per_aut):
                plants.append(aut.name)
            elif aut.kind == "requirement" and not any_edge and all(o.violates for o in per_aut
                                                                      if enabled[id(o)]):
                specs.append(aut.name)
        if plants:
            return plants, []
        if not _all(efa.requirement_needs.get(e, []), st)[0]:
            specs.append("a requirement state/event exclusion invariant")
        low, high = en.low, en.low + en.size
        exists = allowed = False
        out_of_range = False
        for combo in itertools.product(*opts):
            if not all(enabled[id(o)] for o in combo):
                continue
            tgt, havoc = move(efa, combo, st)
            if havoc is not None:
                v = efa.variables[havoc]
                vals = [x for x in range(v.low, v.high + 1) if x != q[havoc]]
                tgt = np.repeat(tgt, len(vals), axis=0)
                tgt[:, havoc] = vals
            error = ((tgt < low) | (tgt >= high)).any(axis=1)
            ex = error | _all(efa.plant_invariants, tgt)
            exists |= bool(ex.any())
            ok = ex & ~error & (not any(o.violates for o in combo))
            out_of_range |= bool((ex & error).any())
            allowed |= bool(ok.any())
        if not exists:
            return ["a plant invariant (every target violates one)"], []
        if not specs and not allowed:
            specs.append("an update out of its variable's range" if out_of_range else "the requirements")
        return [], specs

    def plant_blockers(self, q: State, e: int) -> list[str]:
        return self._analyse(q, e)[0]

    def spec_blockers(self, q: State, e: int) -> list[str]:
        return self._analyse(q, e)[1]

    def violations(self, q: State) -> list[tuple[str | None, list[str]]]:
        """(σ ∈ Σu the plant can do but the requirements forbid, why) …, then (None, [failed requirement
        invariants]) when a requirement state invariant does not hold at q."""
        out: list[tuple[str | None, list[str]]] = []
        for e in self.uncontrollable:
            plants, specs = self._analyse(q, e)
            if not plants and specs:
                out.append((self.events[e].name, specs))
        st = np.array([q], dtype=np.int64)
        failed = [expr_text(x, self.efa) for x in self.efa.requirement_invariants if not evaluate(x, st)[0]]
        if failed:
            out.append((None, failed))
        return out

    # -- names ---------------------------------------------------------------------------------------------------
    def names(self, q: State) -> StateNames:
        return tuple((v.name, value_text(v.type, x)) for v, x in zip(self.efa.variables, q))

    def label(self, q: State) -> str:
        return ",".join(f"{n}={s}" for n, s in self.names(q)) or "(the only state)"

    def trace(self, start: State, steps: Sequence[tuple[int, State]]) -> Trace:
        return Trace(tuple(self.events[e].name for e, _ in steps),
                     tuple(self.names(q) for q in [start] + [d for _, d in steps]))

    def parse_state(self, text: str) -> State:
        """A reachable state from ``name=value,...`` (absolute variable or automaton names); a partial
        assignment must match exactly one reachable state."""
        variables = self.efa.variables
        by_name = {v.name: i for i, v in enumerate(variables)}
        given: dict[int, int] = {}
        for part in (p.strip() for p in text.split(",")):
            if not part:
                continue
            if "=" not in part:
                raise InputError(f"state {text!r}: {part!r} is not name=value")
            name, value = (s.strip() for s in part.split("=", 1))
            if name not in by_name:
                known = ", ".join(v.name for v in variables[:12]) + (", ..." if len(variables) > 12 else "")
                raise InputError(f"state {text!r}: unknown variable or automaton {name!r} (the state variables "
                                 f"are: {known or 'none'})")
            i = by_name[name]
            if i in given:
                raise InputError(f"state {text!r}: {name} is given twice")
            given[i] = self._value(variables[i], value, text)
        rows = self.enumeration.states
        match = np.ones(len(rows), dtype=bool)
        for i, x in given.items():
            match &= rows[:, i] == x
        hits = np.flatnonzero(match)
        if len(hits) == 0:
            raise InputError(f"state {text!r}: no reachable state of the uncontrolled model has these values")
        if len(hits) > 1:
            free = [variables[i].name for i in range(len(variables))
                    if i not in given and len(np.unique(rows[hits, i])) > 1]
            raise InputError(f"state {text!r}: {len(hits)} reachable states match; also give "
                             f"{', '.join(free[:8])}{', ...' if len(free) > 8 else ''}")
        return self.rows[int(hits[0])]

    @staticmethod
    def _value(v, value: str, text: str) -> int:
        t = v.type
        if isinstance(t, BoolT):
            if value not in ("true", "false"):
                raise InputError(f"state {text!r}: {v.name} is a boolean (true or false), not {value!r}")
            return int(value == "true")
        if isinstance(t, EnumT):
            if value not in t.literals:
                what = "location" if v.kind == "loc" else "value"
                raise InputError(f"state {text!r}: {v.name} has no {what} {value!r} (one of "
                                 f"{', '.join(t.literals)})")
            return t.literals.index(value)
        try:
            x = int(value)
        except ValueError:
            raise InputError(f"state {text!r}: {v.name} is an integer, not {value!r}") from None
        if not v.low <= x <= v.high:
            raise InputError(f"state {text!r}: {v.name}={x} is outside {v.low}..{v.high}")
        return x


# -- the explainer -----------------------------------------------------------------------------------------------
class CifExplainer:
    """Questions about the supervisor of a CIF model (same answers as :class:`symsup.explain.Explainer`)."""

    def __init__(self, model: CifModel, supervisor: Supervisor, system: CifSystem | None = None) -> None:
        self.model, self.supervisor = model, supervisor
        self.system = system or CifSystem(model)
        self.regions = ExplicitRegions(self.system, contains=supervisor.contains)

    def _single_initial(self) -> None:
        if len(self.system.initials) != 1:
            raise InputError(f"the model has {len(self.system.initials)} initial states; this question needs "
                             f"exactly one")

    def check_minimal(self, automata: Sequence[Automaton]) -> MinimalResult:
        if not automata:
            raise InputError(f"no minimal behaviour: the model has no top-level automaton named "
                             f"{MINIMAL_PREFIX}* (or name them after --minimal)")
        self._single_initial()
        return minimal.check_minimal(self.system, self.regions, self.supervisor.empty, automata)

    def why_disabled(self, state: str | None, event: str | None) -> Explanation:
        if self.supervisor.empty:
            if not self.system.initials:
                return Explanation("empty", "the model has no initial state")
        return disabled.why_disabled(self.system, self.regions, self.supervisor.empty, state, event)

    def why_removed(self, state: str) -> Explanation:
        return disabled.why_removed(self.system, self.regions, state)


def why_blocking_cif(system: CifSystem) -> Explanation:
    """A deadlock or livelock witness of the uncontrolled model (plant and requirements together)."""
    g = system.graph
    rows: list = system.rows + [None]
    return blocking_witness(system, rows, g.src, g.event, g.dst, g.marked, system.root, root=True)
