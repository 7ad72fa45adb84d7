"""Internal CIF functions, evaluated statically: ESCET's data-based synthesis admits any computation that
"essentially represents a fixed/constant value" (supported-specifications page), so a call of an internal
function is supported when every argument can be computed statically; the body (assignments, ``if``,
``while``, ``break``, ``continue``, ``return``) is then run here. Calls with an argument that depends on
the state, external functions and functions with several return values are rejected as unsupported."""
from __future__ import annotations

from typing import TYPE_CHECKING, cast

from symsup.cif import ast
from symsup.cif.typecheck import Typer, error
from symsup.model.efa import BOOL, BoolT, Const, EnumT, Expr, IntT, ListT, Type, compatible

if TYPE_CHECKING:
    from symsup.cif.resolve import Resolver, Scope

MAX_STEPS = 1_000_000  # statements run per call (a loop that does not end is an error, not a hang)
MAX_DEPTH = 200  # nested calls


class _Return(Exception):
    def __init__(self, value: Const) -> None:
        self.value = value


class _Jump(Exception):
    def __init__(self, kind: str) -> None:
        self.kind = kind


def _default(t: Type, pos: ast.Pos) -> Const:
    if isinstance(t, BoolT):
        return Const(0, BOOL)
    if isinstance(t, EnumT):
        return Const(0, t)
    if isinstance(t, IntT):
        if t.low is None:
            v = 0
        else:
            assert t.high is not None  # an IntT has both bounds or none
            v = min(range(t.low, t.high + 1), key=abs)
        return Const(v, t)
    if isinstance(t, ListT):
        d = _default(t.element, pos)
        return Const(tuple(d.value for _ in range(t.size)), t)
    raise error(f"unsupported: local variable of type {t}", pos)


def _fits(v: Const, t: Type, what: str, pos: ast.Pos) -> Const:
    if not compatible(v.type, t):
        raise error(f"type error: {what} of type {v.type} for type {t}", pos)
    if isinstance(t, IntT) and t.low is not None:
        assert t.high is not None  # an IntT has both bounds or none
        if not t.low <= v.as_int() <= t.high:
            raise error(f"{what} {v.value} is out of range {t}", pos)
    return Const(v.value, t if not isinstance(t, IntT) else IntT(v.as_int(), v.as_int()))


class Call:
    """One evaluation of ``decl`` (declared in ``scope``) on constant arguments."""

    def __init__(self, resolver: Resolver, decl: ast.FuncDecl, scope: Scope, depth: int) -> None:
        self.r, self.decl, self.scope, self.depth = resolver, decl, scope, depth
        self.env: dict[str, Const] = {}
        self.types: dict[str, Type] = {}
        self.steps = 0
        self.typer = Typer(self._lookup, call=lambda node, args: resolver.call(node, args, scope, depth + 1))

    def _lookup(self, ref: ast.NameRef) -> Expr:
        if ref.name in self.env:
            return self.env[ref.name]
        v = self.r.value(ref, self.scope)
        if not isinstance(v, Const):
            raise error(f"unsupported: function {self.decl.name!r} reads {ref.name!r}, which is not constant", ref.pos)
        return v

    def run(self, args: list[Const], pos: ast.Pos) -> Const:
        d = self.decl
        if len(d.returns) != 1:
            raise error(f"unsupported: function {d.name!r} with several return values", d.pos)
        if len(args) != len(d.params):
            raise error(f"function {d.name!r} takes {len(d.params)} argument(s), {len(args)} given", pos)
        for (ts, name), a in zip(d.params, args):
            t = self.r.type_of(ts, self.scope)
            self.types[name] = t
            self.env[name] = _fits(a, t, f"argument for parameter {name!r}", pos)
        for ts, name, init in d.local_vars:
            t = self.r.type_of(ts, self.scope)
            self.types[name] = t
            self.env[name] = _default(t, ts.pos) if init is None else \
                _fits(self._const(init), t, f"initial value of {name!r}", init.pos)
        try:
            self.block(d.body)
        except _Return as ret:
            return _fits(ret.value, self.r.type_of(d.returns[0], self.scope), f"return value of {d.name!r}",
                         d.pos)
        except _Jump as j:
            raise error(f"{j.kind} outside a while loop in function {d.name!r}", d.pos) from None
        raise error(f"function {d.name!r} ends without return", d.pos)

    def _const(self, e: ast.Expr) -> Const:
        v = self.typer.expr(e)
        if not isinstance(v, Const):
            raise error(f"unsupported: a value in function {self.decl.name!r} that cannot be computed statically",
                        e.pos)
        return v

    def _cond(self, guards: tuple[ast.Expr, ...]) -> bool:
        for g in guards:
            v = self._const(g)
            if not isinstance(v.type, BoolT):
                raise error(f"type error: expected a boolean condition, found {v.type}", g.pos)
            if not v.value:
                return False
        return True

    def block(self, stmts: tuple) -> None:
        for st in stmts:
            self.steps += 1
            if self.steps > MAX_STEPS:
                raise error(f"function {self.decl.name!r} did not return within {MAX_STEPS} steps", st.pos)
            if isinstance(st, ast.FAssign):
                if len(st.targets) != len(st.values):
                    raise error("unsupported: tuple assignment in a function", st.pos)
                values = [self._const(v) for v in st.values]
                for t, v in zip(st.targets, values):
                    if t.name not in self.types:  # a local variable or a parameter (its value in this call only)
                        raise error(f"cannot assign {t.name!r}: not a local variable or parameter of "
                                    f"{self.decl.name!r}", t.pos)
                    self.env[t.name] = _fits(v, self.types[t.name], f"value for {t.name!r}", t.pos)
            elif isinstance(st, ast.FReturn):
                if len(st.values) != 1:
                    raise error("unsupported: return of several values", st.pos)
                raise _Return(self._const(st.values[0]))
            elif isinstance(st, ast.FJump):
                raise _Jump(st.kind)
            elif isinstance(st, ast.FIf):
                for guards, body in st.branches:
                    if self._cond(guards):
                        self.block(body)
                        break
                else:
                    self.block(st.otherwise)
            else:
                while self._cond(st.guards):
                    self.steps += 1
                    if self.steps > MAX_STEPS:
                        raise error(f"function {self.decl.name!r} did not return within {MAX_STEPS} steps", st.pos)
                    try:
                        self.block(st.body)
                    except _Jump as j:
                        if j.kind == "break":
                            break


def evaluate(resolver: Resolver, decl: ast.FuncDecl, scope: Scope, args: list[Expr], pos: ast.Pos,
             depth: int = 0) -> Const:
    """``decl(args)``; every argument must be a constant."""
    if depth > MAX_DEPTH:
        raise error(f"function {decl.name!r}: calls nested more than {MAX_DEPTH} deep", pos)
    for a in args:
        if not isinstance(a, Const):
            raise error(f"unsupported: call of function {decl.name!r} that cannot be computed statically (an "
                        "argument depends on the state)", pos)
    return Call(resolver, decl, scope, depth).run(cast(list[Const], list(args)), pos)  # all Const (checked above)
