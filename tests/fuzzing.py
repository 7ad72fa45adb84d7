"""Structure-aware mutation of a token list, shared by the CIF and .gen fuzz tests.

An edit is ``(kind, i, j)``, indices taken modulo the list's length: 0 delete token i, 1 duplicate it, 2 swap it
with one of the next three, 3 insert one of the grammar's tokens, 4 rename it (a name) to another name of the
text, 5 change it (a number), 6 exchange it (a keyword or operator) for a sibling.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from collections.abc import Callable


@dataclass(frozen=True)
class Grammar:
    is_name: Callable[[str], bool]
    is_number: Callable[[str], bool]
    renumber: Callable[[str, int], str]
    siblings: list[tuple[str, ...]]
    inserts: list[str]
    joiner: str = " "
    sibling: dict[str, tuple[str, ...]] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "sibling", {w: g for g in self.siblings for w in g})


def mutate(toks: list[str], ops: list[tuple[int, int, int]], g: Grammar) -> str:
    """Apply the edits to a copy of ``toks`` and join the result."""
    toks = list(toks)
    names = [t for t in toks if g.is_name(t) and t not in g.sibling]
    for kind, i, j in ops:
        if not toks:
            break
        i %= len(toks)
        t = toks[i]
        if kind == 0:
            del toks[i]
        elif kind == 1:
            toks.insert(i, t)
        elif kind == 2:
            k = (i + 1 + j % 3) % len(toks)
            toks[i], toks[k] = toks[k], t
        elif kind == 3 and g.inserts:
            toks.insert(i, g.inserts[j % len(g.inserts)])
        elif kind == 4 and g.is_name(t) and t not in g.sibling and names:
            toks[i] = names[j % len(names)]
        elif kind == 5 and g.is_number(t):
            toks[i] = g.renumber(t, j)
        elif kind == 6 and t in g.sibling:
            group = g.sibling[t]
            toks[i] = group[(group.index(t) + 1 + j) % len(group)]
    return g.joiner.join(toks)
