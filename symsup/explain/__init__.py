"""Answers a person can act on: the whole control problem A ⊆ L(S/G) ⊆ E, "why disabled?", "why blocking?".

``check_minimal(problem, supervisor, A)`` decides A ⊆ L(S/G) for the supremal supervisor and gives a shortest
counterexample; ``why_disabled(problem, supervisor, state, event)`` the uncontrollable continuation that makes
Ψ(σ, q) = 0 (or, for an empty supervisor, why x0 was removed); ``why_blocking(problem)`` a deadlock or livelock
witness of G ‖ E.  Explicit and symbolic supervisors give the same answers.  :class:`Explainer` keeps the
product and the layers between questions.  :mod:`.render` prints answers as text or Graphviz.
"""
from __future__ import annotations

from collections.abc import Sequence

from symsup.explain import disabled, minimal
from symsup.explain.blocking import why_blocking
from symsup.explain.explicit import ExplicitRegions
from symsup.explain.paths import Regions
from symsup.explain.result import Explanation, MinimalResult, Trace
from symsup.explain.system import ProductSystem
from symsup.errors import SymsupError
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.supervisor import Supervisor

__all__ = ["Explainer", "check_minimal", "why_disabled", "why_removed", "why_blocking", "Explanation",
           "MinimalResult", "Trace"]


def regions_for(system: ProductSystem, supervisor: Supervisor, engine: str | None = None) -> Regions:
    """The regions of ``supervisor``'s questions, computed by ``engine`` (default: the engine that synthesized
    it): explicit arrays on the reachable product, or BDD layers for products too large to enumerate.  Either
    way X is the supervisor's own ``contains``, so the two engines' supervisors are checked against each other
    whenever both are explained."""
    if supervisor.problem is not system.problem:
        raise SymsupError("the supervisor was synthesized for another problem")
    engine = engine or supervisor.method
    if engine == "explicit":
        return ExplicitRegions(system, contains=supervisor.contains)
    if engine == "symbolic":
        from symsup.explain.symbolic import SymbolicRegions
        return SymbolicRegions(system, supervisor.contains)
    raise SymsupError(f"unknown explanation engine {engine!r} (choose from explicit, symbolic)")


class Explainer:
    """Questions about one supervisor S of one problem; the product, C and the layers are computed once."""

    def __init__(self, problem: Problem, supervisor: Supervisor) -> None:
        self.problem = problem
        self.supervisor = supervisor
        self.system = ProductSystem(problem)
        self.regions = regions_for(self.system, supervisor)

    def check_minimal(self, minimal_automata: Sequence[Automaton]) -> MinimalResult:
        return minimal.check_minimal(self.system, self.regions, self.supervisor.empty, minimal_automata)

    def why_disabled(self, state: str | Sequence[int] | None, event: str | None) -> Explanation:
        return disabled.why_disabled(self.system, self.regions, self.supervisor.empty, state, event)

    def why_removed(self, state: str | Sequence[int]) -> Explanation:
        return disabled.why_removed(self.system, self.regions, state)


def check_minimal(problem: Problem, supervisor: Supervisor, minimal_automata: Sequence[Automaton]
                  ) -> MinimalResult:
    """Is A = L(A_1 ‖ … ‖ A_k) ⊆ L(S/G) for the supremal S?  If not, a shortest counterexample and its reason."""
    return Explainer(problem, supervisor).check_minimal(minimal_automata)


def why_disabled(problem: Problem, supervisor: Supervisor, state: str | Sequence[int] | None,
                 event: str | None) -> Explanation:
    """Why Ψ(event, state) = 0 (``state``: ``q1.q2...``, ``C1=q1,...`` or an index tuple); for an empty
    supervisor, why the initial state was removed (state and event may then be None)."""
    return Explainer(problem, supervisor).why_disabled(state, event)


def why_removed(problem: Problem, supervisor: Supervisor, state: str | Sequence[int]) -> Explanation:
    """Why a state of G ‖ E is not a state of S/G."""
    return Explainer(problem, supervisor).why_removed(state)
