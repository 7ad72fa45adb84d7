"""The one intermediate model both engines work on: flat extended finite automata (EFA), with a typed
expression IR.

Every state variable is integer coded: booleans as 0/1, enumeration literals and locations by their index,
integers by value, with the domain ``low..high``. A state of the EFA is one value per variable (the order of
:attr:`Efa.variables`). Automata are plants, requirements, supervisors or input-variable automata; each event
σ has per-automaton edges (location, guard, updates), and the model has initial, marked and invariant
predicates. Two front ends compile into it: :meth:`symsup.model.problem.Problem.efa` (plain automata under
Ramadge–Wonham semantics: one location variable per component, a requirement without a σ-edge blocks σ) and
:mod:`symsup.cif.resolve` (CIF, after resolution and type checks).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import SupportsInt, cast


# -- types ---------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BoolT:
    def __str__(self) -> str:
        return "bool"


@dataclass(frozen=True)
class IntT:
    low: int | None  # None: unbounded
    high: int | None

    def __str__(self) -> str:
        return "int" if self.low is None else f"int[{self.low}..{self.high}]"


@dataclass(frozen=True)
class EnumT:
    literals: tuple[str, ...]
    scope: str = field(default="", compare=False)  # dotted path of the declaring scope ("" is the root)

    def __str__(self) -> str:
        return f"enum({', '.join(self.literals)})"


@dataclass(frozen=True)
class ListT:
    element: Type
    size: int

    def __str__(self) -> str:
        return f"list[{self.size}] {self.element}"


Type = BoolT | IntT | EnumT | ListT
BOOL = BoolT()


def compatible(a: Type, b: Type) -> bool:
    """Values of ``a`` and ``b`` may be compared or assigned (integer ranges aside)."""
    if isinstance(a, IntT) and isinstance(b, IntT):
        return True
    if isinstance(a, ListT) and isinstance(b, ListT):
        return a.size == b.size and compatible(a.element, b.element)
    return a == b


# -- expressions ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Const:
    value: object  # int (bool 0/1, enum index) or tuple for lists
    type: Type

    def as_int(self) -> int:
        """``int(value)``: the value of a scalar constant (an integer, bool 0/1 or enum index)."""
        return int(cast(SupportsInt, self.value))

    def items(self) -> tuple[object, ...]:
        """The element values of a list constant."""
        return cast(tuple, self.value)


@dataclass(frozen=True, eq=False)
class VarRef:
    var: int
    type: Type


@dataclass(frozen=True, eq=False)
class Op:
    """``op`` is one of: not and or => <=> eq ne lt le gt ge add sub mul div mod neg ite min max abs."""

    op: str
    args: tuple[Expr, ...]
    type: Type


Expr = Const | VarRef | Op

#: The CIF operator of each binary ``Op`` (for writing expressions back as CIF text).
INFIX_TEXT = {"and": "and", "or": "or", "=>": "=>", "<=>": "<=>", "eq": "=", "ne": "!=", "lt": "<", "le": "<=",
              "gt": ">", "ge": ">=", "add": "+", "sub": "-", "mul": "*", "div": "div", "mod": "mod"}

TRUE = Const(1, BOOL)
FALSE = Const(0, BOOL)


def support(e: Expr) -> set[int]:
    """The variables ``e`` reads."""
    if isinstance(e, VarRef):
        return {e.var}
    if isinstance(e, Op):
        out: set[int] = set()
        for a in e.args:
            out |= support(a)
        return out
    return set()


def conjuncts(es: list[Expr]) -> list[Expr]:
    """The conjuncts of ``es`` (nested ``and`` split, constant true dropped)."""
    out = []
    stack = list(es)
    while stack:
        e = stack.pop()
        if isinstance(e, Op) and e.op == "and":
            stack.extend(e.args)
        elif not (isinstance(e, Const) and e.value):
            out.append(e)
    return out


def int_range(e: Expr, efa: Efa) -> tuple[int, int]:
    """An interval that contains every value of the integer (or coded) expression ``e``."""
    if isinstance(e, Const):
        return e.as_int(), e.as_int()
    if isinstance(e, VarRef):
        v = efa.variables[e.var]
        return v.low, v.high
    if isinstance(e.type, (BoolT, EnumT)) or e.op in ("eq", "ne", "lt", "le", "gt", "ge", "not", "and", "or",
                                                        "=>", "<=>"):
        if isinstance(e.type, EnumT):
            return 0, len(e.type.literals) - 1
        return 0, 1
    rs = [int_range(a, efa) for a in e.args]
    if e.op == "ite":
        lo = min(r[0] for r in rs[1:])
        hi = max(r[1] for r in rs[1:])
        return lo, hi
    (a0, a1) = rs[0]
    if e.op == "neg":
        return -a1, -a0
    if e.op == "abs":
        return (0 if a0 <= 0 <= a1 else min(abs(a0), abs(a1))), max(abs(a0), abs(a1))
    b0, b1 = rs[1]
    if e.op == "add":
        return a0 + b0, a1 + b1
    if e.op == "sub":
        return a0 - b1, a1 - b0
    if e.op == "mul":
        ps = [a0 * b0, a0 * b1, a1 * b0, a1 * b1]
        return min(ps), max(ps)
    if e.op == "min":
        return min(a0, b0), min(a1, b1)
    if e.op == "max":
        return max(a0, b0), max(a1, b1)
    divisor = e.args[1]
    assert isinstance(divisor, Const)  # div/mod divisors are positive constants
    d = divisor.as_int()
    if e.op == "div":
        return trunc_div(a0, d), trunc_div(a1, d)
    return (max(-(d - 1), a0) if a0 < 0 else 0), (min(d - 1, a1) if a1 >= 0 else 0)


def trunc_div(a: int, b: int) -> int:
    """CIF ``div``: integer division rounding towards zero."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


def trunc_mod(a: int, b: int) -> int:
    """CIF ``mod``: ``a - b * (a div b)``."""
    return a - b * trunc_div(a, b)


# -- the model -----------------------------------------------------------------------------------------------
@dataclass(eq=False)
class Variable:
    """A state variable; ``kind`` is "disc", "input" or "loc" (the location of automaton ``owner``)."""

    name: str  # absolute name; for "loc" the automaton's absolute name
    kind: str
    type: Type
    low: int
    high: int
    owner: int | None = None

    @property
    def size(self) -> int:
        return self.high - self.low + 1


@dataclass(eq=False)
class EfaEdge:
    """One edge for one event; ``havoc`` is set for the edge of an input variable (any other value)."""

    event: int
    source: int  # location index
    target: int
    guard: Expr
    updates: tuple[tuple[int, Expr], ...]
    havoc: int | None = None


@dataclass(eq=False)
class EfaAutomaton:
    name: str
    kind: str  # "plant" | "requirement" | "supervisor" | "input"
    locations: tuple[str | None, ...]
    loc_var: int | None
    alphabet: frozenset[int]
    monitors: frozenset[int]
    edges: list[EfaEdge]
    variables: tuple[int, ...]  # the discrete variables it owns (the only ones its edges may assign)

    def at(self, loc: int) -> Expr:
        """The predicate 'this automaton is in location ``loc``'."""
        if self.loc_var is None:
            return TRUE
        t = EnumT(tuple(str(n) for n in self.locations))
        return Op("eq", (VarRef(self.loc_var, t), Const(loc, t)), BOOL)

    @property
    def is_plain(self) -> bool:
        """A location automaton without data: unguarded edges, no updates, no monitors."""
        return (self.loc_var is not None and not self.variables and not self.monitors and self.kind != "input"
                and all(e.updates == () and e.havoc is None and isinstance(e.guard, Const) and e.guard.value
                        for e in self.edges))

    @property
    def restricting(self) -> bool:
        """Plants and supervisors restrict what the plant can do; requirements restrict what is allowed."""
        return self.kind != "requirement"


@dataclass(eq=False)
class Efa:
    """The model: variables, events (Σ with Σc flags), automata, and the initial, marked and invariant
    predicates (lists of conjuncts)."""

    variables: list[Variable]
    events: list[tuple[str, bool]]  # (absolute name, controllable)
    automata: list[EfaAutomaton]
    initial: list[Expr]
    marked: list[Expr]
    plant_invariants: list[Expr]
    requirement_invariants: list[Expr]
    plant_needs: dict[int, list[Expr]]  # state/event exclusion plant invariants: event -> conditions
    requirement_needs: dict[int, list[Expr]]

    def participants(self, event: int) -> list[int]:
        """The automata whose alphabet contains ``event`` (the others do not take part in it)."""
        index = self.__dict__.get("_participants")
        if index is None or index[0] != (len(self.automata), len(self.events)):  # built once; again if extended
            table: list[list[int]] = [[] for _ in self.events]
            for i, a in enumerate(self.automata):
                for e in sorted(a.alphabet):
                    if e < len(table):
                        table[e].append(i)
            index = self.__dict__["_participants"] = ((len(self.automata), len(self.events)), table)
        return list(index[1][event]) if event < len(index[1]) else []

    @property
    def event_index(self) -> dict[str, int]:
        return {n: i for i, (n, _) in enumerate(self.events)}

    def plant_part(self) -> Efa:
        """The plant alone (G without E): requirement automata, invariants and exclusions dropped; the
        variables stay (the requirements' own ones keep only their initial values)."""
        return Efa(self.variables, self.events, [a for a in self.automata if a.kind != "requirement"],
                   self.initial, self.marked, self.plant_invariants, [], self.plant_needs, {})

    def requirement_variables(self) -> list[int]:
        """The variables owned by requirement automata (their locations and discrete variables)."""
        return sorted({v for a in self.automata if a.kind == "requirement"
                       for v in ([a.loc_var] if a.loc_var is not None else []) + list(a.variables)})

    @property
    def plain(self) -> bool:
        """Every automaton is a plain location automaton (no guards, updates, data or invariants): the form
        :meth:`Problem.efa` produces, for which the engines take their table/cube fast paths."""
        return (not self.plant_invariants and not self.requirement_invariants and not self.plant_needs
                and not self.requirement_needs and all(a.is_plain for a in self.automata))


def any_of(terms: Sequence[Expr]) -> Expr:
    """The disjunction of ``terms`` as a balanced tree (depth log n), FALSE when empty."""
    if not terms:
        return FALSE
    while len(terms) > 1:
        terms = [Op("or", (terms[k], terms[k + 1]), BOOL) if k + 1 < len(terms) else terms[k]
                 for k in range(0, len(terms), 2)]
    return terms[0]
