"""Values of EFA expressions over many states at once: one numpy pass per operator, one row per state.

A state row holds one value per EFA variable (``Efa.variables`` order). Booleans are 0/1, so ``and``/``or``
are bitwise on int64 columns; ``div``/``mod`` are CIF's truncating division and its remainder.
:class:`Evaluator` additionally tabulates every expression that reads a single variable over that variable's
domain once, so predicates such as marked locations or ``x > 3`` become one table lookup per row.
"""
from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np

from symsup.model.efa import Const, Efa, Expr, Variable, VarRef, support
from symsup.model.semantics import Option

Values = Callable[[Expr, np.ndarray], np.ndarray]
TABLE_LIMIT = 1 << 16
"""Single-variable expressions are tabulated when the variable has at most this many values."""

_CMP = {"eq": np.equal, "ne": np.not_equal, "lt": np.less, "le": np.less_equal, "gt": np.greater,
        "ge": np.greater_equal}


def evaluate(e: Expr, states: np.ndarray) -> np.ndarray:
    """``int64[len(states)]``: the value of ``e`` in every row of ``states``."""
    n = states.shape[0]
    if isinstance(e, Const):
        return np.full(n, e.as_int(), dtype=np.int64)
    if isinstance(e, VarRef):
        return states[:, e.var].astype(np.int64, copy=False)
    a = [evaluate(x, states) for x in e.args]
    op = e.op
    if op == "not":
        return 1 - a[0]
    if op == "and":
        return a[0] & a[1]
    if op == "or":
        return a[0] | a[1]
    if op == "=>":
        return (1 - a[0]) | a[1]
    if op == "<=>":
        return (a[0] == a[1]).astype(np.int64)
    if op in _CMP:
        return _CMP[op](a[0], a[1]).astype(np.int64)
    if op == "add":
        return a[0] + a[1]
    if op == "sub":
        return a[0] - a[1]
    if op == "mul":
        return a[0] * a[1]
    if op in ("div", "mod"):
        q = np.abs(a[0]) // np.abs(a[1])
        q = np.where((a[0] >= 0) == (a[1] > 0), q, -q)  # rounded towards zero
        return q if op == "div" else a[0] - a[1] * q
    if op == "neg":
        return -a[0]
    if op == "abs":
        return np.abs(a[0])
    if op == "min":
        return np.minimum(a[0], a[1])
    if op == "max":
        return np.maximum(a[0], a[1])
    if op == "ite":
        return np.where(a[0] != 0, a[1], a[2])
    raise AssertionError(op)


def holds_all(exprs: Iterable[Expr], states: np.ndarray, value: Values = evaluate) -> np.ndarray:
    """``bool[len(states)]``: every predicate of ``exprs`` holds in the row."""
    m = np.ones(states.shape[0], dtype=bool)
    for e in exprs:
        m &= value(e, states) != 0
    return m


def move(efa: Efa, combo: Sequence[Option], src: np.ndarray, value: Values = evaluate
         ) -> tuple[np.ndarray, int | None]:
    """Targets (``int64`` rows) of the joint move ``combo`` (one option per automaton) from the rows ``src``:
    locations set and updates evaluated in the source; the second value is the input variable that then
    takes any other value of its domain, if any."""
    tgt = src.astype(np.int64)
    havoc = None
    for o in combo:
        if o.edge is None:
            continue
        aut = efa.automata[o.automaton]
        if aut.loc_var is not None:
            tgt[:, aut.loc_var] = o.edge.target
        for var, val in o.edge.updates:
            tgt[:, var] = value(val, src)
        if o.edge.havoc is not None:
            havoc = o.edge.havoc
    return tgt, havoc


def value_rows(num_vars: int, var: int, values: np.ndarray) -> np.ndarray:
    """``int64[len(values), num_vars]``: one row per value of variable ``var``, every other variable 0 — the
    probe on which an expression that reads only ``var`` is tabulated."""
    rows = np.zeros((len(values), num_vars), dtype=np.int64)
    rows[:, var] = values
    return rows


class Evaluator:
    """:func:`evaluate` with single-variable expressions tabulated: for ``support(e) = {v}``,
    ``e(x) = table_e[x_v − low_v]``, the table computed on first use over ``low_v..high_v``."""

    def __init__(self, variables: Sequence[Variable]) -> None:
        self.variables = variables
        self._tables: dict[int, tuple[Expr, int, np.ndarray] | None] = {}  # id(e) -> (e kept alive, v, table)

    def value(self, e: Expr, states: np.ndarray) -> np.ndarray:
        """``int64[len(states)]``: the value of ``e`` per row."""
        if isinstance(e, (Const, VarRef)):
            return evaluate(e, states)
        key = id(e)
        if key not in self._tables:
            self._tables[key] = self._tabulate(e)
        entry = self._tables[key]
        if entry is None:
            return evaluate(e, states)
        _, v, table = entry
        return table[states[:, v] - self.variables[v].low]

    def holds(self, e: Expr, states: np.ndarray) -> np.ndarray:
        return self.value(e, states) != 0

    def holds_all(self, exprs: Iterable[Expr], states: np.ndarray) -> np.ndarray:
        return holds_all(exprs, states, self.value)

    def _tabulate(self, e: Expr) -> tuple[Expr, int, np.ndarray] | None:
        sup = support(e)
        if len(sup) != 1:
            return None
        (v,) = sup
        var = self.variables[v]
        if var.size > TABLE_LIMIT:
            return None
        return e, v, evaluate(e, value_rows(len(self.variables), v, np.arange(var.low, var.high + 1)))
