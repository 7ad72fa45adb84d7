"""The seed's four-agent example: bundled data, structure of the supervisor."""
from __future__ import annotations

from symsup.examples.bundled import load_manipulation4
from symsup.examples.manipulation import manipulation_problem, relocation_spec
from symsup.explicit import equivalent, synthesize
from symsup.model.problem import Problem


def test_bundled_files_match_the_python_model():
    bundled, built = load_manipulation4(), manipulation_problem(4)
    for a, b in zip(bundled.components, built.components, strict=True):
        assert a.name == b.name and a.events == b.events and equivalent(a, b)


def test_seed_event_set_and_controllability():
    p = manipulation_problem(4)
    names = {e.name: e.controllable for e in p.events}
    for i in range(1, 5):
        assert names[f"approach_{i}"] and names[f"retract_{i}"] and names[f"relocate_{i}"]
        assert not names[f"contact_made_{i}"] and not names[f"contact_break_{i}"]
    assert not names["no_force_closure"] and not names["unstable_contact"]  # the seed's Σu


def test_supervisor_enforces_the_legal_behaviours():
    p = manipulation_problem(3)
    sup = synthesize(p)
    assert not sup.empty
    ev = {e.name: k for k, e in enumerate(p.events)}
    comp = {a.name: c for c, a in enumerate(p.components)}
    agent3 = p.components[comp["AGENT_3"]]
    src, event, _ = sup.transitions()
    has_edge = {(int(x), int(e)) for x, e in zip(src, event)}
    for x, row in enumerate(sup.state_tuples()):
        # (i): agent 3 approaches only after agents 1 and 2 have
        if (x, ev["approach_3"]) in has_edge:
            assert all(p.components[comp[f"ORDER_{j}"]].states[row[comp[f"ORDER_{j}"]]] == "ok" for j in (1, 2))
        # (iv): rotate only while the grasp is held
        if (x, ev["rotate"]) in has_edge:
            assert p.components[comp["GRASP"]].states[row[comp["GRASP"]]] == "Held"
        # (ii) is enforced by synthesis: after two failures, agent 3 may not start a third relocation
        reloc = p.components[comp["RELOC_3"]]
        if reloc.states[row[comp["RELOC_3"]]] == "2" and agent3.states[row[comp["AGENT_3"]]] == "Contact":
            assert sup.disabled[x, ev["relocate_3"]]


def test_relocation_limit_needs_synthesis_not_just_the_spec():
    """The specification only forbids the uncontrollable third failure; supC must disable relocate."""
    p = manipulation_problem(3)
    spec = relocation_spec(3)
    assert all(spec.delta("relocate_3", s) is not None for s in ("0", "1", "2"))  # the spec never disables it
    sup = synthesize(p)
    assert "relocate_3" in {e for row in sup.state_tuples() for e in sup.disabled_events(row)}


def test_n_agent_family_nonempty_and_counts_grow():
    counts = []
    for n in (3, 4):
        p = manipulation_problem(n)
        assert isinstance(p, Problem) and len(p.events) == 9 * n + 6
        sup = synthesize(p)
        assert not sup.empty
        counts.append((sup.controlled_states, sup.controlled_transitions))
    assert counts[0][0] < counts[1][0] and counts[0][1] < counts[1][1]


def test_contact_lost_at_the_workspace_limit():
    """The object can turn away from a finger its limit holds back: Limit -contact_break-> Approaching."""
    from symsup.examples.manipulation import agent
    a = agent(2)
    assert a.delta("contact_break_2", "Limit") == "Approaching"
    assert a.delta("contact_break_2", "Contact") == "Approaching"


# (v) LIFT_HOLD: the simulated scenario's specification ---------------------------------------------------------

def test_lift_hold_automaton():
    """Down (initial) lets every finger retract or relocate and goes Up at the first rotate; Up (the object
    lifted) has no retract or relocate, only rotate and reoriented, which puts it back Down. Both marked: the
    specification only restricts, it asks for nothing."""
    from symsup.examples.manipulation import lift_hold_spec

    for n in (3, 4, 8):
        spec = lift_hold_spec(n)
        leave = [f"{k}_{i}" for i in range(1, n + 1) for k in ("retract", "relocate")]
        assert spec.name == "LIFT_HOLD" and set(spec.states) == {"Down", "Up"}
        assert spec.states[spec.initial] == "Down" and {spec.states[m] for m in spec.marked} == {"Down", "Up"}
        assert set(spec.event_names) == set(leave) | {"rotate", "reoriented"}
        assert spec.controllable == frozenset(leave) | {"rotate"} and spec.uncontrollable == {"reoriented"}
        for e in leave:
            assert spec.delta(e, "Down") == "Down" and spec.delta(e, "Up") is None, e
        assert spec.delta("rotate", "Down") == "Up" and spec.delta("rotate", "Up") == "Up"
        assert spec.delta("reoriented", "Up") == "Down" and spec.delta("reoriented", "Down") == "Down"
        # approaches, detections and adjustments are not its events: the product does not constrain them
        assert not {f"approach_{i}" for i in range(1, n + 1)} & set(spec.event_names)


def test_scenario_problem_has_lift_hold_the_seed_does_not():
    from jaxsim.manipulation.scenario import fingers_problem
    from symsup.examples.bundled import load_manipulation

    seed, scenario = load_manipulation(4), fingers_problem(4)
    assert "LIFT_HOLD" not in {s.name for s in seed.specs}
    assert [s.name for s in scenario.specs] == [s.name for s in seed.specs] + ["LIFT_HOLD"]
    assert [a.name for a in scenario.plants] == [a.name for a in seed.plants]
    for a, b in zip(load_manipulation(4).components, load_manipulation4().components, strict=True):
        assert a.name == b.name and equivalent(a, b)              # four agents: the bundled files
    for n in (3, 5, 8):
        built = manipulation_problem(n)
        assert [a.name for a in load_manipulation(n).components] == [a.name for a in built.components]
        with_spec = fingers_problem(n)
        assert with_spec.specs[-1].name == "LIFT_HOLD" and len(with_spec.specs) == len(built.specs) + 1
        assert {e.name for e in with_spec.events} == {e.name for e in built.events}   # no new event


def test_supervisor_with_lift_hold_keeps_the_fingers_on_the_lifted_object():
    """Synthesized with LIFT_HOLD (three agents): no retract or relocate is enabled in a state where the object
    is up, and the supervisor still reaches the goal (nonblocking, and some controlled state has TASK Done)."""
    p = manipulation_problem(3, lift_hold=True)
    sup = synthesize(p)
    assert not sup.empty
    ev = {e.name: k for k, e in enumerate(p.events)}
    comp = {a.name: c for c, a in enumerate(p.components)}
    lift, task = p.components[comp["LIFT_HOLD"]], p.components[comp["TASK"]]
    leave = {ev[f"{k}_{i}"] for i in range(1, 4) for k in ("retract", "relocate")}
    src, event, _ = sup.transitions()
    rows = sup.state_tuples()
    up = {x for x, row in enumerate(rows) if lift.states[row[comp["LIFT_HOLD"]]] == "Up"}
    assert up
    assert not any(int(x) in up and int(e) in leave for x, e in zip(src, event))
    assert any(task.states[row[comp["TASK"]]] == "Done" for row in rows)
    # the seed's supervisor (no LIFT_HOLD) does let a finger leave while turning
    seed = synthesize(manipulation_problem(3))
    tcomp = {a.name: c for c, a in enumerate(manipulation_problem(3).components)}
    s2, e2, _ = seed.transitions()
    rows2 = seed.state_tuples()
    turning = {x for x, row in enumerate(rows2) if task.states[row[tcomp["TASK"]]] == "Turning"}
    assert any(int(x) in turning and int(e) in leave for x, e in zip(s2, e2))
    assert sup.controlled_transitions < seed.controlled_transitions     # (the same states: Up is TASK Turning)
