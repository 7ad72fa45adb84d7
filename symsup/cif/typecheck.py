"""Typing of CIF expressions: AST expressions to the typed IR of :mod:`symsup.model.efa`, with constant folding
and clear type errors. Names are bound by a callback supplied by :mod:`symsup.cif.resolve`."""
from __future__ import annotations

from collections.abc import Callable

from symsup.cif import ast
from symsup.model.efa import (BOOL, BoolT, Const, Expr, IntT, ListT, Op, Type, compatible, trunc_div,
                            trunc_mod)
from symsup.errors import InputError

Lookup = Callable[[ast.NameRef], Expr]
# For the control value of a switch: None when it is not an automaton, else a function from a case key (naming
# one of the automaton's locations) to the predicate "the automaton is in that location".
AutomatonLookup = Callable[[ast.NameRef], "Callable[[ast.Expr], Expr] | None"]

INT_MIN, INT_MAX = -2 ** 31, 2 ** 31 - 1  # CIF's int
_CMP = {"<": "lt", "<=": "le", ">": "gt", ">=": "ge", "=": "eq", "!=": "ne"}
_ARITH = {"+": "add", "-": "sub", "*": "mul", "div": "div", "mod": "mod"}
_LOGIC = {"and": "and", "or": "or", "=>": "=>", "<=>": "<=>"}


def error(message: str, pos: ast.Pos) -> InputError:
    return InputError(message, pos.file, pos.line, pos.column)


def fold(op: str, args: tuple[Expr, ...], ty: Type) -> Expr:
    """``Op(op, args)``, evaluated when every argument is constant."""
    if all(isinstance(a, Const) for a in args):
        vals = [a.value for a in args if isinstance(a, Const)]  # all of them
        return Const(evaluate_op(op, vals), ty)
    if op in ("and", "or") and any(isinstance(a, Const) for a in args):
        c = next(a for a in args if isinstance(a, Const))
        other = args[1] if c is args[0] else args[0]
        if op == "and":
            return other if c.value else c
        return c if c.value else other
    if op == "ite" and isinstance(args[0], Const):
        return args[1] if args[0].value else args[2]
    return Op(op, args, ty)


def evaluate_op(op: str, v: list) -> object:
    """The value of ``op`` on concrete values (ints, bools as 0/1, tuples for lists)."""
    if op == "not":
        return int(not v[0])
    if op == "and":
        return int(bool(v[0]) and bool(v[1]))
    if op == "or":
        return int(bool(v[0]) or bool(v[1]))
    if op == "=>":
        return int((not v[0]) or bool(v[1]))
    if op == "<=>":
        return int(bool(v[0]) == bool(v[1]))
    if op == "eq":
        return int(v[0] == v[1])
    if op == "ne":
        return int(v[0] != v[1])
    if op == "lt":
        return int(v[0] < v[1])
    if op == "le":
        return int(v[0] <= v[1])
    if op == "gt":
        return int(v[0] > v[1])
    if op == "ge":
        return int(v[0] >= v[1])
    if op == "add":
        return v[0] + v[1]
    if op == "sub":
        return v[0] - v[1]
    if op == "mul":
        return v[0] * v[1]
    if op == "div":
        return trunc_div(v[0], v[1])
    if op == "mod":
        return trunc_mod(v[0], v[1])
    if op == "neg":
        return -v[0]
    if op == "abs":
        return abs(v[0])
    if op == "min":
        return min(v[0], v[1])
    if op == "max":
        return max(v[0], v[1])
    if op == "ite":
        return v[1] if v[0] else v[2]
    if op == "index":
        return v[0][v[1]]
    raise AssertionError(op)


class Typer:
    """Converts AST expressions of one scope; ``lookup`` binds a name to an IR expression."""

    def __init__(self, lookup: Lookup, received: Expr | None = None,
                 call: Callable[[ast.FuncCall, list[Expr]], Expr] | None = None,
                 automaton: AutomatonLookup | None = None) -> None:
        self.lookup = lookup
        self.received = received  # what ``?`` stands for (the updates of a receiving edge), else None
        self.call = call  # evaluates a call of an internal function (symsup.cif.functions)
        self.automaton = automaton  # a switch on an automaton: its cases are locations (see AutomatonLookup)

    def predicate(self, e: ast.Expr) -> Expr:
        ir = self.expr(e)
        if not isinstance(ir.type, BoolT):
            raise error(f"type error: expected a boolean predicate, found {ir.type}", e.pos)
        return ir

    def conjunction(self, es: tuple[ast.Expr, ...]) -> Expr:
        out: Expr = Const(1, BOOL)
        for e in es:
            out = fold("and", (out, self.predicate(e)), BOOL)
        return out

    def constant(self, e: ast.Expr) -> Const:
        ir = self.expr(e)
        if not isinstance(ir, Const):
            raise error("expected a value that can be computed statically", e.pos)
        return ir

    def int_constant(self, e: ast.Expr) -> int:
        c = self.constant(e)
        if not isinstance(c.type, IntT):
            raise error(f"type error: expected an integer, found {c.type}", e.pos)
        return c.as_int()

    def expr(self, e: ast.Expr) -> Expr:
        """The IR of ``e``; a constant integer outside CIF's int range (32-bit) is an overflow error, as in
        ESCET (so the engines' 64-bit arithmetic never wraps)."""
        ir = self._expr(e)
        if isinstance(ir, Const) and isinstance(ir.type, IntT) and not INT_MIN <= ir.as_int() <= INT_MAX:
            digits = len(str(abs(ir.as_int())))
            shown = str(ir.value) if digits <= 20 else f"an integer of {digits} digits"
            raise error(f"integer overflow: {shown} is outside CIF's int range {INT_MIN}..{INT_MAX}", e.pos)
        return ir

    def _expr(self, e: ast.Expr) -> Expr:
        if isinstance(e, ast.BoolLit):
            return Const(int(e.value), BOOL)
        if isinstance(e, ast.IntLit):
            return Const(e.value, IntT(e.value, e.value))
        if isinstance(e, ast.NameRef):
            return self.lookup(e)
        if isinstance(e, ast.Unary) and e.op == "-" and isinstance(e.arg, ast.IntLit):
            return Const(-e.arg.value, IntT(-e.arg.value, -e.arg.value))  # −2147483648 is in range, its digits not
        if isinstance(e, ast.Unary):
            a = self.expr(e.arg)
            if e.op == "not":
                self._want_bool(a, e.arg)
                return fold("not", (a,), BOOL)
            self._want_int(a, e.arg)
            if e.op == "+":
                return a
            return fold("neg", (a,), _int_type(a))
        if isinstance(e, ast.Binary):
            return self._binary(e)
        if isinstance(e, ast.IfExpr):
            result = self.expr(e.otherwise)
            for guards, value in reversed(e.branches):
                cond = self.conjunction(guards)
                v = self.expr(value)
                self._same(v, result, value)
                result = fold("ite", (cond, v, result), _join(v.type, result.type))
            return result
        if isinstance(e, ast.Switch):
            return self._switch(e)
        if isinstance(e, ast.Call):
            args = tuple(self.expr(a) for a in e.args)
            want = 1 if e.function == "abs" else 2
            if len(args) != want:
                raise error(f"{e.function} takes {want} integer argument(s)", e.pos)
            for a, src in zip(args, e.args):
                self._want_int(a, src)
            op = e.function
            return fold(op, args, IntT(None, None) if op != "abs" else IntT(None, None))
        if isinstance(e, ast.ListLit):
            items = [self.constant(i) for i in e.items]
            if not items:
                raise error("unsupported: empty list", e.pos)
            t = items[0].type
            for i, src in zip(items, e.items):
                self._same(i, items[0], src)
            return Const(tuple(i.value for i in items), ListT(t if not isinstance(t, IntT) else IntT(None, None),
                                                               len(items)))
        if isinstance(e, ast.Index):
            base = self.expr(e.base)
            idx = self.expr(e.index)
            if not isinstance(base.type, ListT):
                raise error(f"type error: indexing a value of type {base.type}", e.pos)
            self._want_int(idx, e.index)
            if not isinstance(base, Const) or not isinstance(idx, Const):
                raise error("unsupported: list indexing that cannot be computed statically", e.pos)
            k = idx.as_int()
            n = base.type.size
            if not -n <= k < n:
                raise error(f"list index {k} out of bounds for a list of size {n}", e.index.pos)
            return Const(base.items()[k], base.type.element)
        if isinstance(e, ast.FuncCall):
            call_args = [self.expr(a) for a in e.args]
            if self.call is None:
                raise error("unsupported: function call", e.pos)
            return self.call(e, call_args)
        if isinstance(e, ast.Received):
            if self.received is None:
                raise error("'?' (received value) outside the updates of an edge that receives a value", e.pos)
            return self.received
        if isinstance(e, ast.SetLit):
            raise error("unsupported: set value (only as the right side of 'in')", e.pos)
        raise error(f"unsupported: expression {type(e).__name__}", e.pos)

    def _switch(self, e: ast.Switch) -> Expr:
        """``switch v: case k: x ... [else y] end`` as nested ``ite``s on ``v = k``; on an automaton (values/if-and-
        switch.asciidoc) the cases are its locations and ``v = k`` is "the automaton is in location k"."""
        at = None
        if self.automaton is not None and isinstance(e.control, ast.NameRef):
            at = self.automaton(e.control)
        if at is None:
            ctrl = self.expr(e.control)
        if e.otherwise is None and not e.cases:
            raise error("switch without cases", e.pos)
        result = self.expr(e.otherwise) if e.otherwise is not None else None
        for key, value in reversed(e.cases):
            if at is not None:
                cond = at(key)
            else:
                k = self.expr(key)
                if not compatible(k.type, ctrl.type):
                    raise error(f"type error: switch case of type {k.type} for a value of type {ctrl.type}",
                                key.pos)
                cond = fold("eq", (ctrl, k), BOOL)
            v = self.expr(value)
            if result is None:  # the last case without else: taken whenever the others are not
                result = v
                continue
            self._same(v, result, value)
            result = fold("ite", (cond, v, result), _join(v.type, result.type))
        assert result is not None  # an else or at least one case (checked above)
        return result

    def _binary(self, e: ast.Binary) -> Expr:
        if e.op == "in":
            left = self.expr(e.left)
            if isinstance(e.right, (ast.SetLit, ast.ListLit)):
                items = [self.expr(i) for i in e.right.items]
            else:
                r = self.expr(e.right)
                if not isinstance(r, Const) or not isinstance(r.type, ListT):
                    raise error("unsupported: 'in' with a right side other than a set or list literal", e.pos)
                items = [Const(v, r.type.element) for v in r.items()]
            out: Expr = Const(0, BOOL)
            for it, src in zip(items, getattr(e.right, "items", [e.right] * len(items))):
                if not compatible(it.type, left.type):
                    raise error(f"type error: element of type {it.type} for a value of type {left.type}", src.pos)
                out = fold("or", (out, fold("eq", (left, it), BOOL)), BOOL)
            return out
        a = self.expr(e.left)
        b = self.expr(e.right)
        if e.op in _LOGIC:
            self._want_bool(a, e.left)
            self._want_bool(b, e.right)
            return fold(_LOGIC[e.op], (a, b), BOOL)
        if e.op in ("=", "!="):
            if not compatible(a.type, b.type):
                raise error(f"type error: cannot compare {a.type} with {b.type}", e.pos)
            return fold(_CMP[e.op], (a, b), BOOL)
        if e.op in _CMP:
            self._want_int(a, e.left)
            self._want_int(b, e.right)
            return fold(_CMP[e.op], (a, b), BOOL)
        if e.op in _ARITH:
            self._want_int(a, e.left)
            self._want_int(b, e.right)
            op = _ARITH[e.op]
            if op in ("div", "mod"):
                if not isinstance(b, Const):
                    raise error(f"unsupported: {e.op} by a value that cannot be computed statically", e.right.pos)
                if b.as_int() <= 0:
                    raise error(f"{e.op} by a non-positive value ({b.value})", e.right.pos)
            return fold(op, (a, b), IntT(None, None))
        raise error(f"unsupported: operator {e.op}", e.pos)

    @staticmethod
    def _want_bool(a: Expr, src: ast.Expr) -> None:
        if not isinstance(a.type, BoolT):
            raise error(f"type error: expected a boolean, found {a.type}", src.pos)

    @staticmethod
    def _want_int(a: Expr, src: ast.Expr) -> None:
        if not isinstance(a.type, IntT):
            raise error(f"type error: expected an integer, found {a.type}", src.pos)

    @staticmethod
    def _same(a: Expr, b: Expr, src: ast.Expr) -> None:
        if not compatible(a.type, b.type):
            raise error(f"type error: {a.type} and {b.type} do not match", src.pos)


def _int_type(a: Expr) -> Type:
    return IntT(None, None)


def _join(a: Type, b: Type) -> Type:
    if isinstance(a, IntT):
        return IntT(None, None)
    return a


def substitute(e: Expr, var: int, value: Expr) -> Expr:
    """``e`` with every reference to variable ``var`` replaced by ``value`` (folded again)."""
    from symsup.model.efa import VarRef
    if isinstance(e, VarRef):
        return value if e.var == var else e
    if isinstance(e, Op):
        return fold(e.op, tuple(substitute(a, var, value) for a in e.args), e.type)
    return e
