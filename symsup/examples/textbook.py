"""Textbook plants and specifications (Wonham, *Supervisory Control of Discrete-Event Systems*), and scalable
families built from them for tests and benchmarks.

Event naming follows TCT where it has one: odd-numbered events are controllable, even-numbered uncontrollable.
"""
from __future__ import annotations

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def machine(i: int | str) -> Automaton:
    """MACHi: Idle -α(start, c)-> Working -β(finish, u)-> Idle, Working -λ(break, u)-> Down -μ(repair, c)-> Idle."""
    a, b, brk, m = f"a{i}", f"b{i}", f"l{i}", f"m{i}"
    return Automaton.build(f"M{i}", {a: True, b: False, brk: False, m: True},
                           [("I", a, "W"), ("W", b, "I"), ("W", brk, "D"), ("D", m, "I")], "I", ["I"])


def buffer(name: str, put: list[str], take: list[str], capacity: int,
           controllable: dict[str, bool]) -> Automaton:
    """A buffer of ``capacity`` slots: each ``put`` event adds one part, each ``take`` event removes one.

    Overflow and underflow are not transitions, so the specification forbids them; all states are marked
    except that, as in Wonham's examples, only the empty buffer is marked.
    """
    trans = []
    for k in range(capacity + 1):
        if k < capacity:
            trans += [(str(k), e, str(k + 1)) for e in put]
        if k > 0:
            trans += [(str(k), e, str(k - 1)) for e in take]
    events = {e: controllable[e] for e in put + take}
    return Automaton.build(name, events, trans, "0", ["0"], states=[str(k) for k in range(capacity + 1)])


def small_factory(capacity: int = 1) -> Problem:
    """MACH1 ‖ MACH2 with buffer BUF (β1 puts, α2 takes) and breakdown/repair priority BR (repair M2 first).

    With capacity 1 supC has 12 states and 24 transitions (Wonham, §3.7: SUPER (12, 24)).
    """
    m1, m2 = machine(1), machine(2)
    buf = buffer("BUF", ["b1"], ["a2"], capacity, {"b1": False, "a2": True})
    br = Automaton.build("BR", {"l2": False, "m2": True, "m1": True},
                         [("0", "l2", "1"), ("1", "m2", "0"), ("0", "m1", "0")], "0", ["0", "1"])
    return Problem([m1, m2], [buf, br])


def small_factory_chain(n: int, capacity: int) -> Problem:
    """n machines in a line with a buffer of ``capacity`` between each pair (β_i puts, α_{i+1} takes), and
    repair priority of every machine over its predecessor (μ_i only while M_{i+1} is not down)."""
    machines = [machine(i) for i in range(1, n + 1)]
    specs = []
    for i in range(1, n):
        specs.append(buffer(f"B{i}", [f"b{i}"], [f"a{i + 1}"], capacity, {f"b{i}": False, f"a{i + 1}": True}))
        specs.append(Automaton.build(
            f"BR{i}", {f"l{i + 1}": False, f"m{i + 1}": True, f"m{i}": True},
            [("0", f"l{i + 1}", "1"), ("1", f"m{i + 1}", "0"), ("0", f"m{i}", "0")], "0", ["0", "1"]))
    return Problem(machines, specs)


def transfer_line(capacity1: int = 3, capacity2: int = 1) -> Problem:
    """Wonham's transfer line: M1 (1 c, 2 u) → B1 → M2 (3 c, 4 u) → B2 → TU test unit (5 c; 60 u pass,
    80 u fail, returns the part to B1).  With B1 capacity 3 and B2 capacity 1, supC is (28, 65)."""
    return transfer_line_chain(1, capacity1, capacity2)


def transfer_line_chain(stages: int, capacity1: int = 3, capacity2: int = 1) -> Problem:
    """``stages`` transfer lines in series: the parts passing test unit TU_k (event 60_k) feed stage k+1's M1."""
    plants, specs = [], []
    ctrl = {}
    for k in range(1, stages + 1):
        s = "" if stages == 1 else f"_{k}"
        e = {n: f"{n}{s}" for n in ("1", "2", "3", "4", "5", "60", "80")}
        plants.append(Automaton.build(f"M1{s}", {e["1"]: True, e["2"]: False},
                                      [("0", e["1"], "1"), ("1", e["2"], "0")], "0", ["0"]))
        plants.append(Automaton.build(f"M2{s}", {e["3"]: True, e["4"]: False},
                                      [("0", e["3"], "1"), ("1", e["4"], "0")], "0", ["0"]))
        plants.append(Automaton.build(f"TU{s}", {e["5"]: True, e["60"]: False, e["80"]: False},
                                      [("0", e["5"], "1"), ("1", e["60"], "0"), ("1", e["80"], "0")], "0", ["0"]))
        ctrl.update({e["1"]: True, e["2"]: False, e["3"]: True, e["4"]: False, e["5"]: True,
                     e["60"]: False, e["80"]: False})
        specs.append(buffer(f"B1{s}", [e["2"], e["80"]], [e["3"]], capacity1, ctrl))
        specs.append(buffer(f"B2{s}", [e["4"]], [e["5"]], capacity2, ctrl))
        if k > 1:  # stage k's input buffer is fed by stage k−1's passed parts instead of an unlimited source
            prev = f"60_{k - 1}"
            specs.append(buffer(f"L{k}", [prev], [e["1"]], capacity2, {**ctrl, prev: False}))
    return Problem(plants, specs)


def dining_philosophers(n: int) -> Problem:
    """n philosophers round a table, forks as plants, every event controllable.

    Philosopher i takes its left fork i (``tl_i``) and its right fork i+1 (``tr_i``) in either order, eats,
    and puts both down (``put_i``).  Fork j is free, held by philosopher j (as left), or by j−1 (as right).
    Everything is marked when idle.  The 3^n fork configurations are reachable; the two where every philosopher
    holds one fork (all left, all right) deadlock, so supC has 3^n − 2 states.
    """
    plants = []
    for i in range(n):
        tl, tr, put = f"tl{i}", f"tr{i}", f"put{i}"
        plants.append(Automaton.build(f"P{i}", {tl: True, tr: True, put: True},
                                      [("T", tl, "L"), ("T", tr, "R"), ("L", tr, "E"), ("R", tl, "E"),
                                       ("E", put, "T")], "T", ["T"]))
    for j in range(n):
        left_of, right_of = j, (j - 1) % n  # fork j is philosopher j's left and philosopher j−1's right
        plants.append(Automaton.build(
            f"F{j}", {f"tl{left_of}": True, f"put{left_of}": True, f"tr{right_of}": True, f"put{right_of}": True},
            [("free", f"tl{left_of}", "L"), ("L", f"put{left_of}", "free"),
             ("free", f"tr{right_of}", "R"), ("R", f"put{right_of}", "free")], "free", ["free"]))
    return Problem(plants, [])
