"""Hand-made control problems with known answers, and small helpers for the explain tests."""
from __future__ import annotations

from symsup.explicit import synthesize as explicit_synthesize
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.symbolic import synthesize as symbolic_synthesize

CTRL = {"a": True, "b": True, "c": True, "d": True, "e": True, "f": True, "g": True, "h": True,
        "u": False, "v": False, "w": False}


def handmade() -> Problem:
    """G: 0* -a-> 1 -u-> 2 -b-> 0, 1 -b-> 0, 0 -c-> 3 (a dead end), 0 -d-> 4 -v-> 5 -w-> 6 -u-> 0,
    0 -e-> 7 -f-> 1, 0 -g-> 0, 0 -h-> 0.  E forbids u and g.  So 1 and 6 violate E, 3 blocks, 7 reaches a
    marked state only through 1; X = {0} with a, c, d, e, g disabled and h enabled."""
    t = [("0", "a", "1"), ("1", "u", "2"), ("2", "b", "0"), ("1", "b", "0"), ("0", "c", "3"), ("0", "d", "4"),
         ("4", "v", "5"), ("5", "w", "6"), ("6", "u", "0"), ("0", "e", "7"), ("7", "f", "1"), ("0", "g", "0"),
         ("0", "h", "0")]
    g = Automaton.build("G", CTRL, t, "0", ["0"])
    e = Automaton.build("E", {"u": False, "g": True}, [], "x", ["x"])
    return Problem([g], [e])


def sequence(name: str, word: list[str], flags: dict[str, bool]) -> Automaton:
    """The automaton of the single string ``word`` (and its prefixes)."""
    t = [(f"s{i}", w, f"s{i + 1}") for i, w in enumerate(word)]
    return Automaton.build(name, {w: flags[w] for w in word}, t, "s0", [f"s{len(word)}"])


def runs(a: Automaton, word: tuple[str, ...] | list[str]) -> bool:
    """word ∈ L(a)."""
    q = a.initial
    nxt = {(s, a.events[e].name): d for s, e, d in a.transitions}
    for w in word:
        if (q, w) not in nxt:
            return False
        q = nxt[q, w]
    return True


def synthesize(problem: Problem, engine: str):
    return explicit_synthesize(problem) if engine == "explicit" else symbolic_synthesize(problem)
