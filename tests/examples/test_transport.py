"""The transport's DES model (symsup.examples.transport) against hand-counted small instances: each automaton of
the two-robot model as its docstring describes it, the plant's reachable states, the supervisor against a
by-hand product construction, both engines agreeing for one to four robots, and the behaviours the
specifications forbid (and allow) checked state by state through the supervisor's interface."""
from __future__ import annotations

import pytest

import symsup
from symsup.examples.transport import default_quorum, quorum_spec, transport_problem
from symsup.model.problem import Problem
from symsup.synthesis import plant_states

METHODS = ("explicit", "symbolic")


def _automata(problem: Problem) -> dict:
    return {a.name: a for a in problem.components}


def _named(a) -> set[tuple[str, str, str]]:
    return {(a.states[s], a.events[e].name, a.states[d]) for s, e, d in a.transitions}


def _robot_by_hand(i: int) -> set[tuple[str, str, str]]:
    d, u, c, lo, h = (f"{k}_{i}" for k in ("dock", "undock", "contact", "lost", "home"))
    return {("Idle", d, "Docking"), ("Idle", "stop", "Idle"),
            ("Docking", c, "Docked"), ("Docking", u, "Returning"), ("Docking", "stop", "Halted"),
            ("Docked", lo, "Docking"), ("Docked", u, "Leaving"), ("Docked", "stop", "Docked"),
            ("Leaving", lo, "Returning"), ("Leaving", "stop", "Leaving"),
            ("Returning", h, "Idle"), ("Returning", d, "Docking"), ("Returning", "stop", "Halted"),
            ("Halted", d, "Docking"), ("Halted", u, "Returning"), ("Halted", c, "Docked"), ("Halted", "stop", "Halted")}


# name: (states, transitions, initial, marked) of the two-robot model (k = 2), counted by hand:
# ROBOT_i: the 17 edges above; TEAM: push twice, stop three times, halted; GOAL, PROXIMITY, HEADING: up and down;
# QUORUM: the 4 subsets of {1, 2}; contact_i, lost_i, undock_i from each (3 · 2 · 4 = 24), push in {1, 2} = 25;
# STILL: push twice, halted, undock_1, undock_2 in Still = 5;
# NEAR_STOP: the 6 commands (push, stop, dock_1, dock_2, undock_1, undock_2) in Clear, near, stop and clear from
# Alarm, clear and stop in Halted, the 2 undocks in Halted = 13;
# SLIP_STOP: the 6 commands in Ok, slip, aligned in Ok, stop and aligned from Alarm = 10.
TWO_ROBOTS = {
    **{f"ROBOT_{i}": (6, 17, "Idle", {"Idle"}) for i in (1, 2)},
    "TEAM": (3, 6, "Still", {"Still"}),
    "GOAL": (2, 2, "Away", {"AtGoal"}),
    "PROXIMITY": (2, 2, "Clear", {"Clear", "Near"}),
    "HEADING": (2, 2, "Aligned", {"Aligned", "Slipping"}),
    "QUORUM": (4, 25, "none", {"none", "1", "2", "1.2"}),
    "STILL": (2, 5, "Still", {"Still", "Moving"}),
    "NEAR_STOP": (3, 13, "Clear", {"Clear", "Alarm", "Halted"}),
    "SLIP_STOP": (2, 10, "Ok", {"Ok", "Alarm"}),
}


def test_two_robot_automata_counted_by_hand():
    p = transport_problem(2)
    assert [a.name for a in p.plants] == ["ROBOT_1", "ROBOT_2", "TEAM", "GOAL", "PROXIMITY", "HEADING"]
    assert [a.name for a in p.specs] == ["QUORUM", "STILL", "NEAR_STOP", "SLIP_STOP"]
    for name, a in _automata(p).items():
        states, transitions, initial, marked = TWO_ROBOTS[name]
        assert (a.num_states, a.num_transitions) == (states, transitions), name
        assert a.states[a.initial] == initial, name
        assert {a.states[m] for m in a.marked} == marked, name


def test_plants_and_specs_are_the_docstring_s():
    a = _automata(transport_problem(2))
    for i in (1, 2):
        assert _named(a[f"ROBOT_{i}"]) == _robot_by_hand(i)
    assert _named(a["TEAM"]) == {("Still", "push", "Pushing"), ("Pushing", "stop", "Braking"),
                                 ("Braking", "halted", "Still"), ("Braking", "push", "Pushing"),
                                 ("Still", "stop", "Still"), ("Braking", "stop", "Braking")}
    assert _named(a["GOAL"]) == {("Away", "at_goal", "AtGoal"), ("AtGoal", "left_goal", "Away")}
    q = _named(a["QUORUM"])
    assert ("none", "contact_2", "2") in q and ("2", "contact_1", "1.2") in q and ("1.2", "lost_1", "2") in q
    assert ("1.2", "undock_2", "1") in q and ("none", "lost_1", "none") in q
    assert {x for x in q if x[1] == "push"} == {("1.2", "push", "1.2")}
    assert _named(a["STILL"]) == {("Still", "push", "Moving"), ("Moving", "push", "Moving"),
                                  ("Moving", "halted", "Still"), ("Still", "undock_1", "Still"),
                                  ("Still", "undock_2", "Still")}
    near = _named(a["NEAR_STOP"])
    assert {x for x in near if x[0] == "Alarm"} == {("Alarm", "stop", "Halted"), ("Alarm", "clear", "Clear")}
    assert {x[1] for x in near if x[0] == "Halted"} == {"stop", "clear", "undock_1", "undock_2"}
    slip = _named(a["SLIP_STOP"])
    assert {x for x in slip if x[0] == "Alarm"} == {("Alarm", "stop", "Ok"), ("Alarm", "aligned", "Ok")}


def test_quorum_sizes_and_default():
    assert [default_quorum(n) for n in (1, 2, 3, 4, 5, 6)] == [1, 2, 3, 4, 5, 6]
    q = quorum_spec(4, 3)
    # 16 subsets; 3 · 4 · 16 contact/lost/undock edges; push in the 4 + 1 subsets of 3 or 4 robots
    assert (q.num_states, q.num_transitions) == (16, 3 * 4 * 16 + 5)


def test_controllability_as_the_docstring_says():
    p = transport_problem(3)
    flags = {e.name: e.controllable for e in p.events}
    ids = (1, 2, 3)
    assert {n for n, c in flags.items() if c} == ({"push", "stop"} | {f"dock_{i}" for i in ids}
                                                   | {f"undock_{i}" for i in ids})
    assert {n for n, c in flags.items() if not c} == ({f"{k}_{i}" for k in ("contact", "lost", "home") for i in ids}
                                                       | {"halted", "at_goal", "left_goal", "near", "clear", "slip",
                                                          "aligned"})
    for a in p.components:
        for e in a.events:
            assert e.controllable == flags[e.name], (a.name, e.name)


def test_plant_states_by_hand():
    """The robots share only stop, which every state of every robot and of TEAM has; after it dock_i, undock_i
    and the detections reach every combination: 6^N robots · 3 (team) · 2 (goal) · 2 (proximity) · 2 (heading)."""
    for n in (1, 2, 3):
        for method in METHODS:
            assert plant_states(transport_problem(n), method=method) == 6 ** n * 24, (n, method)


@pytest.mark.parametrize("robots, quorum", [(0, None), (-1, None), (2, 0), (2, 3), (3, -1)])
def test_bad_parameters_are_refused(robots, quorum):
    with pytest.raises(ValueError):
        transport_problem(robots, quorum)


# 2. the supervisor ---------------------------------------------------------------------------------------------

def _product(problem: Problem) -> tuple[int, int]:
    """supC by hand, explicitly: the reachable part of G ‖ E (an event occurs where every plant having it allows
    it; a specification that has it and forbids it makes a controllable event not occur, an uncontrollable one a
    bad state), then the bad, blocking and uncontrollably-bad states removed until nothing changes; the states
    and transitions reachable in what is left."""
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
    into, out = [[] for _ in range(n)], [[] for _ in range(n)]
    for s, e, d in edges:
        into[d].append((e, s))
        out[s].append(d)
    alive = [k not in bad for k in range(n)]
    while True:
        before = sum(alive)
        coreach = [alive[k] and is_marked[k] for k in range(n)]
        stack = [k for k in range(n) if coreach[k]]
        while stack:
            d = stack.pop()
            for _, s in into[d]:
                if alive[s] and not coreach[s]:
                    coreach[s] = True
                    stack.append(s)
        alive = coreach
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
    while stack:
        s = stack.pop()
        for d in out[s]:
            if alive[d]:
                transitions += 1
                if d not in seen:
                    seen.add(d)
                    stack.append(d)
    return len(seen), transitions


@pytest.mark.parametrize("robots, quorum", [(1, 1), (2, 1), (2, 2)])
def test_supervisor_is_the_product_built_by_hand(robots, quorum):
    p = transport_problem(robots, quorum)
    expect = _product(p)
    assert expect[0] > 0
    for method in METHODS:
        sup = symsup.synthesize(p, method=method)
        assert (sup.controlled_states, sup.controlled_transitions) == expect, method


def test_one_robot_supervisor_counted_by_hand():
    """N = k = 1, over (ROBOT_1, TEAM, NEAR_STOP, HEADING with SLIP_STOP) × GOAL (2). QUORUM's set is ROBOT_1 =
    Docked and STILL is TEAM ≠ Still: they add no state. HEADING/SLIP_STOP take 3 values (Aligned/Ok,
    Slipping/Ok, Slipping/Alarm). Pushing is entered by push from Docked; no undock until halted and no dock from
    Docking, so the robot is Docked or Docking (lost_1) while pushing, and Docked, Docking or Halted (stop from
    Docking) while braking: 6 + 2 + 3 = 11 (robot, team) pairs. NEAR_STOP Clear: 11 · 3 = 33; Alarm (near from
    any Clear state, left by stop or clear): 33; Halted (entered by stop, no push: Still with every robot state,
    Braking with its 3): 9 · 3 = 27. (33 + 33 + 27) · 2 = 186."""
    for method in METHODS:
        assert symsup.synthesize(transport_problem(1), method=method).controlled_states == 186


@pytest.mark.parametrize("robots", [1, 2, 3, 4])
def test_both_engines_agree(robots):
    p = transport_problem(robots)
    explicit = symsup.synthesize(p, method="explicit")
    symbolic = symsup.synthesize(p, method="symbolic")
    assert not explicit.empty and not symbolic.empty
    assert (explicit.controlled_states, explicit.controlled_transitions) == (symbolic.controlled_states,
                                                                            symbolic.controlled_transitions)


def test_supervisor_grows_with_the_robots():
    counts = [symsup.synthesize(transport_problem(n), method="symbolic").controlled_states for n in (1, 2, 3, 4)]
    assert counts == sorted(counts) and len(set(counts)) == 4


# 3. behaviours, state by state ---------------------------------------------------------------------------------

class Walk:
    """The model's state (one name per component) after a legal sequence of events."""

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
            assert self.sup.contains(self.row())
        return self

    def held_back(self, event: str) -> bool:
        row = self.row()
        return self.sup.plant_enables(event, row) and not self.sup.psi(event, row) and not self.sup.enabled(
            event, row)

    def allowed(self, event: str) -> bool:
        return self.sup.enabled(event, self.row())


@pytest.fixture(scope="module", params=METHODS)
def three(request):
    p = transport_problem(3, 2)         # k = 2
    return p, symsup.synthesize(p, method=request.param)


def test_push_waits_for_the_quorum(three):
    w = Walk(*three).fire("dock_1", "dock_2", "dock_3")
    assert w.held_back("push")
    w.fire("contact_1")
    assert w.held_back("push")
    w.fire("contact_3")
    assert w.allowed("push")
    w.fire("lost_3")                          # a docked robot that loses its contact no longer counts
    assert w.held_back("push")
    w.fire("contact_3", "undock_1")
    assert w.held_back("push")


def test_no_undock_while_pushing(three):
    w = Walk(*three).fire("dock_1", "dock_2", "contact_1", "contact_2", "push")
    assert w.held_back("undock_1")
    assert w.allowed("dock_3")                # a third robot may still dock, and not turn back
    w.fire("dock_3")
    assert w.held_back("undock_3")
    w.fire("stop")
    assert w.held_back("undock_1")            # braking
    w.fire("halted")
    assert w.allowed("undock_1")


def test_near_collision_stops_then_only_backs_off(three):
    w = Walk(*three).fire("dock_1", "dock_2", "near")
    for e in ("dock_3", "undock_1", "push"):
        assert w.held_back(e), e
    assert w.allowed("stop")
    w.fire("stop")
    assert w.state[0] == "Halted" and w.state[1] == "Halted"      # the robots halted
    assert w.held_back("dock_1") and w.held_back("push")
    w.fire("undock_1", "undock_2")
    assert w.held_back("dock_3")
    w.fire("clear")
    assert w.allowed("dock_3") and w.allowed("dock_1")


def test_slip_stops_the_push(three):
    w = Walk(*three).fire("dock_1", "dock_2", "contact_1", "contact_2", "push", "slip")
    assert w.held_back("dock_3") and w.allowed("stop")
    w.fire("stop")
    assert w.allowed("push")


def test_the_task_is_marked_with_every_robot_back(three):
    p, sup = three
    w = Walk(p, sup).fire("dock_1", "dock_2", "contact_1", "contact_2", "push", "at_goal", "stop", "halted")
    rows = sup.state_tuples().tolist()
    assert not sup.marked_rows()[rows.index(w.row())]
    w.fire("undock_1", "undock_2", "lost_1", "lost_2", "home_1", "home_2")
    assert sup.marked_rows()[rows.index(w.row())]


def test_uncontrollable_events_are_never_disabled(three):
    w = Walk(*three).fire("dock_1", "near")
    for e in ("contact_1", "clear", "slip", "at_goal", "home_2"):
        assert w.allowed(e) or not w.sup.plant_enables(e, w.row()), e
