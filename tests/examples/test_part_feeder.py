"""The part feeder's DES model (symsup.examples.part_feeder) against hand-counted small instances: each automaton
of the one- and two-fence models as its docstring describes it, the plant's reachable states and transitions,
the supervisor against a by-hand product construction, both engines agreeing for one to four fences, the CIF
text giving the same supervisor, and the behaviours the specifications forbid (and allow) checked state by state
through the supervisor's interface."""
from __future__ import annotations

import pytest

import symsup
from symsup.examples.part_feeder import part_feeder_problem
from symsup.model.problem import Problem
from symsup.synthesis import plant_states

METHODS = ("explicit", "symbolic")


def _automata(problem: Problem) -> dict:
    return {a.name: a for a in problem.components}


def _named(a) -> set[tuple[str, str, str]]:
    """An automaton's transitions by name."""
    return {(a.states[s], a.events[e].name, a.states[d]) for s, e, d in a.transitions}


def _hold_by_hand(k: int) -> set[tuple[str, str, str]]:
    holding = ("Touch", "Oriented", "Misoriented")
    return ({("Free", f"contact_{k}", "Touch")} | {(s, f"oriented_{k}", "Oriented") for s in holding}
            | {(s, f"misoriented_{k}", "Misoriented") for s in holding} | {(s, f"lost_{k}", "Free") for s in holding})


# name: (states, transitions, initial, marked), counted by hand from the module docstring.
# N = 1: FENCE_1 extend, retract, sweep = 3; HOLD_1 contact + 3 oriented + 3 misoriented + 3 lost = 10;
# PART arrive, reach_1, passed_1 = 3 (Waiting, Up_1, At_1, Gone); AHEAD_1 extend_1 in Clear, reach_1 = 2;
# RELEASE_1 (the last fence) HOLD_1's states × Coming, Past: HOLD_1's 10 edges in both halves, passed_1 from the
# 4 Coming states, retract_1 in Oriented.Coming, Misoriented.Coming and the 4 Past states = 30; SWEEP_1 (the last
# fence) one state and no transition.
ONE_FENCE = {
    "FENCE_1": (2, 3, "Retracted", {"Retracted"}),
    "HOLD_1": (4, 10, "Free", {"Free"}),
    "PART": (4, 3, "Waiting", {"Gone"}),
    "AHEAD_1": (2, 2, "Clear", {"Clear", "Blocked"}),
    "RELEASE_1": (8, 30, "Free.Coming", {f"{h}.{w}" for h in ("Free", "Touch", "Oriented", "Misoriented")
                                         for w in ("Coming", "Past")}),
    "SWEEP_1": (1, 0, "Never", {"Never"}),
}


def test_one_fence_automata_counted_by_hand():
    p = part_feeder_problem(1)
    assert [a.name for a in p.plants] == ["FENCE_1", "HOLD_1", "PART"]
    assert [a.name for a in p.specs] == ["AHEAD_1", "RELEASE_1", "SWEEP_1"]
    for name, a in _automata(p).items():
        states, transitions, initial, marked = ONE_FENCE[name]
        assert (a.num_states, a.num_transitions) == (states, transitions), name
        assert a.states[a.initial] == initial, name
        assert {a.states[m] for m in a.marked} == marked, name


def test_two_fence_automata_by_hand():
    """N = 2: RELEASE_1 (not the last) has retract_1 in Oriented.Coming and the Past states only (29); SWEEP_1
    pairs HOLD_1's state with FENCE_2's (4 · 2 = 8 states): HOLD_1's 10 edges in both halves, extend_2 in the 4 R
    states, retract_2 and sweep_2 in the 4 E states, sweep_1 in Misoriented.E alone (20 + 4 + 8 + 1 = 33);
    AHEAD_k stays Blocked."""
    a = _automata(part_feeder_problem(2))
    assert _named(a["FENCE_2"]) == {("Retracted", "extend_2", "Extended"), ("Extended", "retract_2", "Retracted"),
                                    ("Extended", "sweep_2", "Retracted")}
    assert _named(a["HOLD_2"]) == _hold_by_hand(2)
    assert _named(a["PART"]) == {("Waiting", "arrive", "Up_1"), ("Up_1", "reach_1", "At_1"),
                                 ("At_1", "passed_1", "Up_2"), ("Up_2", "reach_2", "At_2"),
                                 ("At_2", "passed_2", "Gone")}
    assert _named(a["AHEAD_2"]) == {("Clear", "extend_2", "Clear"), ("Clear", "reach_2", "Blocked")}
    holds = ("Free", "Touch", "Oriented", "Misoriented")
    for k, coming in ((1, ("Oriented",)), (2, ("Oriented", "Misoriented"))):
        halves = {(f"{s}.{w}", e, f"{d}.{w}") for s, e, d in _hold_by_hand(k) for w in ("Coming", "Past")}
        assert _named(a[f"RELEASE_{k}"]) == (halves | {(f"{h}.Coming", f"passed_{k}", f"{h}.Past") for h in holds}
                                             | {(f"{h}.Coming", f"retract_{k}", f"{h}.Coming") for h in coming}
                                             | {(f"{h}.Past", f"retract_{k}", f"{h}.Past") for h in holds}), k
    sweep = a["SWEEP_1"]
    assert (sweep.num_states, sweep.num_transitions) == (8, 33)
    assert {x for x in _named(sweep) if x[1] == "sweep_1"} == {("Misoriented.E", "sweep_1", "Misoriented.E")}
    assert ("Touch.R", "extend_2", "Touch.E") in _named(sweep) and ("Free.E", "sweep_2", "Free.R") in _named(sweep)
    assert _named(a["SWEEP_2"]) == set() and "sweep_2" in a["SWEEP_2"].event_names


def test_controllability_as_the_docstring_says():
    p = part_feeder_problem(3)
    flags = {e.name: e.controllable for e in p.events}
    ids = (1, 2, 3)
    assert {n for n, c in flags.items() if c} == {f"{k}_{i}" for k in ("extend", "retract", "sweep") for i in ids}
    assert {n for n, c in flags.items() if not c} == ({"arrive"} | {
        f"{k}_{i}" for k in ("contact", "lost", "oriented", "misoriented", "reach", "passed") for i in ids})
    for a in p.components:
        for e in a.events:
            assert e.controllable == flags[e.name], (a.name, e.name)


def test_plant_states_by_hand():
    """The plants share no event, so every combination is reachable: 2^N (fences) · 4^N (holds) · (2N + 2)."""
    for n in (1, 2, 3):
        for method in METHODS:
            assert plant_states(part_feeder_problem(n), method=method) == 2 ** n * 4 ** n * (2 * n + 2), (n, method)


def test_bad_size_is_refused():
    for n in (0, -1):
        with pytest.raises(ValueError):
            part_feeder_problem(n)


def _product(problem: Problem) -> tuple[int, int]:
    """supC by hand, explicitly: the reachable part of G ‖ E, bad states (a specification forbidding an
    uncontrollable event the plant allows) and blocking ones removed to a fixed point; its states and
    transitions."""
    comps = list(problem.plants) + list(problem.specs)
    plants = len(problem.plants)
    flags = {e.name: e.controllable for a in comps for e in a.events}
    users = {e: [k for k, a in enumerate(comps) if e in a.event_names] for e in flags}
    x0 = tuple(a.states[a.initial] for a in comps)
    index, order, edges, bad = {x0: 0}, [x0], [], set()
    for x in order:
        for e, controllable in flags.items():
            y, plant_ok, spec_ok = list(x), True, True
            for k in users[e]:
                d = comps[k].delta(e, x[k])
                if d is None:
                    plant_ok = plant_ok and k >= plants
                    spec_ok = False
                else:
                    y[k] = d
            if not plant_ok:
                continue
            if not spec_ok:
                if not controllable:
                    bad.add(index[x])
                continue
            y = tuple(y)
            if y not in index:
                index[y] = len(order)
                order.append(y)
            edges.append((index[x], e, index[y]))
    n = len(order)
    marked = [set(a.states[m] for m in a.marked) for a in comps]
    is_marked = [all(x[k] in marked[k] for k in range(len(comps))) for x in order]
    into = [[] for _ in range(n)]
    for s, e, d in edges:
        into[d].append((e, s))
    alive = [k not in bad for k in range(n)]
    while True:
        before = sum(alive)
        co = [alive[k] and is_marked[k] for k in range(n)]
        stack = [k for k in range(n) if co[k]]
        while stack:
            d = stack.pop()
            for _, s in into[d]:
                if alive[s] and not co[s]:
                    co[s] = True
                    stack.append(s)
        alive = co
        stack = [k for k in range(n) if not alive[k]]
        while stack:
            d = stack.pop()
            for e, s in into[d]:
                if alive[s] and not flags[e]:
                    alive[s] = False
                    stack.append(s)
        if sum(alive) == before:
            break
    if not alive[0]:
        return 0, 0
    seen, stack, transitions = {0}, [0], 0
    out = [[] for _ in range(n)]
    for s, _, d in edges:
        out[s].append(d)
    while stack:
        s = stack.pop()
        for d in out[s]:
            if alive[d]:
                transitions += 1
                if d not in seen:
                    seen.add(d)
                    stack.append(d)
    return len(seen), transitions


def test_one_fence_supervisor_counted_by_hand():
    """N = 1: the plant's 32 states all stay (the specifications only hold commands back); of its 152 transitions
    ((1 + 2) · 16 of the fence, 10 · 8 of the hold, 3 · 8 of the part) Ψ removes extend_1 once the part has
    reached the fence (At_1 and Gone: 2 · 4 states), retract_1 before passed_1 (Waiting, Up_1, At_1) while the
    hold is Free or Touch (3 · 2) and sweep_1 wherever the fence is extended (16): 122."""
    for method in METHODS:
        sup = symsup.synthesize(part_feeder_problem(1), method=method)
        assert (sup.controlled_states, sup.controlled_transitions) == (32, 122), method


@pytest.mark.parametrize("fences", [1, 2])
def test_supervisor_is_the_product_built_by_hand(fences):
    p = part_feeder_problem(fences)
    expect = _product(p)
    for method in METHODS:
        sup = symsup.synthesize(p, method=method)
        assert (sup.controlled_states, sup.controlled_transitions) == expect, method


@pytest.mark.parametrize("fences", [1, 2, 3, 4])
def test_both_engines_agree(fences):
    p = part_feeder_problem(fences)
    explicit, symbolic = (symsup.synthesize(p, method=m) for m in METHODS)
    assert not explicit.empty and not symbolic.empty
    assert (explicit.controlled_states, explicit.controlled_transitions) == (symbolic.controlled_states,
                                                                            symbolic.controlled_transitions)


def test_cif_text_has_the_same_supervisor(tmp_path):
    from symsup.cif import load
    from symsup.cif.problem import problem_cif

    p = part_feeder_problem(2)
    path = tmp_path / "part_feeder.cif"
    path.write_text(problem_cif(p, "the part feeder, two fences"), encoding="ascii")
    want = symsup.synthesize(p, method="symbolic")
    for method in METHODS:
        sup = symsup.synthesize(load(path), method=method)
        assert (sup.controlled_states, sup.controlled_transitions) == (want.controlled_states,
                                                                      want.controlled_transitions), method


# behaviours, state by state --------------------------------------------------------------------------------------

class Walk:
    """The model's state after a legal sequence of events (the plant and Ψ allow each one)."""

    def __init__(self, problem: Problem, sup):
        self.problem, self.sup = problem, sup
        self.state = [a.states[a.initial] for a in problem.components]

    def row(self) -> list[int]:
        return [a.states.index(s) for a, s in zip(self.problem.components, self.state)]

    def fire(self, *events: str) -> Walk:
        for e in events:
            assert self.sup.enabled(e, self.row()), f"{e} is not allowed at {self.state}"
            for k, a in enumerate(self.problem.components):
                if e in a.event_names:
                    self.state[k] = a.delta(e, self.state[k])
        return self

    def held_back(self, event: str) -> bool:
        """The plant enables ``event`` here and the supervisor disables it."""
        row = self.row()
        return self.sup.plant_enables(event, row) and not self.sup.enabled(event, row)

    def allowed(self, event: str) -> bool:
        return self.sup.enabled(event, self.row())


@pytest.fixture(scope="module", params=METHODS)
def two_fences(request):
    p = part_feeder_problem(2)
    return p, symsup.synthesize(p, method=request.param)


def test_a_fence_never_extends_onto_a_part_that_reached_it(two_fences):
    w = Walk(*two_fences).fire("arrive")
    assert w.allowed("extend_1") and w.allowed("extend_2")
    w.fire("reach_1")
    assert w.held_back("extend_1") and w.allowed("extend_2")
    w.fire("passed_1", "reach_2")
    assert w.held_back("extend_1") and w.held_back("extend_2")
    w.fire("passed_2")                                          # not even once it has gone
    assert w.held_back("extend_1") and w.held_back("extend_2")


def test_a_part_leaves_a_fence_only_oriented(two_fences):
    w = Walk(*two_fences).fire("extend_1", "extend_2")
    assert w.held_back("retract_1") and w.held_back("retract_2")        # the part is still to come
    w.fire("arrive", "reach_1")
    assert w.held_back("retract_1")                                      # it is about to touch
    w.fire("contact_1")
    assert w.held_back("retract_1")                             # still turning against it
    w.fire("misoriented_1")
    assert w.held_back("retract_1")
    w.fire("oriented_1")
    assert w.allowed("retract_1")
    w.fire("retract_1", "lost_1", "passed_1", "reach_2", "contact_2")
    assert w.held_back("retract_2")
    w.fire("misoriented_2")                                               # the last fence lets it go
    assert w.allowed("retract_2")


def test_a_part_held_by_two_fences_in_turn_ends_marked(two_fences):
    w = Walk(*two_fences).fire("extend_1", "extend_2", "arrive", "reach_1", "contact_1", "oriented_1",
                               "retract_1", "lost_1")
    assert w.held_back("retract_2")
    w.fire("passed_1", "reach_2", "contact_2", "oriented_2", "retract_2", "lost_2", "passed_2")
    assert w.sup.marked_rows()[w.sup.state_tuples().tolist().index(w.row())]


def test_a_sweep_needs_a_misoriented_part_and_the_next_fence_out(two_fences):
    w = Walk(*two_fences).fire("extend_1", "arrive", "reach_1", "contact_1")
    assert w.held_back("sweep_1")
    w.fire("oriented_1")
    assert w.held_back("sweep_1")                               # it would turn an oriented part away
    w.fire("misoriented_1")
    assert w.held_back("sweep_1")                               # nothing downstream to catch it
    w.fire("extend_2")
    assert w.allowed("sweep_1")
    w.fire("sweep_1", "lost_1", "passed_1", "reach_2", "contact_2", "misoriented_2")
    assert w.held_back("sweep_2")                               # the last fence never sweeps ...
    assert w.allowed("retract_2")                               # ... and lets a misoriented part go


def test_uncontrollable_events_are_never_disabled(two_fences):
    w = Walk(*two_fences).fire("extend_1", "arrive", "reach_1", "contact_1")
    for e in ("oriented_1", "misoriented_1", "lost_1", "passed_1"):
        assert w.allowed(e), e
