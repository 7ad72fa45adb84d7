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
