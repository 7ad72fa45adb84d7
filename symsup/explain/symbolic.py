"""The regions explanations need, for a symbolic supervisor: BDDs over its encoding, layered backward images.

With Pre_σ(Z) = ∃x'. T_σ(x, x') ∧ Z(x') and Pre_u = ∨_{σ ∈ Σu} Pre_σ, the layers towards a target D are
F_0 = D, F_{k+1} = F_k ∨ Pre_u(F_k); they are kept, and q has depth k iff q ∈ F_k ∖ F_{k−1}.  A concrete
witness is then picked one layer at a time (see :mod:`symsup.explain.paths`).  C is the supC fixpoint
recomputed with the engine's own fixpoints (before the final reachability step), and D_viol / D_block are
as in :mod:`symsup.explain.explicit`.
"""
from __future__ import annotations

from collections.abc import Callable

from symsup.explain.system import ProductSystem, State
from symsup.symbolic.backend import Node, make_backend
from symsup.symbolic.encoding import Encoding
from symsup.symbolic.fixpoints import Budget, Explorer, supc
from symsup.symbolic.ordering import DEFAULT_ORDER, variable_order
from symsup.symbolic.relations import Relations


class SymbolicRegions:
    """X, C and the layers F_k towards D_viol / D_block, as BDDs of the symbolic engine's own encoding of the
    problem (a manager of their own); X is the predicate ``contains``."""

    def __init__(self, system: ProductSystem, contains: Callable[[State], bool]) -> None:
        self.system = system
        self._contains = contains
        efa = system.problem.efa
        self.enc = Encoding(efa, variable_order(efa, DEFAULT_ORDER))
        self.b = make_backend("cudd", self.enc.variables)
        self.enc.bind(self.b)
        self.rels = Relations(efa, self.enc, self.b)
        self._c: Node | None = None
        self._coreach: Node | None = None
        self._layers: dict[str, list[Node]] = {}

    def _explorer(self) -> Explorer:
        return Explorer(self.b, "chaining", Budget(self.b, None, None, None))

    def _fixpoint(self) -> Node:
        if self._c is None:
            _, self._c, *_ = supc(self.b, self._explorer(), self.rels.clusters, self.enc.valid(), self.rels.initial,
                                 self.rels.marked, self.rels.bad, "reach-ctrl-nb-reach", {})
        return self._c

    def _holds(self, u: Node, q: State) -> bool:
        return self.b.evaluate(u, self.enc.assignment(q))

    def pre(self, z: Node, controllable: bool | None = None) -> Node:
        """Pre_σ(Z) or-ed over Σ (``controllable`` None), Σc (True) or Σu (False)."""
        b, out = self.b, self.b.false
        for r in self.rels.events.values():
            if r.rel != b.false and (controllable is None or r.controllable == controllable):
                out = out | b.preimage(r.rel, z, r.qnext, r.to_next)
        return out

    def in_supervisor(self, q: State) -> bool:
        """q ∈ X."""
        return bool(self._contains(q))

    def in_fixpoint(self, q: State) -> bool:
        """q ∈ C."""
        return self._holds(self._fixpoint(), q)

    def coreachable(self, q: State) -> bool:
        """Some marked state is reachable from q in G ‖ E."""
        if self._coreach is None:
            self._coreach = self._explorer().backward(self.rels.marked & self.enc.valid(), None,
                                                      self.rels.clusters, "coreach")
        return self._holds(self._coreach, q)

    def target(self, target: str) -> Node:
        """D_viol (``violation``) or D_block (``blocking``) over the valid codes."""
        c, valid = self._fixpoint(), self.enc.valid()
        if target == "violation":
            return valid & self.rels.bad & ~c
        return valid & ~c & ~self.rels.bad & ~self.rels.marked & ~self.pre(c)

    def depth(self, target: str, q: State) -> int | None:
        """The k with q ∈ F_k ∖ F_{k−1}, extending and keeping the layers F_0 ⊆ F_1 ⊆ … as far as needed."""
        layers = self._layers.setdefault(target, [])
        if not layers:
            layers.append(self.target(target))
        for k, f in enumerate(layers):
            if self._holds(f, q):
                return k
        while True:
            last = layers[-1]
            frontier = last & ~layers[-2] if len(layers) > 1 else last
            nxt = last | self.pre(frontier, controllable=False)
            if nxt == last:
                return None
            layers.append(nxt)
            if self._holds(nxt, q):
                return len(layers) - 1

    def layers(self, target: str) -> list[Node]:
        """The layers F_0 ⊆ F_1 ⊆ … computed so far for ``target``."""
        return list(self._layers.get(target, []))
