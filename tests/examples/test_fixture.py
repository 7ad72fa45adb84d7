"""The fixture's DES model (symsup.examples.fixture) against hand-counted small instances: each automaton of the
one-clamp model as its docstring describes it, the plant's reachable states, the supervisor against a by-hand
product construction, both engines agreeing for one to three clamps, and the behaviours the specifications
forbid (and allow) checked state by state through the supervisor's interface."""
from __future__ import annotations

import pytest

import symsup
from symsup.examples.fixture import LOCATORS, clamp_ids, fixture_problem, reclamp_spec
from symsup.model.problem import Problem
from symsup.synthesis import plant_states

METHODS = ("explicit", "symbolic")


def _automata(problem: Problem) -> dict:
    return {a.name: a for a in problem.components}


def _named(a) -> set[tuple[str, str, str]]:
    """An automaton's transitions by name."""
    return {(a.states[s], a.events[e].name, a.states[d]) for s, e, d in a.transitions}


# 1. the automata of the one-clamp model, by hand from the module docstring -------------------------------------

def _locator_by_hand(i: int) -> set[tuple[str, str, str]]:
    return {("Retracted", f"advance_{i}", "Moving"), ("Moving", f"located_{i}", "AtStop"),
            ("Moving", f"contact_{i}", "Pressing"), ("Pressing", f"lost_{i}", "Moving"),
            ("Pressing", f"located_{i}", "Touching"), ("AtStop", f"contact_{i}", "Touching"),
            ("Touching", f"lost_{i}", "AtStop"), ("Moving", f"retract_{i}", "Retracted"),
            ("AtStop", f"retract_{i}", "Retracted"), ("Pressing", f"retract_{i}", "Leaving"),
            ("Touching", f"retract_{i}", "Leaving"), ("Leaving", f"lost_{i}", "Retracted")}


CLAMP_4 = {("Retracted", "advance_4", "Approaching"), ("Approaching", "contact_4", "Touching"),
           ("Touching", "clamp_4", "Clamped"), ("Clamped", "release_4", "Touching"),
           ("Touching", "lost_4", "Approaching"), ("Approaching", "retract_4", "Retracted"),
           ("Touching", "retract_4", "Leaving"), ("Leaving", "lost_4", "Retracted")}

# name: (states, transitions, initial, marked) of the one-clamp model, counted by hand:
# LOCATOR_i: the 12 edges above (6 states); CLAMP_4: 8; CLOSURE: closure, no_closure; JOB: start, load_on,
# load_off, job_done;
# LOCATE_i: located_i twice (Away, Set → Set), retract_i twice (→ Away), clamp_4 in Set = 5;
# CLAMPED: clamp_4 (0 → 1), release_4 (1 → 0), retract_1..3 at 0, start at 1 = 6;
# START_FC: closure, no_closure, start in Closed = 3;
# HOLD_JOB: 5 leave events (release_4, retract_1..4) looping in Setup and in Done, start, job_done = 12;
# RECLAMP (2 re-clamps): release_4 0 → 1 → 2, start from 0, 1, 2, release_4 in Job = 6;
# SEATED: the 2³ = 8 sets of touching locators; contact_i from the 4 sets without i, lost_i from the 4 with it
# (3 · 4 + 3 · 4 = 24) and start in {1, 2, 3} = 25, every set marked.
SEATED_SETS = {"none", "1", "2", "3", "12", "13", "23", "123"}
ONE_CLAMP = {
    **{f"LOCATOR_{i}": (6, 12, "Retracted", {"Retracted"}) for i in (1, 2, 3)},
    "CLAMP_4": (5, 8, "Retracted", {"Retracted"}),
    "CLOSURE": (2, 2, "Open", {"Open", "Closed"}),
    "JOB": (4, 4, "Idle", {"Done"}),
    **{f"LOCATE_{i}": (2, 5, "Away", {"Away", "Set"}) for i in (1, 2, 3)},
    "CLAMPED": (2, 6, "0", {"0", "1"}),
    "START_FC": (2, 3, "Open", {"Open", "Closed"}),
    "SEATED": (8, 25, "none", SEATED_SETS),
    "HOLD_JOB": (3, 12, "Setup", {"Setup", "Job", "Done"}),
    "RECLAMP": (4, 6, "0", {"0", "1", "2", "Job"}),
}


def test_one_clamp_automata_counted_by_hand():
    p = fixture_problem(1)
    assert [a.name for a in p.plants] == ["LOCATOR_1", "LOCATOR_2", "LOCATOR_3", "CLAMP_4", "CLOSURE", "JOB"]
    assert [a.name for a in p.specs] == ["LOCATE_1", "LOCATE_2", "LOCATE_3", "CLAMPED", "START_FC", "SEATED",
                                         "HOLD_JOB", "RECLAMP"]
    for name, a in _automata(p).items():
        states, transitions, initial, marked = ONE_CLAMP[name]
        assert (a.num_states, a.num_transitions) == (states, transitions), name
        assert a.states[a.initial] == initial, name
        assert {a.states[m] for m in a.marked} == marked, name


def test_one_clamp_plants_are_the_docstring_s():
    a = _automata(fixture_problem(1))
    for i in (1, 2, 3):
        assert _named(a[f"LOCATOR_{i}"]) == _locator_by_hand(i)
    assert _named(a["CLAMP_4"]) == CLAMP_4
    assert _named(a["CLOSURE"]) == {("Open", "closure", "Closed"), ("Closed", "no_closure", "Open")}
    assert _named(a["JOB"]) == {("Idle", "start", "Running"), ("Running", "load_on", "Loaded"),
                                ("Loaded", "load_off", "Running"), ("Running", "job_done", "Done")}


def test_one_clamp_specifications_by_hand():
    a = _automata(fixture_problem(1))
    for i in (1, 2, 3):
        assert _named(a[f"LOCATE_{i}"]) == {("Away", f"located_{i}", "Set"), ("Set", f"located_{i}", "Set"),
                                            ("Set", f"retract_{i}", "Away"), ("Away", f"retract_{i}", "Away"),
                                            ("Set", "clamp_4", "Set")}
    assert _named(a["CLAMPED"]) == {("0", "clamp_4", "1"), ("1", "release_4", "0"), ("1", "start", "1"),
                                    *{("0", f"retract_{i}", "0") for i in (1, 2, 3)}}
    assert _named(a["START_FC"]) == {("Open", "closure", "Closed"), ("Closed", "no_closure", "Open"),
                                     ("Closed", "start", "Closed")}
    leave = ["release_4"] + [f"retract_{i}" for i in (1, 2, 3, 4)]
    assert _named(a["HOLD_JOB"]) == ({(s, e, s) for s in ("Setup", "Done") for e in leave}
                                     | {("Setup", "start", "Job"), ("Job", "job_done", "Done")})
    assert set(a["HOLD_JOB"].event_names) == set(leave) | {"start", "job_done"}
    seated = _named(a["SEATED"])
    assert set(a["SEATED"].states) == SEATED_SETS
    assert ("none", "contact_2", "2") in seated and ("13", "contact_2", "123") in seated
    assert ("123", "lost_1", "23") in seated and ("2", "lost_2", "none") in seated
    assert ("123", "start", "123") in seated and {x for x in seated if x[1] == "start"} == {("123", "start", "123")}
    assert not {x for x in seated if x[1] not in {"start"} | {f"{k}_{i}" for k in ("contact", "lost")
                                                               for i in (1, 2, 3)}}
    assert _named(a["RECLAMP"]) == {("0", "release_4", "1"), ("1", "release_4", "2"), ("0", "start", "Job"),
                                    ("1", "start", "Job"), ("2", "start", "Job"), ("Job", "release_4", "Job")}


def test_controllability_as_the_docstring_says():
    p = fixture_problem(2)
    flags = {e.name: e.controllable for e in p.events}
    agents = range(1, LOCATORS + 1 + 2)
    uncontrollable = ({f"located_{i}" for i in range(1, LOCATORS + 1)} | {f"contact_{i}" for i in agents}
                      | {f"lost_{i}" for i in agents} | {"closure", "no_closure", "load_on", "load_off", "job_done"})
    controllable = ({f"{k}_{i}" for k in ("advance", "retract") for i in agents}
                    | {f"{k}_{j}" for k in ("clamp", "release") for j in (4, 5)} | {"start"})
    assert {n for n, c in flags.items() if not c} == uncontrollable
    assert {n for n, c in flags.items() if c} == controllable
    # every component agrees on each shared event's flag
    for a in p.components:
        for e in a.events:
            assert e.controllable == flags[e.name], (a.name, e.name)


def test_more_clamps_by_hand():
    """Two clamps: LOCATE_i has clamp_4, clamp_5 in Set (4 + 2 edges); CLAMPED counts 0 … 2 (2 + 4 + 2 clamp and
    release edges, 3 retracts at 0, start at 2); HOLD_JOB has 7 leave events (2 releases, 5 retracts) looping in
    Setup and Done, with start and job_done (16); RECLAMP 2 × 2 counted releases, 3 starts, 2 releases in Job."""
    p = fixture_problem(2)
    a = _automata(p)
    assert list(clamp_ids(2)) == [4, 5] and list(clamp_ids(3)) == [4, 5, 6]
    assert [x.name for x in p.plants] == ["LOCATOR_1", "LOCATOR_2", "LOCATOR_3", "CLAMP_4", "CLAMP_5", "CLOSURE",
                                          "JOB"]
    assert _named(a["CLAMP_5"]) == {(s, e.replace("_4", "_5"), d) for s, e, d in CLAMP_4}
    assert (a["LOCATE_1"].num_states, a["LOCATE_1"].num_transitions) == (2, 6)
    assert (a["CLAMPED"].num_states, a["CLAMPED"].num_transitions) == (3, 12)
    assert a["CLAMPED"].delta("start", "1") is None and a["CLAMPED"].delta("start", "2") == "2"
    assert a["CLAMPED"].delta("clamp_5", "2") is None                 # no third closed clamp
    assert (a["HOLD_JOB"].num_states, a["HOLD_JOB"].num_transitions) == (3, 16)
    assert (a["RECLAMP"].num_states, a["RECLAMP"].num_transitions) == (4, 9)
    # no re-clamp at all: 0 and Job, start from 0, a release only in Job
    r = reclamp_spec(1, 0)
    assert set(r.states) == {"0", "Job"} and _named(r) == {("0", "start", "Job"), ("Job", "release_4", "Job")}


def test_plant_states_by_hand():
    """The plants share no event (LOCATOR_i and CLAMP_j have their own indices, CLOSURE and JOB theirs), so every
    combination of their states is reachable: 6³ (locators) · 5^C (clamps) · 2 · 4."""
    for c, expect in ((1, 6 ** 3 * 5 * 2 * 4), (2, 6 ** 3 * 5 ** 2 * 2 * 4)):
        for method in METHODS:
            assert plant_states(fixture_problem(c), method=method) == expect, (c, method)


@pytest.mark.parametrize("clamps, reclamps", [(0, 2), (-1, 2), (1, -1), (2, -3)])
def test_bad_parameters_are_refused(clamps, reclamps):
    with pytest.raises(ValueError):
        fixture_problem(clamps, reclamps)


def test_zero_reclamps_is_a_model():
    assert not symsup.synthesize(fixture_problem(1, 0), method="symbolic").empty


# 2. the supervisor ---------------------------------------------------------------------------------------------

def _product(problem: Problem) -> tuple[int, int]:
    """supC by hand, explicitly: the reachable part of G ‖ E (an event occurs where every plant having it allows
    it; a specification that has it and forbids it makes a controllable event not occur, an uncontrollable one
    a bad state), then the bad, blocking and uncontrollably-bad states removed until nothing changes; the
    states and transitions reachable in what is left."""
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
    out = [[] for _ in range(n)]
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


@pytest.mark.parametrize("reclamps", [0, 2])
def test_one_clamp_supervisor_is_the_product_built_by_hand(reclamps):
    p = fixture_problem(1, reclamps)
    expect = _product(p)
    assert expect[0] > 0
    for method in METHODS:
        sup = symsup.synthesize(p, method=method)
        assert (sup.controlled_states, sup.controlled_transitions) == expect, method


@pytest.mark.parametrize("clamps", [1, 2, 3])
def test_both_engines_agree(clamps):
    p = fixture_problem(clamps)
    explicit = symsup.synthesize(p, method="explicit")
    symbolic = symsup.synthesize(p, method="symbolic")
    assert not explicit.empty and not symbolic.empty
    assert (explicit.controlled_states, explicit.controlled_transitions) == (symbolic.controlled_states,
                                                                            symbolic.controlled_transitions)


def test_supervisor_grows_with_the_clamps():
    counts = [symsup.synthesize(fixture_problem(c), method="symbolic").controlled_states for c in (1, 2, 3)]
    assert counts[0] < counts[1] < counts[2]


# 3. behaviours, state by state ---------------------------------------------------------------------------------

class Walk:
    """The model's state (one state name per component) after a sequence of events: each component with the
    event in its alphabet moves; the plant must allow the event and so must the specifications (the sequence
    is a legal behaviour)."""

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
        """The plant enables ``event`` here and the supervisor disables it."""
        row = self.row()
        return self.sup.plant_enables(event, row) and not self.sup.psi(event, row) and not self.sup.enabled(
            event, row)

    def allowed(self, event: str) -> bool:
        return self.sup.enabled(event, self.row())


@pytest.fixture(scope="module", params=METHODS)
def one_clamp(request):
    p = fixture_problem(1)
    return p, symsup.synthesize(p, method=request.param)


@pytest.fixture(scope="module", params=METHODS)
def two_clamps(request):
    p = fixture_problem(2)
    return p, symsup.synthesize(p, method=request.param)


ADVANCE_ALL = ("advance_1", "advance_2", "advance_3", "advance_4")


def test_clamp_waits_for_every_locator(one_clamp):
    w = Walk(*one_clamp).fire(*ADVANCE_ALL, "contact_4")
    assert w.held_back("clamp_4")
    for e in ("located_2", "located_3", "located_1"):
        assert w.held_back("clamp_4"), e
        w.fire(e)
    assert w.allowed("clamp_4")
    # a locator that leaves its stop takes the permission back
    w.fire("clamp_4", "release_4", "retract_2")
    assert w.held_back("clamp_4")
    w.fire("advance_2", "located_2")
    assert w.allowed("clamp_4")


def test_a_locator_pressing_the_part_counts_once_located(one_clamp):
    """Moving -contact-> Pressing (the part met before the stop) is not at the stop: the clamp waits for
    located_1 (Pressing -located-> Touching); a lost contact on the way is Moving again."""
    w = Walk(*one_clamp).fire(*ADVANCE_ALL, "contact_4", "contact_1", "located_2", "located_3")
    assert w.state[0] == "Pressing" and w.held_back("clamp_4")
    w.fire("lost_1")
    assert w.state[0] == "Moving" and w.held_back("clamp_4")
    w.fire("contact_1", "located_1")
    assert w.state[0] == "Touching" and w.allowed("clamp_4")


SEAT = ("contact_1", "contact_2", "contact_3")
"""The part on every locator (each touching at its stop)."""


def _clamped(problem_sup, clamps=(4,)) -> Walk:
    """Every agent advanced, the locators at their stops, the clamps closed one after the other."""
    w = Walk(*problem_sup).fire("advance_1", "advance_2", "advance_3", *[f"advance_{j}" for j in clamps],
                                "located_1", "located_2", "located_3")
    for j in clamps:
        w.fire(f"contact_{j}", f"clamp_{j}")
    return w


def test_start_needs_every_clamp_closed_closure_and_the_part_seated(two_clamps):
    p, sup = two_clamps
    w = Walk(p, sup).fire("advance_1", "advance_2", "advance_3", "advance_4", "advance_5", "located_1",
                          "located_2", "located_3", *SEAT, "contact_4", "contact_5", "closure")
    assert w.held_back("start")                                 # no clamp closed
    w.fire("clamp_4")
    assert w.held_back("start")                                 # one of two
    w.fire("clamp_5")
    assert w.allowed("start")
    w.fire("no_closure")
    assert w.held_back("start")                                 # every clamp closed, not in closure
    w.fire("closure")
    assert w.allowed("start")
    w.fire("lost_2")
    assert w.state[1] == "AtStop" and w.held_back("start")      # closure, but the part off locator 2
    w.fire("contact_2")
    assert w.allowed("start")


def test_start_waits_for_each_locator_s_contact(one_clamp):
    w = _clamped(one_clamp).fire("closure")
    for e in SEAT:
        assert w.held_back("start"), e
        w.fire(e)
    assert w.allowed("start")


def test_no_release_or_retract_while_the_job_runs(one_clamp):
    w = _clamped(one_clamp).fire(*SEAT, "closure")
    assert w.allowed("release_4")
    w.fire("start")
    for e in ("load_on", "load_off", "load_on", "load_off"):
        assert w.held_back("release_4") and w.held_back("retract_1"), w.state
        w.fire(e)
    assert w.held_back("release_4")
    w.fire("job_done")
    assert w.allowed("release_4")
    # the job is done: the fixture opens, the locators retract once no clamp is closed
    assert w.held_back("retract_1")
    w.fire("release_4")
    assert w.allowed("retract_1") and w.allowed("retract_4")
    assert not w.sup.marked_rows()[_row_index(w)]
    w.fire("retract_4", "lost_4", *[e for i in (1, 2, 3) for e in (f"retract_{i}", f"lost_{i}")])
    assert set(w.state[:4]) == {"Retracted"} and w.sup.marked_rows()[_row_index(w)]


def _row_index(w: Walk) -> int:
    rows = w.sup.state_tuples().tolist()
    return rows.index(w.row())


def test_locators_stay_while_a_clamp_is_closed(one_clamp):
    w = _clamped(one_clamp)
    for i in (1, 2, 3):
        assert w.held_back(f"retract_{i}"), i
    w.fire("release_4")
    for i in (1, 2, 3):
        assert w.allowed(f"retract_{i}"), i


def test_locator_retracts_while_a_clamp_is_closed_is_held_back_with_two_clamps(two_clamps):
    w = _clamped(two_clamps, clamps=(4, 5))
    w.fire("release_5")
    assert w.held_back("retract_3")                             # clamp 4 is still closed
    w.fire("release_4")
    assert w.allowed("retract_3")


def test_at_most_two_releases_before_the_job(one_clamp):
    w = _clamped(one_clamp).fire("release_4", "clamp_4", "release_4", "clamp_4")
    assert w.state[-1] == "2" and w.held_back("release_4")
    w.fire(*SEAT, "closure", "start", "job_done")
    assert w.allowed("release_4")                              # after the job releases are not counted


def test_uncontrollable_events_are_never_disabled(one_clamp):
    """Ψ = 1 for Σu: the plant's detections stay possible in every state visited."""
    w = Walk(*one_clamp).fire(*ADVANCE_ALL)
    assert w.allowed("located_1") and w.allowed("contact_1") and w.allowed("contact_4")
    assert w.allowed("closure")
    w.fire("closure")
    assert w.allowed("no_closure")
