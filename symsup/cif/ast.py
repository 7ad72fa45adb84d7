"""The abstract syntax of the supported CIF subset, as built from the parse tree by :mod:`symsup.cif.build`.

Every node carries its source position (:class:`Pos`). Names are kept as written (``a.b.c``, ``.a``, ``^a``);
:mod:`symsup.cif.resolve` binds them.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Pos:
    file: str | None
    line: int | None
    column: int | None


# -- expressions --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class BoolLit:
    value: bool
    pos: Pos


@dataclass(frozen=True, eq=False)
class IntLit:
    value: int
    pos: Pos


@dataclass(frozen=True, eq=False)
class NameRef:
    name: str
    pos: Pos


@dataclass(frozen=True, eq=False)
class Unary:
    op: str  # "not", "-", "+"
    arg: Expr
    pos: Pos


@dataclass(frozen=True, eq=False)
class Binary:
    op: str  # "=>", "<=>", "or", "and", "<", "<=", "=", "!=", ">=", ">", "in", "+", "-", "*", "div", "mod"
    left: Expr
    right: Expr
    pos: Pos


@dataclass(frozen=True, eq=False)
class IfExpr:
    branches: tuple[tuple[tuple[Expr, ...], Expr], ...]  # (guards, value); guards are a conjunction
    otherwise: Expr
    pos: Pos


@dataclass(frozen=True, eq=False)
class Switch:
    control: Expr
    cases: tuple[tuple[Expr, Expr], ...]
    otherwise: Expr | None
    pos: Pos


@dataclass(frozen=True, eq=False)
class Call:
    function: str  # a standard library function: min, max, abs
    args: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class FuncCall:
    """A call of an internal (user-defined) function; evaluated statically (every argument constant)."""

    function: Expr
    args: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class Received:
    """``?``: the value received over a channel (only in the updates of a receiving edge)."""

    pos: Pos


@dataclass(frozen=True, eq=False)
class ListLit:
    items: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class SetLit:
    items: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class Index:
    base: Expr
    index: Expr
    pos: Pos


Expr = (BoolLit | IntLit | NameRef | Unary | Binary | IfExpr | Switch | Call | FuncCall | ListLit | SetLit | Index
        | Received)


# -- types ----------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class BoolTypeSyn:
    pos: Pos


@dataclass(frozen=True, eq=False)
class IntTypeSyn:
    low: Expr | None  # None: unbounded ``int``
    high: Expr | None
    pos: Pos


@dataclass(frozen=True, eq=False)
class ListTypeSyn:
    size: Expr
    element: TypeSyn
    pos: Pos


@dataclass(frozen=True, eq=False)
class NamedTypeSyn:
    name: str
    pos: Pos


TypeSyn = BoolTypeSyn | IntTypeSyn | ListTypeSyn | NamedTypeSyn


# -- declarations ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class EventDecl:
    name: str
    controllable: bool
    pos: Pos
    channel: bool = False  # an event with a data type (``void``: a channel without data)
    data: TypeSyn | None = None  # the channel's data type (None: void)


@dataclass(frozen=True, eq=False)
class EnumDecl:
    name: str
    literals: tuple[str, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class TypeDecl:
    name: str
    type: TypeSyn
    pos: Pos


@dataclass(frozen=True, eq=False)
class ConstDecl:
    name: str
    type: TypeSyn
    value: Expr
    pos: Pos


@dataclass(frozen=True, eq=False)
class AlgDecl:
    name: str
    type: TypeSyn
    value: Expr | None  # None: defined by equations (of its scope, or of every location of its automaton)
    pos: Pos


@dataclass(frozen=True, eq=False)
class Equation:
    """``equation x = e`` for an algebraic variable ``x`` declared without a value (derivatives: unsupported)."""

    name: str
    value: Expr
    pos: Pos


@dataclass(frozen=True, eq=False)
class InputDecl:
    name: str
    type: TypeSyn
    pos: Pos


@dataclass(frozen=True, eq=False)
class DiscDecl:
    name: str
    type: TypeSyn
    init: tuple[Expr, ...] | None  # None: the type's default; () : ``in any``; else the possible values
    pos: Pos


@dataclass(frozen=True, eq=False)
class Predicates:
    """``initial p, q;`` or ``marked p, q;`` (a conjunction); ``kind`` is "initial" or "marked"."""

    kind: str
    preds: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class Invariant:
    """A state invariant (``events`` empty) or a state/event exclusion: each event ``needs`` ``pred``."""

    kind: str  # "plant" | "requirement" | "supervisor"
    pred: Expr
    events: tuple[NameRef, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class EventSet:
    """``alphabet`` (``kind`` "alphabet") or ``monitor`` declaration; ``events`` None means all (monitor;)."""

    kind: str
    events: tuple[NameRef, ...] | None
    pos: Pos


@dataclass(frozen=True, eq=False)
class Assign:
    target: NameRef
    value: Expr
    pos: Pos


@dataclass(frozen=True, eq=False)
class Edge:
    events: tuple[NameRef, ...]
    guards: tuple[Expr, ...]
    updates: tuple[Assign, ...]
    target: str | None
    pos: Pos
    comms: tuple[str | None, ...] = ()  # per event: "!" send, "?" receive, None synchronise (empty: all None)
    sent: tuple[Expr | None, ...] = ()  # per event: the value sent (``e!v``), else None


@dataclass(frozen=True, eq=False)
class Location:
    name: str | None
    initial: tuple[Expr, ...] | None  # None: not initial; () : ``initial;``
    marked: tuple[Expr, ...] | None
    invariants: tuple[Invariant, ...]
    edges: tuple[Edge, ...]
    pos: Pos
    equations: tuple[Equation, ...] = ()


# -- internal functions ----------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class FAssign:
    targets: tuple[NameRef, ...]
    values: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class FIf:
    branches: tuple[tuple[tuple[Expr, ...], tuple[Stmt, ...]], ...]  # (guards, body)
    otherwise: tuple[Stmt, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class FWhile:
    guards: tuple[Expr, ...]
    body: tuple[Stmt, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class FJump:
    kind: str  # "break" | "continue"
    pos: Pos


@dataclass(frozen=True, eq=False)
class FReturn:
    values: tuple[Expr, ...]
    pos: Pos


Stmt = FAssign | FIf | FWhile | FJump | FReturn


@dataclass(frozen=True, eq=False)
class FuncDecl:
    """An internal function: parameters and local variables (type, name), statements."""

    name: str
    returns: tuple[TypeSyn, ...]
    params: tuple[tuple[TypeSyn, str], ...]
    local_vars: tuple[tuple[TypeSyn, str, Expr | None], ...]
    body: tuple[Stmt, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class Param:
    """A component definition parameter: kind "event" (with controllability), "location", "alg" or
    "component" (``type_name`` is the definition the argument must instantiate)."""

    kind: str
    name: str
    controllable: bool | None = None
    type: TypeSyn | None = None
    type_name: str | None = None
    pos: Pos = Pos(None, None, None)


@dataclass(frozen=True, eq=False)
class Automaton:
    name: str
    kind: str  # "plant" | "requirement" | "supervisor"
    decls: tuple[Decl, ...]
    locations: tuple[Location, ...]
    pos: Pos
    params: tuple[Param, ...] | None = None  # not None: an automaton definition


@dataclass(frozen=True, eq=False)
class Group:
    name: str
    decls: tuple[Decl, ...]
    pos: Pos
    params: tuple[Param, ...] | None = None  # not None: a group definition


@dataclass(frozen=True, eq=False)
class Instantiation:
    name: str
    definition: str
    args: tuple[Expr, ...]
    pos: Pos


@dataclass(frozen=True, eq=False)
class Import:
    path: str
    pos: Pos
    token_start: int = field(default=-1, compare=False)  # offsets of the string token in the source text
    token_end: int = field(default=-1, compare=False)


Decl = (EventDecl | EnumDecl | TypeDecl | ConstDecl | AlgDecl | Equation | FuncDecl | InputDecl | DiscDecl | Predicates
        | Invariant | EventSet | Automaton | Group | Instantiation | Import)


@dataclass(frozen=True, eq=False)
class Specification:
    file: str
    text: str
    decls: tuple[Decl, ...]
    body_start: int = 0  # offset in ``text`` after the specification's own annotations (``@@...``)
