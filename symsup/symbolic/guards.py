"""Guards of the controllable events: the one derivation, for every model.

For σ ∈ Σc the guard is the set of supervisor states where σ may occur: g_σ = X ∧ Pre_{T_σ}(X) (the plant and
the requirements enable σ and a successor is a supervisor state).  Ψ(σ, x) = g_σ(x) wherever it matters,
i.e. on the care set X ∧ PE_σ (a supervisor state where the plant enables σ), so g_σ is simplified with
Coudert–Madre ``restrict`` against that care set; the unsimplified BDD is kept when restrict does not make
it smaller.
"""
from __future__ import annotations

from collections.abc import Callable

from symsup.symbolic.backend import Backend, Node
from symsup.symbolic.relations import Relations
from symsup.symbolic.saturation import Saturation


def allowed(b: Backend, rels: Relations, event: str, reach: Node, steps: Saturation) -> Node:
    """X ∧ Pre_{T_σ}(X): the supervisor states where σ leads into X (in one walk where ``steps`` has the
    native kernel)."""
    r = rels.events[event]
    if steps.native:
        return steps.step(r.rel, r.qnext, reach, reach)
    return b.preimage(r.rel, reach, r.qnext, r.to_next) & reach


def compute_guards(b: Backend, rels: Relations, reach: Node, allowed_in: Callable[[str], Node]) -> dict[str, Node]:
    """g_σ for every σ ∈ Σc, restricted to the care set X ∧ PE_σ; ``allowed_in(σ)`` gives X ∧ Pre_{T_σ}(X)
    (the supervisor caches it)."""
    return {name: guard_of(b, rels, name, reach, allowed_in(name))
            for name, r in rels.events.items() if r.controllable}


def guard_of(b: Backend, rels: Relations, event: str, reach: Node, full: Node) -> Node:
    """g_σ from ``full`` = X ∧ Pre_{T_σ}(X): restricted to X ∧ PE_σ where that makes it smaller."""
    care = reach & rels.events[event].plant_enabled
    g = b.restrict(full, care) if care != b.false else b.false
    return g if b.dag_size(g) <= b.dag_size(full) else full
