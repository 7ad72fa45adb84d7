"""The symbolic route: reduced guards (Miremadi, Åkesson & Lennartson, "Symbolic computation of reduced guards
in supervisory control", IEEE T-ASE 8(4), 2011), for supervisors too large to enumerate.

For σ ∈ Σc the supervisor's guard must equal A_σ = X ∧ Pre_σ(X) (σ leads into X) only on the care set
C_σ = X ∧ PE_σ (controlled states where the plant enables σ): elsewhere the plant blocks σ or the closed loop
never goes. Among the functions g with g ∧ C_σ = A_σ ∧ C_σ, a small one is found by

1. Coudert–Madre ``restrict`` of A_σ to C_σ (what the engine already keeps as g_σ when it is smaller), then
2. eliminating whole model variables (all BDD bits of one variable) from the support: for a variable v in
   support(g), the candidates ∃v.(g ∧ C_σ) and ∀v.(g ∨ ¬C_σ), each restricted to C_σ again, are kept when they
   still agree with A_σ on C_σ and are no larger — the guard then no longer reads v (ESCET's and Miremadi et
   al.'s observation that most guards depend on few variables once the plant's own constraints are discounted).

Every result is checked on the care set (one BDD equality) before it is used.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from symsup.errors import SymsupError


@dataclass(frozen=True)
class GuardSize:
    """BDD nodes of σ's guard: ``full`` = A_σ, ``restricted`` = the engine's g_σ, ``reduced`` = after variable
    elimination; ``variables_*``: model variables read."""

    event: str
    full: int
    restricted: int
    reduced: int
    variables_full: int
    variables_reduced: int


def _variables(sup: Any, u: Any) -> list[int]:
    """The model variables whose bits are in support(u)."""
    support = sup.backend.bdd.support(u)
    return [i for i, bits in enumerate(sup.state_bits) if support & set(bits)]


def reduced_guard(sup: Any, event: str) -> tuple[Any, GuardSize]:
    """A small g with g ∧ C_σ = A_σ ∧ C_σ for controllable ``event`` of a symbolic supervisor (module docstring)."""
    b = sup.backend
    full = sup.allowed(event)
    care = sup.controlled & sup.relations.events[event].plant_enabled
    target = full & care
    start = sup.guard(event)
    g = start if b.dag_size(start) <= b.dag_size(full) else full
    if care == b.false:
        g = b.false
    for v in sorted(_variables(sup, g), key=lambda v: -len(sup.state_bits[v])):
        if v not in _variables(sup, g):
            continue
        bits = list(sup.state_bits[v])
        for h in (b.exist(bits, g & care), ~b.exist(bits, ~g & care)):
            h2 = b.restrict(h, care) if care != b.false else h
            h2 = h2 if b.dag_size(h2) <= b.dag_size(h) else h
            if (h2 & care) == target and b.dag_size(h2) <= b.dag_size(g):
                g = h2
                break
    if (g & care) != target:  # restrict and the checks above keep this; a failure is a bug
        raise SymsupError(f"reduced guard of {event!r} differs from X ∧ Pre(X) on its care set")
    return g, GuardSize(event, b.dag_size(full), b.dag_size(start), b.dag_size(g), len(_variables(sup, full)),
                        len(_variables(sup, g)))


def reduced_guards(sup: Any) -> tuple[dict[str, Any], list[GuardSize], float]:
    """The reduced guard of every σ ∈ Σc of a symbolic supervisor, their sizes, and the seconds taken."""
    if not hasattr(sup, "allowed") or not hasattr(sup, "backend"):
        raise SymsupError("reduced guards need the symbolic engine's supervisor (--method symbolic)")
    t0 = time.perf_counter()
    guards, sizes = {}, []
    for name, controllable in sup.model.events:
        if controllable and name in sup.relations.events:
            guards[name], size = reduced_guard(sup, name)
            sizes.append(size)
    return guards, sizes, time.perf_counter() - t0


def summary(sizes: list[GuardSize], seconds: float) -> dict[str, Any]:
    """The JSON fields: nodes summed over Σc (``full`` A_σ, ``restricted`` the engine's guards, ``reduced``),
    model variables read summed over Σc, and the seconds."""
    return {"guard_nodes": {"full": sum(s.full for s in sizes), "restricted": sum(s.restricted for s in sizes),
                            "reduced": sum(s.reduced for s in sizes)},
            "guard_variables": {"full": sum(s.variables_full for s in sizes),
                                "reduced": sum(s.variables_reduced for s in sizes)},
            "guard_seconds": round(seconds, 6)}
