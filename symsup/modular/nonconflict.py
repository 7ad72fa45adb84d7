"""The nonconflict check of local supervisors, symbolically: reachability and coreachability of their conjunction.

The closed loop is the synchronous product C = G_1 ‖ … ‖ G_n ‖ S_1 ‖ … ‖ S_k of the plant automata and the local
supervisors' automata (S_j over Σ(G_{M_j}), self-looped elsewhere), all encoded as the symbolic engine encodes a
problem.  With R = μZ. {x0} ∨ Img_T(Z) and N = μZ. (R ∧ Qm) ∨ (R ∧ Pre_T(Z)), the supervisors are
*nonconflicting* iff R ⊆ N, i.e. L̄m(C) = L(C).  A witness of a conflict is a shortest string from x0 into
B = R ∧ ¬N: with the breadth-first layers F_0 = {x0}, F_{d+1} = Img_T(F_d) ∖ (F_0 ∨ … ∨ F_d), the first d with
F_d ∧ B ≠ ∅, one state picked there and a predecessor picked in each earlier layer.
"""
from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.symbolic import freeing, setup
from symsup.symbolic.backend import Node
from symsup.symbolic.fixpoints import DEFAULT_STRATEGY, Explorer
from symsup.symbolic.ordering import DEFAULT_ORDER


class ClosedLoop:
    """R, N and the counts of C = G ‖ S_1 ‖ … ‖ S_k (module docstring), in a BDD manager of its own; a state of
    C is one index per automaton of ``automata`` (plants, then supervisors)."""

    def __init__(self, automata: Sequence[Automaton], backend: str = "cudd", order: str = DEFAULT_ORDER,
                 strategy: str = DEFAULT_STRATEGY, time_limit: float | None = None) -> None:
        self.problem = Problem(automata)
        freeing(lambda: self._build(backend, order, strategy, time_limit))

    def _build(self, backend: str, order: str, strategy: str, time_limit: float | None) -> None:
        self.enc, self.rels, budget = setup(self.problem.efa, backend, order, False, None, time_limit, None)
        b, rels = self.rels.b, self.rels
        self.b = b
        explorer = Explorer(b, strategy, budget)
        self.reach = explorer.forward(rels.initial, None, rels.clusters, "reach(C)")
        self.coreach = explorer.backward(rels.marked & self.reach, self.reach, rels.clusters, "coreach(C)")
        self.blocking = self.reach & ~self.coreach
        self.states = b.count(self.reach, list(self.enc.current_vars))

    @cached_property
    def transitions(self) -> int:
        """|{(x, σ) : x ∈ R, σ defined at x}| (C is deterministic: one successor per pair)."""
        b, current = self.b, list(self.enc.current_vars)
        return sum(b.count(self.reach & b.exist(r.qnext, r.rel), current)
                   for r in self.rels.events.values() if r.rel != b.false)

    @property
    def nonconflicting(self) -> bool:
        """R ⊆ N: every reachable state of C reaches a marked one."""
        return self.blocking == self.b.false

    def contains(self, state: Sequence[int]) -> bool:
        """The state (one index per automaton) is in R."""
        return self.b.evaluate(self.reach, self.enc.assignment(state))

    def witness(self) -> tuple[list[str], tuple[int, ...]] | None:
        """(a shortest string to a state of B, that state), or None when nonconflicting."""
        if self.nonconflicting:
            return None
        b, enc, rels = self.b, self.enc, self.rels
        layers = [rels.initial & self.reach]
        seen = layers[0]
        while layers[-1] & self.blocking == b.false:
            step: Node = b.false
            for c in rels.clusters:
                step = step | b.image(c.rel, layers[-1], c.qcur, c.to_cur)
            layers.append(step & ~seen)
            seen = seen | layers[-1]
        q = self._pick(layers[-1] & self.blocking)
        end, events = q, []
        names = [n for n, _ in self.problem.efa.events]
        for layer in reversed(layers[:-1]):
            target = enc.state(q)
            for r in rels.events.values():  # Σ order: the first event with a predecessor in the layer
                pre = b.preimage(r.rel, target, r.qnext, r.to_next) & layer
                if pre != b.false:
                    q = self._pick(pre)
                    events.append(names[r.index])
                    break
        return events[::-1], end

    def _pick(self, u: Node) -> tuple[int, ...]:
        a = next(iter(self.b.bdd.pick_iter(u, care_vars=set(self.enc.current_vars))))
        return self.enc.decode(a)
