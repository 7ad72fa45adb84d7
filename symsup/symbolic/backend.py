"""A thin interface over the BDD packages the symbolic engine can run on.

:class:`Backend` is everything the engine asks of a BDD manager: variables, Boolean operations (through the
``Function`` objects' ``&``, ``|``, ``~``), relational products, variable swaps, Coudert–Madre ``restrict``,
exact model counts and node statistics.  ``"cudd"`` wraps ``dd.cudd`` (CUDD, C); ``"autoref"`` wraps
``dd.autoref`` (pure Python).  Adding a third package means adding one subclass and one entry in
:data:`BACKENDS`.

Both packages use complemented edges: a node's ``low``/``high`` are the children of its *regular* node, so a
node with ``negated`` set means the negation of what its children describe; :meth:`Backend.cofactors`
resolves that.
"""
from __future__ import annotations

import warnings
from typing import Any
from collections.abc import Iterable, Mapping

from symsup.errors import SymsupError

Node = Any  # a dd ``Function`` of the active manager


def children(u: Node) -> tuple[Node, Node]:
    """(u|top=0, u|top=1) of a non-constant node of either package, complemented edges resolved."""
    lo, hi = u.low, u.high
    if u.negated:
        return ~lo, ~hi
    return lo, hi


class Backend:
    """One BDD manager; variables are declared once, in level order (top first)."""

    name: str

    def __init__(self, variables: Iterable[str]) -> None:
        self.variables = list(variables)
        self.bdd = self._manager(len(self.variables))
        self.bdd.configure(reordering=False)  # dd.cudd sifts by default; the engine asks for it explicitly
        for v in self.variables:
            self.bdd.declare(v)
        self.true: Node = self.bdd.true
        self.false: Node = self.bdd.false

    # -- hooks -----------------------------------------------------------------------------------------------
    def _manager(self, num_vars: int) -> Any:
        raise NotImplementedError

    def image(self, rel: Node, z: Node, qvars: list[str], swap: Mapping[str, str]) -> Node:
        """(∃ qvars. rel ∧ z)[next → current]: ``swap`` maps next-state names to current ones."""
        raise NotImplementedError

    def preimage(self, rel: Node, z: Node, qvars: list[str], swap: Mapping[str, str]) -> Node:
        """∃ qvars. rel ∧ z[current → next]: ``swap`` maps current-state names to next ones."""
        raise NotImplementedError

    def restrict(self, u: Node, care: Node) -> Node:
        """Coudert–Madre restrict: a small BDD equal to ``u`` on ``care``."""
        return _generic_restrict(self, u, care, {})

    def live_nodes(self) -> int:
        raise NotImplementedError

    def peak_nodes(self) -> int:
        return self.live_nodes()

    def configure_reordering(self, enabled: bool) -> None:
        self.bdd.configure(reordering=enabled)

    def reorder(self) -> None:
        """One pass of sifting now."""
        self.bdd.reorder()

    def keep_adjacent(self, pairs: Iterable[tuple[str, str]]) -> None:
        """Ask dynamic reordering to keep each pair of (adjacent) variables together; a no-op where the package
        cannot (saturation then falls back to chaining for a fixpoint whose pairs came apart)."""

    def reordering(self) -> bool:
        """Whether dynamic reordering is on."""
        return bool(self.bdd.configure().get("reordering", False))

    # -- common ------------------------------------------------------------------------------------------------
    def var(self, name: str) -> Node:
        return self.bdd.var(name)

    def exist(self, qvars: list[str], u: Node) -> Node:
        return self.bdd.exist(qvars, u) if qvars else u

    def level(self, var: str) -> int:
        return self.bdd.level_of_var(var)

    def dag_size(self, u: Node) -> int:
        return int(u.dag_size)

    def cofactors(self, u: Node) -> tuple[str, Node, Node]:
        """(top variable, u|var=0, u|var=1) of a non-constant node, complemented edges resolved."""
        return (u.var, *children(u))

    def evaluate(self, u: Node, assignment: Mapping[str, bool]) -> bool:
        """u(assignment); variables missing from the assignment must not be in u's support."""
        while u != self.true and u != self.false:
            var, lo, hi = self.cofactors(u)
            u = hi if assignment[var] else lo
        return u == self.true

    def count(self, u: Node, variables: list[str]) -> int:
        """Exact number of assignments to ``variables`` (a superset of u's support) that satisfy u."""
        n = len(variables)
        if n < 1000:
            c = float(self.bdd.count(u, n)) if u != self.false else 0.0
            if c < 2.0 ** 53:  # then every intermediate sum of CUDD's double recursion was exact
                return int(c)
        return _exact_count(self, u, variables)


class CuddBackend(Backend):
    """``dd.cudd``: CUDD through Cython."""

    name = "cudd"

    # Memory for the unique table and computed table, scaled with the number of variables: dd's default
    # (a large share of the machine's memory, with a matching computed table) costs a fixed time per manager
    # that dominates small problems.  CUDD grows both tables on demand, so this is only the starting size.
    MIN_MEMORY = 16 * 2 ** 20
    MAX_MEMORY = 1 * 2 ** 30

    def _manager(self, num_vars: int) -> Any:
        self._mod = _cudd()
        self._eq: dict[tuple[tuple[str, str], ...], Node] = {}
        memory = min(self.MAX_MEMORY, max(self.MIN_MEMORY, num_vars * 2 ** 19))
        return self._mod.BDD(memory_estimate=memory, initial_cache_size=min(2 ** 18, max(2 ** 12, 64 * num_vars)))

    def _equal(self, swap: Mapping[str, str]) -> Node:
        """∧ (a ↔ b) over the pairs of ``swap``, cached."""
        key = tuple(swap.items())
        e = self._eq.get(key)
        if e is None:
            e = self.true
            for a, c in key:
                e = e & self.bdd.apply("equiv", self.var(a), self.var(c))
            self._eq[key] = e
        return e

    # Renaming by a second relational product with ∧(x ↔ x') measured about twice as fast as CUDD's
    # variable swap here: the pairs are adjacent, and the product's computed table is reused across calls.
    def image(self, rel: Node, z: Node, qvars: list[str], swap: Mapping[str, str]) -> Node:
        u = self._mod.and_exists(rel, z, qvars)
        return self._mod.and_exists(u, self._equal(swap), list(swap))

    def preimage(self, rel: Node, z: Node, qvars: list[str], swap: Mapping[str, str]) -> Node:
        znext = self._mod.and_exists(z, self._equal(swap), list(swap))
        return self._mod.and_exists(rel, znext, qvars)

    def restrict(self, u: Node, care: Node) -> Node:
        return self._mod.restrict(u, care)

    def keep_adjacent(self, pairs: Iterable[tuple[str, str]]) -> None:
        for a, c in pairs:
            if abs(self.level(a) - self.level(c)) == 1:
                self.bdd.group({a if self.level(a) < self.level(c) else c: 2})

    def _statistics(self) -> dict[str, Any]:
        with warnings.catch_warnings():  # dd warns on every call about a changed unit of "mem"
            warnings.simplefilter("ignore")
            return self.bdd.statistics()

    def live_nodes(self) -> int:
        return int(self._statistics()["n_nodes"])

    def peak_nodes(self) -> int:
        return int(self._statistics()["peak_live_nodes"])


class AutorefBackend(Backend):
    """``dd.autoref``: the pure-Python BDD package of ``dd``."""

    name = "autoref"

    def _manager(self, num_vars: int) -> Any:
        import dd.autoref
        self._mod = dd.autoref
        self._peak = 0
        return dd.autoref.BDD()

    def image(self, rel: Node, z: Node, qvars: list[str], swap: Mapping[str, str]) -> Node:
        return self.bdd.let(dict(swap), self.bdd.exist(qvars, rel & z))

    def preimage(self, rel: Node, z: Node, qvars: list[str], swap: Mapping[str, str]) -> Node:
        return self.bdd.exist(qvars, rel & self.bdd.let(dict(swap), z))

    def live_nodes(self) -> int:
        n = len(self.bdd)
        self._peak = max(self._peak, n)
        return n

    def peak_nodes(self) -> int:
        return max(self._peak, len(self.bdd))

    def configure_reordering(self, enabled: bool) -> None:
        self.bdd.configure(reordering=enabled)

    def reorder(self) -> None:
        self._mod.reorder(self.bdd)


def _cudd() -> Any:
    import dd.cudd
    return dd.cudd


try:  # load the C extension with the engine, not inside the first synthesis (about 0.4 s)
    _cudd()
except ImportError:  # pragma: no cover - depends on the installation
    pass


BACKENDS: dict[str, type[Backend]] = {"cudd": CuddBackend, "autoref": AutorefBackend}


def make_backend(name: str, variables: Iterable[str]) -> Backend:
    """A fresh manager of backend ``name`` with ``variables`` declared top to bottom."""
    try:
        cls = BACKENDS[name]
    except KeyError:
        raise SymsupError(f"unknown BDD backend {name!r} (choose from {', '.join(BACKENDS)})") from None
    try:
        return cls(variables)
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise SymsupError(f"BDD backend {name!r} is not available: {exc}") from exc


def _generic_restrict(b: Backend, u: Node, care: Node, memo: dict) -> Node:
    """restrict(u, c) (Coudert & Madre 1990), for packages that lack it."""
    if care == b.false:
        return b.false
    if care == b.true or u == b.true or u == b.false:
        return u
    key = (u, care)
    if key in memo:
        return memo[key]
    lu, lc = b.bdd.level_of_var(u.var), b.bdd.level_of_var(care.var)
    if lc < lu:  # u does not depend on care's top variable: quantify it out of care
        _, c0, c1 = b.cofactors(care)
        r = _generic_restrict(b, u, c0 | c1, memo)
    else:
        var, u0, u1 = b.cofactors(u)
        c0, c1 = (b.cofactors(care)[1:] if lc == lu else (care, care))
        if c0 == b.false:
            r = _generic_restrict(b, u1, c1, memo)
        elif c1 == b.false:
            r = _generic_restrict(b, u0, c0, memo)
        else:
            r = b.bdd.ite(b.var(var), _generic_restrict(b, u1, c1, memo), _generic_restrict(b, u0, c0, memo))
    memo[key] = r
    return r


def _exact_count(b: Backend, u: Node, variables: list[str]) -> int:
    """Model count in Python integers: #u over ``variables`` (their levels may interleave with others).

    Iterative post-order walk, no nested recursive closure: a closure that refers to itself is a reference
    cycle, and one holding BDD nodes and the backend let the garbage collector free the CUDD manager before
    the nodes ("Still N nodes referenced upon shutdown")."""
    levels = sorted(b.level(v) for v in variables)
    rank = {lv: i for i, lv in enumerate(levels)}
    n = len(levels)
    true, false = b.true, b.false
    memo: dict[Any, int] = {true: 1, false: 0}

    def pos(w: Node) -> int:
        return n if w == true or w == false else rank[b.level(w.var)]

    stack = [u]
    while stack:
        w = stack[-1]
        if w in memo:
            stack.pop()
            continue
        _, lo, hi = b.cofactors(w)
        todo = [c for c in (lo, hi) if c not in memo]
        if todo:
            stack.extend(todo)
            continue
        stack.pop()
        p = pos(w)
        memo[w] = (memo[lo] << (pos(lo) - p - 1)) + (memo[hi] << (pos(hi) - p - 1))
    result = memo[u] << pos(u)
    memo.clear()
    return result
