"""Node-local constrained saturation: the least fixpoint μZ. A ∨ (W ∧ step(Z)) built bottom-up in the BDD.

Saturation (Ciardo, Marmorstein, Siminiceanu 2001/2003) with a constraint (Zhao & Ciardo 2009), on BDDs whose
current and next copies of each bit sit side by side.  Positions p = 0 … P−1 are the current bits, top first;
each cluster T_e (an event or a group of events) has a *top* top(e), the highest position of its support, and
changes only the bits it *writes*.  For a set Z over the positions ≥ p and a constraint W,

    sat_p(Z, W) = the least Y ⊇ Z with Img_e(Y) ∧ W ⊆ Y for every e with top(e) ≥ p     (forward)

(Pre_e for backward fixpoints).  It is computed node by node: the cofactors of a node at position p are
saturated first (at p + 1, under W's cofactors), then the clusters with top p are fired on the node until it
stops growing.  Firing computes the relational product and saturates its results on the way up, walking Z, T_e
and W together: at a position T_e does not write, a cofactor of Z meets the same cofactor of T_e and of W; at
a written position, the source value a and target value w pair Z_a with T_e[a][w] and W_w (forward; W_a and
Z_w backward).  The targets are built directly over the current bits (no rename pass), only the part of the
BDD below the cluster's top is rebuilt, and unions of saturated sets stay saturated (closure under a relation
is preserved by union), so no result is saturated twice.  Results are memoised per (node, relation, constraint,
position); the memo lives for one fixpoint.

``Explorer`` in :mod:`.fixpoints` calls :meth:`Saturation.fixpoint` for the ``saturation`` strategy.  On the
``cudd`` backend the recursion runs in a native kernel (``_saturation.c``, the same algorithm in C over dd.cudd's
CUDD manager) when it is built; this module's Python recursion is the reference the tests compare it with, and
the path used for ``autoref`` (and wherever the kernel is missing, or ``SYMSUP_NATIVE=0``).
"""
from __future__ import annotations

import os
import sys
import threading
from typing import Any
from collections.abc import Callable

from symsup.symbolic.backend import Backend, Node, children
from symsup.symbolic.relations import Cluster


def _ptr(u: Node) -> int:
    """The DdNode address of a dd.cudd Function (``int(u)`` is the address + 2)."""
    return int(u) - 2


def _load_native() -> Any:
    """The bound native kernel, or None where it is not built, cannot bind to dd.cudd, or cannot find the CUDD
    manager inside a dd.cudd object (a trivial fixpoint on a fresh manager is the probe)."""
    try:
        import dd.cudd

        from symsup.symbolic import _saturation
        _saturation.bind(dd.cudd.__file__)
        bdd = dd.cudd.BDD()
        bdd.declare("x", "x'")
        one, x = bdd.true, bdd.var("x")
        r, _ = _saturation.fixpoint(one, bdd, 2, _ptr(one), _ptr(x), _ptr(one), True, [0], [1], [1], [], [], [],
                                    None)
        ok = r == _ptr(x)
        _saturation.release(one, bdd, 2, _ptr(one), r)
        del one, x
        return _saturation if ok else None
    except (ImportError, OSError, RuntimeError, ValueError):
        return None


NATIVE = _load_native()


def native_enabled(b: Backend) -> bool:
    """Whether saturation on ``b`` runs in the native kernel (``SYMSUP_NATIVE=0`` turns it off)."""
    return NATIVE is not None and b.name == "cudd" and os.environ.get("SYMSUP_NATIVE", "1") != "0"


class Saturation:
    """The positions, cluster tops and memo tables of saturation fixpoints over one list of clusters."""

    def __init__(self, b: Backend, clusters: list[Cluster], forward: bool,
                 tick: Callable[[int], None], native: bool | None = None) -> None:
        self.b, self.forward, self.tick = b, forward, tick
        self.native = native_enabled(b) if native is None else native
        bdd = b.bdd
        self.true, self.false, self.ite = b.true, b.false, bdd.ite
        pairs = _bit_pairs(b)
        cur_names = sorted(pairs, key=lambda c: min(b.level(c), b.level(pairs[c])))
        levels: dict[int, int] = {}
        self.P = P = len(cur_names)
        self.var = []
        for p, c in enumerate(cur_names):
            levels[b.level(c)] = p
            levels[b.level(pairs[c])] = p
            self.var.append(b.var(c))
        self.levels = levels
        self.adjacent = all(abs(b.level(c) - b.level(pairs[c])) == 1 for c in cur_names)
        self.cur_level = [b.level(c) for c in cur_names]
        self.next_level = [b.level(pairs[c]) for c in cur_names]
        self.pos_of_name = pos_of_name = ({c: p for p, c in enumerate(cur_names)}
                                          | {pairs[c]: p for p, c in enumerate(cur_names)})
        self.cur_names = cur_names
        self.rels: list[Node] = []
        self.written: list[frozenset[int]] = []
        self.last_written: list[int] = []
        self.tops: list[int] = []
        self.at: list[list[int]] = [[] for _ in range(P + 1)]
        for cl in clusters:
            w = frozenset(pos_of_name[n] for n in cl.qnext)
            supp = {pos_of_name[n] for n in bdd.support(cl.rel) if n in pos_of_name} | set(w)
            if not supp:
                continue  # a relation without support and writes is the identity: it adds nothing
            k = len(self.rels)
            self.rels.append(cl.rel)
            self.written.append(w)
            self.last_written.append(max(w, default=-1))
            self.at[min(supp)].append(k)
            self.tops.append(min(supp))
        nxt = [P] * (P + 1)
        for p in range(P - 1, -1, -1):
            nxt[p] = p if self.at[p] else nxt[p + 1]
        self.next_top = nxt
        self.fires = 0
        self._indices: tuple | None = None
        self._sat: dict = {}
        self._rp: dict = {}

    def fixpoint(self, z: Node, within: Node | None) -> Node:
        """μY. Z ∨ (W ∧ step(Y)), W = ``within`` (everything if None)."""
        b = self.b
        c = b.true if within is None else within
        z = z & c
        reordering = b.reordering()
        if reordering:  # positions are BDD levels: they must not move during the fixpoint
            b.configure_reordering(False)
        try:
            return self._native(z, c) if self.native else self._python(z, c)
        finally:
            if reordering:
                b.configure_reordering(True)

    def _python(self, z: Node, c: Node) -> Node:
        need = 4 * self.P + 1000
        if sys.getrecursionlimit() < need:
            sys.setrecursionlimit(need)
        try:
            return self._saturate(z, c, 0)
        finally:
            self._sat.clear()
            self._rp.clear()

    # A recursion step of the kernel takes ~100 bytes of C stack, at most a few per position: deep BDDs run
    # in a thread with a stack of their own rather than on the main thread's 8 MiB.
    STACK_PER_POSITION = 4096

    def _native(self, z: Node, c: Node) -> Node:
        return self._kernel(z, c, self.rels, [sorted(w) for w in self.written], self.tops, self.forward, False)

    def step(self, rel: Node, written: list[str], z: Node, c: Node) -> Node:
        """W ∧ Pre_T(Z) (Img_T for a forward instance) for one relation T writing the BDD variables ``written``
        (next copies), in one walk without a rename pass; the native kernel where enabled."""
        if not self.native:
            raise ValueError("a one-walk step needs the native kernel (see native_enabled)")
        w = sorted({self.pos_of_name[n] for n in written})
        return self._kernel(z, c, [rel], [w], [0], self.forward, True)

    def _kernel(self, z: Node, c: Node, rels: list[Node], written: list[list[int]], tops: list[int],
                forward: bool, step: bool) -> Node:
        b = self.b
        bdd = b.bdd
        index = bdd._index_of_var
        if self._indices is None:
            self._indices = ([index[n] for n in self.cur_names], [index[n + "'"] for n in self.cur_names],
                             [int(self.cur_level[p] < self.next_level[p]) for p in range(self.P)])
        cur, nxt, first = self._indices
        one = b.true
        nvars = len(index)
        args = (one, bdd, nvars, _ptr(one), _ptr(z), _ptr(c), forward, cur, nxt, first,
                [_ptr(r) for r in rels], written, tops, None if step else self.tick, step)
        out: dict[str, Any] = {}

        def run() -> None:
            try:
                out["r"] = NATIVE.fixpoint(*args)
            except BaseException as exc:  # re-raised in the caller's thread
                out["error"] = exc
        stack = self.STACK_PER_POSITION * self.P
        if stack <= 4 * 2 ** 20:
            run()
        else:
            old = threading.stack_size()
            threading.stack_size(min(stack + 2 ** 20, 2 ** 30))
            try:
                t = threading.Thread(target=run, name="saturation")
                t.start()
            finally:
                threading.stack_size(old)
            t.join()
        if "error" in out:
            raise out.pop("error")
        r, fires = out["r"]
        self.fires += fires
        try:
            return bdd._add_int(r + 2)
        finally:
            NATIVE.release(one, bdd, nvars, _ptr(one), r)

    # -- helpers -------------------------------------------------------------------------------------------------
    def _pos(self, u: Node) -> int:
        return self.levels.get(u.level, self.P)

    def _mk(self, p: int, r0: Node, r1: Node) -> Node:
        return r0 if r0 == r1 else self.ite(self.var[p], r1, r0)

    # -- saturation --------------------------------------------------------------------------------------------
    def _saturate(self, z: Node, c: Node, p: int) -> Node:
        """sat_p(Z, W) for Z ⊆ W."""
        b = self.b
        if z == b.false:
            return z
        p = self.next_top[p]
        if p == self.P or z == c:
            return z
        key = (z, c, p)
        r = self._sat.get(key)
        if r is not None:
            return r
        s = min(self._pos(z), self._pos(c), p)
        lv = self.cur_level[s]
        z0, z1 = children(z) if z.level == lv else (z, z)
        c0, c1 = children(c) if c.level == lv else (c, c)
        r = self._mk(s, self._saturate(z0, c0, s + 1), self._saturate(z1, c1, s + 1))
        if s == p:
            r = self._fire(r, c, p)
        self._sat[key] = r
        return r

    def _fire(self, r: Node, c: Node, p: int) -> Node:
        """Fire the clusters with top p on a node whose cofactors are saturated at p + 1, to a fixpoint; a
        cluster is fired again only when the node has grown since it last fired."""
        events = self.at[p]
        seen = [None] * len(events)
        product = self._product
        while True:
            grew = False
            for i, k in enumerate(events):
                if seen[i] is not None and seen[i] == r:
                    continue
                self.fires += 1
                self.tick(self.fires)
                seen[i] = r
                new = r | product(r, r, self.rels[k], c, p, k, True)
                if new != r:
                    r, grew = new, True
            if not grew:
                return r

    def _product(self, z: Node, zc: Node, t: Node, c: Node, p: int, k: int, top: bool = False) -> Node:
        """sat_p(W ∧ Img_{T}(Z), W) (Pre for backward) of a Z saturated at p under ``zc``; T = t is cluster k
        below its top.  At the top (``top``) the result's cofactors are saturated but clusters at p are not
        fired (the caller's loop does that)."""
        F = self.false
        if z == F or t == F or c == F:
            return F
        if t == self.true and self.last_written[k] < p:  # identity below: the image is Z itself
            return z if zc == c else self._saturate(z & c, c, p)
        np_ = self.next_top[p]
        if not top:
            key = (z, t, c, np_, k)
            r = self._rp.get(key)
            if r is not None:
                return r
        levels, P = self.levels, self.P
        lz, lzc, lt, lcc = z.level, zc.level, t.level, c.level
        if top:
            s = p
        else:
            s = min(levels.get(lz, P), levels.get(lzc, P), levels.get(lt, P), levels.get(lcc, P), np_)
            if s == P:  # constants only: T = true writes free bits, Z = W = true
                return z & c
        lc, ln = self.cur_level[s], self.next_level[s]
        z0, z1 = children(z) if lz == lc else (z, z)
        if zc is z:
            y0, y1 = z0, z1
        else:
            y0, y1 = children(zc) if lzc == lc else (zc, zc)
        c0, c1 = children(c) if lcc == lc else (c, c)
        product = self._product
        q = s + 1
        if s in self.written[k]:
            if lc < ln:  # the usual interleaving: current bit above its next copy
                ta, tb = children(t) if lt == lc else (t, t)
                t00, t01 = children(ta) if ta.level == ln else (ta, ta)
                t10, t11 = children(tb) if tb.level == ln else (tb, tb)
            else:
                ta, tb = children(t) if lt == ln else (t, t)
                t00, t10 = children(ta) if ta.level == lc else (ta, ta)
                t01, t11 = children(tb) if tb.level == lc else (tb, tb)
            if self.forward:  # target w collects the sources a
                r0 = product(z0, y0, t00, c0, q, k) | product(z1, y1, t10, c0, q, k)
                r1 = product(z0, y0, t01, c1, q, k) | product(z1, y1, t11, c1, q, k)
            else:  # source a collects the targets w
                r0 = product(z0, y0, t00, c0, q, k) | product(z1, y1, t01, c0, q, k)
                r1 = product(z0, y0, t10, c1, q, k) | product(z1, y1, t11, c1, q, k)
        else:
            t0, t1 = children(t) if lt == lc else (t, t)
            r0 = product(z0, y0, t0, c0, q, k)
            r1 = product(z1, y1, t1, c1, q, k)
        r = self._mk(s, r0, r1)
        if top:
            return r
        if s == np_:
            r = self._fire(r, c, s)
        self._rp[key] = r
        return r


def _bit_pairs(b: Backend) -> dict[str, str]:
    """current → next name of every bit of the manager (:mod:`.encoding` names the next copy of ``v`` ``v'``)."""
    names = set(b.variables)
    pairs = {v: v + "'" for v in b.variables if not v.endswith("'")}
    if any(n not in names for n in pairs.values()):
        raise ValueError("saturation needs a next copy v' of every current BDD variable v")
    return pairs
