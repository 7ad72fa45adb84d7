"""Problems written for modular synthesis: specifications as separate automata over asynchronous plants.

``forks_as_specs(n)``: the dining philosophers with the philosophers as plants (disjoint alphabets) and each
fork a specification (the fork j is free, held by philosopher j as left fork, or by j−1 as right fork); the
local supervisors are nonconflicting with each other pairwise but not all together (all left forks taken).
``two_resources()``: users A and B take resources R1, R2 in opposite orders (A: a1 then a2; B: b2 then b1) and
release both (ra, rb); one specification per resource.  Each module alone is nonblocking; together they
deadlock after a1 b2.
"""
from __future__ import annotations

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def forks_as_specs(n: int) -> Problem:
    """n philosophers (plants) and n forks (specifications); every event controllable."""
    plants, specs = [], []
    for i in range(n):
        tl, tr, put = f"tl{i}", f"tr{i}", f"put{i}"
        plants.append(Automaton.build(f"P{i}", {tl: True, tr: True, put: True},
                                      [("T", tl, "L"), ("T", tr, "R"), ("L", tr, "E"), ("R", tl, "E"),
                                       ("E", put, "T")], "T", ["T"]))
    for j in range(n):
        left, right = j, (j - 1) % n
        specs.append(Automaton.build(
            f"F{j}", {f"tl{left}": True, f"put{left}": True, f"tr{right}": True, f"put{right}": True},
            [("free", f"tl{left}", "L"), ("L", f"put{left}", "free"),
             ("free", f"tr{right}", "R"), ("R", f"put{right}", "free")], "free", ["free", "L", "R"]))
    return Problem(plants, specs)


def two_resources() -> Problem:
    """The two-resource deadlock (module docstring)."""
    a = Automaton.build("A", {"a1": True, "a2": True, "ra": True},
                        [("0", "a1", "1"), ("1", "a2", "2"), ("2", "ra", "0")], "0", ["0"])
    b = Automaton.build("B", {"b2": True, "b1": True, "rb": True},
                        [("0", "b2", "1"), ("1", "b1", "2"), ("2", "rb", "0")], "0", ["0"])
    r1 = Automaton.build("R1", {"a1": True, "ra": True, "b1": True, "rb": True},
                         [("free", "a1", "A"), ("A", "ra", "free"), ("free", "b1", "B"), ("B", "rb", "free")],
                         "free", ["free", "A", "B"])
    r2 = Automaton.build("R2", {"a2": True, "ra": True, "b2": True, "rb": True},
                         [("free", "a2", "A"), ("A", "ra", "free"), ("free", "b2", "B"), ("B", "rb", "free")],
                         "free", ["free", "A", "B"])
    return Problem([a, b], [r1, r2])
