"""Guards of the controllable events.

For σ ∈ Σc the guard is the set of supervisor states where σ may occur: g_σ = X ∧ Pre_{T_σ}(X) (the plant and
the specifications enable σ and the successor is a supervisor state).  Ψ(σ, x) = g_σ(x) wherever it matters,
i.e. on the care set X ∧ PE_σ (a supervisor state where the plant enables σ), so g_σ is simplified with
Coudert–Madre ``restrict`` against that care set; the unsimplified BDD is kept when restrict does not make
it smaller.
"""
from __future__ import annotations

from symsup.symbolic.backend import Backend, Node
from symsup.symbolic.relations import Relations


def compute_guards(b: Backend, rels: Relations, reach: Node) -> dict[str, Node]:
    """g_σ for every σ ∈ Σc, restricted to the care set X ∧ PE_σ."""
    guards: dict[str, Node] = {}
    for name, r in rels.events.items():
        if not r.controllable:
            continue
        allowed = b.preimage(r.rel, reach, r.qnext, r.to_next) & reach
        care = reach & r.plant_enabled
        g = b.restrict(allowed, care) if care != b.false else b.false
        guards[name] = g if b.dag_size(g) <= b.dag_size(allowed) else allowed
    return guards
