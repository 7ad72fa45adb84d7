"""A supervisory control problem: plant components G1..Gn and specification components E1..Em.

G = G1 ‖ … ‖ Gn (synchronous product) and E = E1 ‖ … ‖ Em over the plant alphabet Σ: every specification event
must be a plant event, and plant events outside a specification's alphabet are self-looped in it (they are
neither required nor forbidden by it).  An event's controllability must agree across all components.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from collections.abc import Sequence

from symsup.errors import InputError
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import TRUE, Const, Efa, EfaAutomaton, EfaEdge, EnumT, Expr, Op, Variable, VarRef, any_of, BOOL


@dataclass(frozen=True, eq=False)
class Problem:
    """Plant and specification components; checked on construction."""

    plants: tuple[Automaton, ...]
    specs: tuple[Automaton, ...]

    def __init__(self, plants: Sequence[Automaton], specs: Sequence[Automaton] = ()) -> None:
        object.__setattr__(self, "plants", tuple(plants))
        object.__setattr__(self, "specs", tuple(specs))
        if not self.plants:
            raise InputError("no plant automaton given")
        kind: dict[str, tuple[bool, str]] = {}
        for a in self.components:
            for e in a.events:
                prev = kind.setdefault(e.name, (e.controllable, a.name))
                if prev[0] != e.controllable:
                    c = {True: "controllable", False: "uncontrollable"}
                    raise InputError(f"event {e.name!r} is {c[prev[0]]} in {prev[1]!r} but "
                                     f"{c[e.controllable]} in {a.name!r}")
        plant_events = {e.name for p in self.plants for e in p.events}
        for s in self.specs:
            extra = [e.name for e in s.events if e.name not in plant_events]
            if extra:
                raise InputError(f"specification {s.name!r} uses events that no plant has: "
                                 f"{', '.join(sorted(extra))}")

    @property
    def components(self) -> tuple[Automaton, ...]:
        """Plants then specifications: the order of the product's state tuple."""
        return self.plants + self.specs

    @cached_property
    def events(self) -> tuple[Event, ...]:
        """Σ: the union of the plant alphabets, in order of first appearance."""
        seen: dict[str, Event] = {}
        for p in self.plants:
            for e in p.events:
                seen.setdefault(e.name, e)
        return tuple(seen.values())

    @cached_property
    def event_index(self) -> dict[str, int]:
        return {e.name: i for i, e in enumerate(self.events)}

    @cached_property
    def efa(self) -> Efa:
        """The problem as an EFA under Ramadge–Wonham semantics: component i (``components`` order) is automaton
        i with location variable i (its states, 0..|Q_i|−1), of kind plant or requirement, alphabet Σ_i and
        one unguarded edge per transition; no monitors, so a requirement without a σ-edge blocks σ.  Events are
        ``events`` in order, so state tuples and event indices mean the same in both forms."""
        index = self.event_index
        variables: list[Variable] = []
        automata: list[EfaAutomaton] = []
        initial: list[Expr] = []
        marked: list[Expr] = []
        for i, a in enumerate(self.components):
            t = EnumT(a.states, a.name)
            variables.append(Variable(a.name, "loc", t, 0, a.num_states - 1, owner=i))
            ev = [index[e.name] for e in a.events]
            edges = [EfaEdge(ev[e], s, d, TRUE, ()) for s, e, d in a.transitions]
            kind = "plant" if i < len(self.plants) else "requirement"
            automata.append(EfaAutomaton(a.name, kind, a.states, i, frozenset(ev), frozenset(), edges, ()))
            at = [Op("eq", (VarRef(i, t), Const(q, t)), BOOL) for q in sorted(a.marked)]
            initial.append(Op("eq", (VarRef(i, t), Const(a.initial, t)), BOOL))
            marked.append(TRUE if len(a.marked) == a.num_states else any_of(at))
        return Efa(variables, [(e.name, e.controllable) for e in self.events], automata, initial, marked,
                   [], [], {}, {})
