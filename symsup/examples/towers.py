"""Cat-and-mouse towers: Wonham's cat-and-mouse maze stacked into floors, with several cats and mice.

Each floor is the classic five-room maze (rooms 0..4).  Cat doors (one-way): 2→0, 0→1, 1→2, 0→3, 3→4, 4→0, and
the uncontrollable two-way door 1↔3; mouse doors (one-way, controllable): 0→2, 2→1, 1→0, 0→4, 4→3, 3→0.
Floors f and f+1 are joined by an uncontrollable two-way cat staircase (room 1 of f ↔ room 3 of f+1) and a
controllable two-way mouse staircase (room 0 of f ↔ room 0 of f+1).  Every animal is a plant over the 5·F
rooms with its own events; cats start in room 2 of floor 0, mice in room 4 of the top floor, and an animal's
home is its only marked state.  One specification per room forbids a cat and a mouse there together: it
counts the cats and the mice present (states (c, 0) and (0, m)), all states marked.
"""
from __future__ import annotations

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

CAT_DOORS = [(2, 0, True), (0, 1, True), (1, 2, True), (0, 3, True), (3, 4, True), (4, 0, True),
             (1, 3, False), (3, 1, False)]
MOUSE_DOORS = [(0, 2), (2, 1), (1, 0), (0, 4), (4, 3), (3, 0)]


def _moves(kind: str, floors: int) -> list[tuple[int, int, bool, str]]:
    """(from room, to room, controllable, label) over all floors; rooms are numbered 5·floor + room."""
    out = []
    for f in range(floors):
        if kind == "cat":
            out += [(5 * f + a, 5 * f + b, c, f"{f}_{a}{b}") for a, b, c in CAT_DOORS]
            if f + 1 < floors:
                out += [(5 * f + 1, 5 * (f + 1) + 3, False, f"{f}up"), (5 * (f + 1) + 3, 5 * f + 1, False, f"{f}dn")]
        else:
            out += [(5 * f + a, 5 * f + b, True, f"{f}_{a}{b}") for a, b in MOUSE_DOORS]
            if f + 1 < floors:
                out += [(5 * f, 5 * (f + 1), True, f"{f}up"), (5 * (f + 1), 5 * f, True, f"{f}dn")]
    return out


def cat_mouse_tower(floors: int = 1, animals: int = 1) -> Problem:
    """F floors, ``animals`` cats and as many mice (F = animals = 1 is Wonham's original maze)."""
    rooms = 5 * floors
    plants, moves_of = [], []
    for kind, home in (("cat", 2), ("mouse", 5 * (floors - 1) + 4)):
        for k in range(animals):
            moves = [(a, b, c, f"{kind[0]}{k}_{lab}") for a, b, c, lab in _moves(kind, floors)]
            moves_of.append((kind, moves))
            plants.append(Automaton.build(f"{kind}{k}", {m[3]: m[2] for m in moves},
                                          [(str(a), lab, str(b)) for a, b, _, lab in moves], str(home), [str(home)],
                                          states=[str(r) for r in range(rooms)]))
    specs = []
    for r in range(rooms):
        states = [f"c{c}" for c in range(animals + 1)] + [f"m{m}" for m in range(1, animals + 1)]
        initial = (f"c{animals}" if r == 2 else "m" + str(animals) if r == 5 * (floors - 1) + 4 else "c0")
        events: dict[str, bool] = {}
        trans = []
        for kind, moves in moves_of:
            pre = "c" if kind == "cat" else "m"
            for a, b, c, lab in moves:
                if r not in (a, b):
                    continue
                events[lab] = c
                for n in range(animals + 1):
                    here = f"{pre}{n}" if n else "c0"
                    if b == r and n < animals:
                        trans.append((here, lab, f"{pre}{n + 1}"))
                    if a == r and n > 0:
                        trans.append((here, lab, f"{pre}{n - 1}" if n > 1 else "c0"))
        specs.append(Automaton.build(f"room{r}", events, trans, initial, states, states=states))
    return Problem(plants, specs)
