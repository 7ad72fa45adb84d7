"""Binary encoding of EFA states, and BDDs of the model's expressions.

A state of the :class:`~symsup.model.efa.Efa` is one value per variable.  Variable i with domain low..high
(n values) gets b_i = ⌈log2 n⌉ Boolean variables (none when n = 1) holding the code ``value − low`` in
binary, most significant bit first, in ``current[0], current[1], …``; codes ≥ n are unused and excluded by
:meth:`Encoding.valid`.  Every current variable has a next-state copy directly below it, so the BDD levels
read (top to bottom) ``x_a.b0, x_a.b0', x_a.b1, x_a.b1', …, x_b.b0, …`` for the variable order a, b, …
chosen by :mod:`symsup.symbolic.ordering`.  Names are ``x{i}_{j}`` (current) and ``x{i}_{j}'`` (next).
For a :class:`~symsup.model.problem.Problem` variable i is component i's state.

Integer and enumeration expressions become partitions ``{value: BDD}``; predicates become BDDs.  Levels can
move if dynamic reordering is on; names never do, so consumers go through :meth:`Encoding.assignment` /
:attr:`VariableBits.current` and ask the manager for levels.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from collections.abc import Callable, Mapping, Sequence

from symsup.model.efa import Const, Efa, Expr, VarRef, trunc_div, trunc_mod
from symsup.symbolic.backend import Backend, Node

_ARITH: dict[str, Callable[[int, int], int]] = {
    "add": lambda a, b: a + b, "sub": lambda a, b: a - b, "mul": lambda a, b: a * b,
    "div": trunc_div, "mod": trunc_mod, "min": min, "max": max}
_CMP: dict[str, Callable[[int, int], bool]] = {
    "eq": lambda a, b: a == b, "ne": lambda a, b: a != b, "lt": lambda a, b: a < b,
    "le": lambda a, b: a <= b, "gt": lambda a, b: a > b, "ge": lambda a, b: a >= b}


@dataclass(frozen=True)
class VariableBits:
    """The BDD variables of one model variable: ``current[j]``/``next[j]`` hold bit j (MSB first) of its code."""

    index: int
    name: str
    low: int
    size: int
    current: tuple[str, ...]
    next: tuple[str, ...]

    @property
    def bits(self) -> int:
        return len(self.current)

    @property
    def num_states(self) -> int:
        return self.size

    def value_of(self, assignment: Mapping[str, bool], primed: bool = False) -> int:
        """The value whose code the current (or next) bits of ``assignment`` hold."""
        c = 0
        for name in (self.next if primed else self.current):
            c = (c << 1) | int(bool(assignment[name]))
        return self.low + c

    def bit_values(self, value: int) -> tuple[bool, ...]:
        """The bits of ``value``'s code, MSB first."""
        c, b = value - self.low, self.bits
        return tuple(bool((c >> (b - 1 - j)) & 1) for j in range(b))


def _bits_for(n: int) -> int:
    return max(0, (n - 1).bit_length())


class Encoding:
    """Variable layout of a model's state for a given variable order, and the BDDs of its expressions."""

    def __init__(self, model: Efa, order: Sequence[int]) -> None:
        if sorted(order) != list(range(len(model.variables))):
            raise ValueError("order must be a permutation of the variable indices")
        self.model = model
        self.order: tuple[int, ...] = tuple(order)
        self.components: tuple[VariableBits, ...] = tuple(
            VariableBits(i, v.name, v.low, v.size, tuple(f"x{i}_{j}" for j in range(_bits_for(v.size))),
                         tuple(f"x{i}_{j}'" for j in range(_bits_for(v.size))))
            for i, v in enumerate(model.variables))
        self.variables: tuple[str, ...] = tuple(
            n for i in self.order for pair in zip(self.components[i].current, self.components[i].next)
            for n in pair)
        self.current_vars: tuple[str, ...] = tuple(n for i in self.order for n in self.components[i].current)
        self.next_vars: tuple[str, ...] = tuple(n for i in self.order for n in self.components[i].next)
        self.backend: Backend | None = None
        self._check: Callable[[], None] = lambda: None
        self._codes: dict[tuple[int, int, bool], Node] = {}
        self._parts: dict[int, dict[int, Node]] = {}

    def bind(self, backend: Backend, check: Callable[[], None] = lambda: None) -> None:
        """Attach the manager whose variables were declared from :attr:`variables`; ``check`` (the budget) is
        called between the value pairs of a binary operator in :meth:`partition`."""
        self.backend, self._check = backend, check
        self._codes.clear()
        self._parts.clear()

    def _bound(self) -> Backend:
        """The manager given to :meth:`bind` (the BDD methods need one)."""
        b = self.backend
        assert b is not None, "Encoding.bind() has not been called"
        return b

    # -- BDDs of the encoding --------------------------------------------------------------------------------
    def code(self, var: int, value: int, primed: bool = False) -> Node:
        """The cube "variable ``var`` has ``value``" over its current (or next) BDD variables."""
        key = (var, value, primed)
        u = self._codes.get(key)
        if u is None:
            b, vb = self._bound(), self.components[var]
            names = vb.next if primed else vb.current
            u = b.true
            for name, bit in zip(reversed(names), reversed(vb.bit_values(value))):
                x = b.var(name)
                u = u & (x if bit else ~x)
            self._codes[key] = u
        return u

    def valid(self, var: int | None = None, primed: bool = False) -> Node:
        """Codes in use: ``code < n_i`` for variable ``var``, or for all variables when None."""
        b = self._bound()
        if var is None:
            u = b.true
            for i in reversed(self.order):
                u = u & self.valid(i, primed)
            return u
        vb = self.components[var]
        n, bits = vb.size, vb.bits
        if n == 1 << bits:
            return b.true
        names = vb.next if primed else vb.current
        lt = b.false  # "x_j..x_{b-1} < n_j..n_{b-1}", built from the least significant bit up
        for j in reversed(range(bits)):
            x = b.var(names[j])
            lt = (~x | lt) if (n >> (bits - 1 - j)) & 1 else (~x & lt)
        return lt

    def unchanged(self, var: int) -> Node:
        """x'_var = x_var."""
        b, vb = self._bound(), self.components[var]
        u = b.true
        for c, n in zip(reversed(vb.current), reversed(vb.next)):
            u = u & b.bdd.apply("equiv", b.var(c), b.var(n))
        return u

    def state(self, values: Sequence[int], primed: bool = False) -> Node:
        """The minterm of a state (one value per variable)."""
        u = self._bound().true
        for i in reversed(self.order):
            u = u & self.code(i, int(values[i]), primed)
        return u

    def primed(self, u: Node, variables: set[int] | Sequence[int]) -> Node:
        """``u`` with the current copies of ``variables`` renamed to their next copies."""
        b = self._bound()
        ren = {c: n for i in variables for c, n in zip(self.components[i].current, self.components[i].next)}
        return b.bdd.let({c: b.var(n) for c, n in ren.items()}, u) if ren else u

    # -- expressions --------------------------------------------------------------------------------------------
    def pred(self, e: Expr) -> Node:
        """The BDD of a boolean expression (over current variables)."""
        return self.partition(e).get(1, self._bound().false)

    def partition(self, e: Expr) -> dict[int, Node]:
        """``{value: BDD}``: the states where ``e`` has each value (values with an empty BDD omitted)."""
        b = self._bound()
        if isinstance(e, Const):
            return {e.as_int(): b.true}
        if isinstance(e, VarRef):
            p = self._parts.get(e.var)
            if p is None:
                v = self.model.variables[e.var]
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
        if op == "eq" and isinstance(e.args[0], VarRef) and isinstance(e.args[1], Const):
            var = self.model.variables[e.args[0].var]  # x = c: one cube (the common case: locations)
            c = e.args[1].as_int()
            return _bool(b, self.code(e.args[0].var, c) if var.low <= c <= var.high else b.false)
        out: dict[int, Node] = defaultdict(lambda: b.false)
        if op == "ite":
            cond = self.pred(e.args[0])
            for val, u in self.partition(e.args[1]).items():
                out[val] = out[val] | (cond & u)
            for val, u in self.partition(e.args[2]).items():
                out[val] = out[val] | (~cond & u)
            return _clean(b, out)
        parts = [self.partition(a) for a in e.args]
        if op in ("neg", "abs"):
            for val, u in parts[0].items():
                k = -val if op == "neg" else abs(val)
                out[k] = out[k] | u
            return _clean(b, out)
        if op in _CMP:
            cmp = _CMP[op]
            r = b.false
            for va, ua in parts[0].items():
                self._check()
                for vb, ub in parts[1].items():
                    if cmp(va, vb):
                        r = r | (ua & ub)
            return _bool(b, r)
        f = _ARITH[op]
        for va, ua in parts[0].items():
            self._check()
            for vb, ub in parts[1].items():
                both = ua & ub
                if both != b.false:
                    k = f(va, vb)
                    out[k] = out[k] | both
        return _clean(b, out)

    # -- assignments ------------------------------------------------------------------------------------------
    def assignment(self, values: Sequence[int]) -> dict[str, bool]:
        """Values of the current BDD variables for a state (one value per model variable)."""
        out: dict[str, bool] = {}
        for vb in self.components:
            out.update(zip(vb.current, vb.bit_values(int(values[vb.index]))))
        return out

    def decode(self, assignment: Mapping[str, bool], primed: bool = False) -> tuple[int, ...]:
        """The state of an assignment to (at least) the current (or next) BDD variables."""
        return tuple(vb.value_of(assignment, primed) for vb in self.components)

    def describe(self) -> list[dict]:
        """The layout as plain data: per variable (in level order) its name, domain and BDD variables."""
        return [{"variable": vb.index, "name": vb.name, "low": vb.low, "num_states": vb.size,
                 "current": list(vb.current), "next": list(vb.next)}
                for vb in (self.components[i] for i in self.order)]


def _bool(b: Backend, r: Node) -> dict[int, Node]:
    out = {}
    if r != b.false:
        out[1] = r
    if r != b.true:
        out[0] = ~r
    return out


def _clean(b: Backend, d: dict[int, Node]) -> dict[int, Node]:
    return {k: v for k, v in d.items() if v != b.false}
