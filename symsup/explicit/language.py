"""Language equality of deterministic automata: L(a) = L(b) and Lm(a) = Lm(b)."""
from __future__ import annotations

from collections import deque

from symsup.model.automaton import Automaton


def distinguishing_string(a: Automaton, b: Automaton) -> list[str] | None:
    """A shortest string in which the closed or marked languages of ``a`` and ``b`` differ, else ``None``.

    Breadth-first search over reachable state pairs; since both are deterministic, the languages are equal iff
    at every reachable pair the enabled event sets and the marking agree.
    """
    da = {(s, a.events[e].name): d for s, e, d in a.transitions}
    db = {(s, b.events[e].name): d for s, e, d in b.transitions}
    enabled_a: dict[int, set[str]] = {}
    enabled_b: dict[int, set[str]] = {}
    for s, ev in da:
        enabled_a.setdefault(s, set()).add(ev)
    for s, ev in db:
        enabled_b.setdefault(s, set()).add(ev)
    start = (a.initial, b.initial)
    parent: dict[tuple[int, int], tuple[tuple[int, int], str] | None] = {start: None}
    queue = deque([start])

    def path(p: tuple[int, int], last: str | None) -> list[str]:
        out = [] if last is None else [last]
        while (step := parent[p]) is not None:
            p, ev = step
            out.append(ev)
        return out[::-1]

    while queue:
        p = queue.popleft()
        x, y = p
        if (x in a.marked) != (y in b.marked):
            return path(p, None)
        ea, eb = enabled_a.get(x, set()), enabled_b.get(y, set())
        if ea != eb:
            return path(p, min(ea ^ eb))
        for ev in sorted(ea):
            q = (da[x, ev], db[y, ev])
            if q not in parent:
                parent[q] = (p, ev)
                queue.append(q)
    return None


def equivalent(a: Automaton, b: Automaton) -> bool:
    """True iff L(a) = L(b) and Lm(a) = Lm(b)."""
    return distinguishing_string(a, b) is None
