"""Concrete witnesses: one state picked per layer, and shortest runs of G ‖ E by breadth-first search.

``descend`` turns layers into a path: from q at depth k it takes the first σ ∈ Σu (in Σ order) whose successor
δ(σ, q) lies at depth k − 1, until depth 0.  Both engines answer ``depth`` the same way, so both give the same
witness.
"""
from __future__ import annotations

from collections import deque
from typing import Protocol
from collections.abc import Callable

from symsup.explain.system import State, System


class Regions(Protocol):
    """What an engine provides to the explanations (see :mod:`.explicit` and :mod:`.symbolic`)."""

    def in_supervisor(self, q: State) -> bool: ...
    def in_fixpoint(self, q: State) -> bool: ...
    def coreachable(self, q: State) -> bool: ...
    def depth(self, target: str, q: State) -> int | None: ...


def descend(system: System, q: State, depth: Callable[[State], int | None]) -> list[tuple[int, State]]:
    """An uncontrollable path (e, q') … from q down the layers to depth 0 (q must have a depth)."""
    k = depth(q)
    assert k is not None
    steps: list[tuple[int, State]] = []
    while k > 0:
        for e, d in ((u, d) for u in system.uncontrollable for d in system.steps(q, u)):
            if depth(d) == k - 1:
                steps.append((e, d))
                q, k = d, k - 1
                break
        else:  # pragma: no cover - the layers guarantee a successor one layer down
            raise AssertionError("no successor one layer down")
    return steps


def shortest_run(system: System, start: State, goal: Callable[[State], bool],
                 allowed: Callable[[State], bool] = lambda q: True) -> list[tuple[int, State]] | None:
    """A shortest run from ``start`` to a state satisfying ``goal`` through ``allowed`` states (BFS, Σ order)."""
    if goal(start):
        return []
    parent: dict[State, tuple[State, int] | None] = {start: None}
    queue = deque([start])
    while queue:
        q = queue.popleft()
        for e, d in system.successors(q):
            if d in parent or not allowed(d):
                continue
            parent[d] = (q, e)
            if goal(d):
                steps = []
                while (step := parent[d]) is not None:
                    p, ev = step
                    steps.append((ev, d))
                    d = p
                return steps[::-1]
            queue.append(d)
    return None
