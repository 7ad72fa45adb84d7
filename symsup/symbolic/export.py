"""BDDs of ``dd.cudd`` or ``dd.autoref`` exported as one shared node table (:class:`symsup.supervisor.PsiNodes`).

A node f with variable v and children (low, high) denotes ite(v, high, low), negated when ``f.negated`` (a
complemented edge); each exported node is one such resolved function, so the table has no complemented edges.
"""
from __future__ import annotations

from typing import Any
from collections.abc import Sequence

import numpy as np

from symsup.supervisor import PsiNodes


def export_nodes(bdd: Any, functions: Sequence[Any], bits: Sequence[Sequence[str]]) -> PsiNodes:
    """``functions[e]`` as roots of one table; ``bits[c]`` names the BDD variables of variable c's code, most
    significant first.  Table variables are the named BDD variables in level order (top first)."""
    where = {name: (c, len(names) - 1 - j) for c, names in enumerate(bits) for j, name in enumerate(names)}
    names = sorted(where, key=bdd.level_of_var)
    index = {name: i for i, name in enumerate(names)}
    memo = {int(bdd.false): 0, int(bdd.true): 1}
    var, low, high = [len(names)] * 2, [0, 1], [0, 1]
    roots = []
    for f in functions:
        stack = [f]
        while stack:
            g = stack[-1]
            if int(g) in memo:
                stack.pop()
                continue
            if g.var not in index:
                raise ValueError(f"BDD variable {g.var!r} is not a state bit of any variable")
            lo, hi = (~g.low, ~g.high) if g.negated else (g.low, g.high)
            todo = [u for u in (lo, hi) if int(u) not in memo]
            if todo:
                stack.extend(todo)
                continue
            stack.pop()
            memo[int(g)] = len(var)
            var.append(index[g.var])
            low.append(memo[int(lo)])
            high.append(memo[int(hi)])
        roots.append(memo[int(f)])
    i64 = np.int64
    return PsiNodes(np.array(var, dtype=i64), np.array(low, dtype=i64), np.array(high, dtype=i64),
                    np.array(roots, dtype=i64), np.array([where[v][0] for v in names], dtype=i64),
                    np.array([where[v][1] for v in names], dtype=i64))
