"""Known answers on a hand-made problem (see conftest.handmade), for both engines."""
from __future__ import annotations

import pytest
from explain_helpers import CTRL, handmade, sequence, synthesize

from symsup.errors import InputError
from symsup.explain import Explainer, check_minimal, why_blocking, why_disabled
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


@pytest.fixture(scope="module")
def case(engine):
    p = handmade()
    return p, Explainer(p, synthesize(p, engine))


def test_violation_right_after_the_event(case):
    _, ex = case
    a = ex.why_disabled("0.x", "a")
    assert a.kind == "violation"
    assert a.trace.events == ("a",) and a.uncontrollable_from == 1
    assert a.violation == {"event": "u", "specifications": ["E"]}
    assert [dict(s)["G"] for s in a.trace.states] == ["0", "1"]


def test_violation_after_an_uncontrollable_continuation(case):
    _, ex = case
    d = ex.why_disabled("G=0,E=x", "d")
    assert d.kind == "violation" and d.trace.events == ("d", "v", "w")
    assert [dict(s)["G"] for s in d.trace.states] == ["0", "4", "5", "6"]
    assert d.violation["event"] == "u"


def test_dead_end_and_blocking_through_removed_states(case):
    _, ex = case
    c = ex.why_disabled((0, 0), "c")
    assert c.kind == "blocking" and c.trace.events == ("c",) and c.unreachable_marking is True
    e = ex.why_disabled((0, 0), "e")
    assert e.kind == "blocking" and e.trace.events == ("e",) and e.unreachable_marking is False


def test_answers_that_need_no_path(case):
    _, ex = case
    assert ex.why_disabled("0.x", "h").kind == "enabled"
    assert ex.why_disabled("0.x", "g").kind == "specification"
    assert ex.why_disabled("0.x", "b").kind == "plant"
    assert ex.why_disabled("0.x", "u").kind == "uncontrollable"
    assert ex.why_disabled("1.x", "b").kind == "unreachable"
    with pytest.raises(InputError):
        ex.why_disabled("0.x", "nope")
    with pytest.raises(InputError):
        ex.why_disabled("9.x", "a")


def test_minimal_behaviour(case):
    p, ex = case
    ok = ex.check_minimal([sequence("A", ["h", "h"], CTRL)])
    assert ok.admitted and ok.counterexample is None
    r = ex.check_minimal([sequence("A", ["h", "d", "v"], CTRL)])
    assert not r.admitted and r.counterexample == ("h", "d") and r.reason_kind == "disabled"
    assert r.explanation.trace.events == ("v", "w") and r.explanation.violation["event"] == "u"
    assert ex.check_minimal([sequence("A", ["b"], CTRL)]).reason_kind == "plant"
    assert ex.check_minimal([sequence("A", ["g"], CTRL)]).reason_kind == "specification"
    both = ex.check_minimal([sequence("A1", ["h", "a"], CTRL), sequence("A2", ["h"], CTRL)])
    assert both.counterexample == ("h", "a")  # A1 ‖ A2: a is outside A2's alphabet
    with pytest.raises(InputError):
        ex.check_minimal([Automaton.build("A", {"zz": True}, [("0", "zz", "1")], "0")])


def test_empty_supervisor(engine):
    g = Automaton.build("G", {"u": False, "a": True}, [("0", "a", "1"), ("1", "u", "2")], "0", ["0", "2"])
    spec = Automaton.build("E", {"u": False}, [], "x", ["x"])
    g2 = Automaton.build("G2", {"v": False}, [("0", "v", "1")], "0", ["0"])
    p = Problem([g, g2], [spec, Automaton.build("F", {"v": False, "a": True}, [("0", "v", "1")], "0", ["0"])])
    sup = synthesize(p, engine)
    assert sup.empty
    why = why_disabled(p, sup, None, None)
    assert why.kind == "blocking" and why.trace.events == ("v",) and why.summary.startswith("supC is empty")
    res = check_minimal(p, sup, [sequence("A", ["a"], {"a": True})])
    assert not res.admitted and res.counterexample == () and res.reason_kind == "empty"


def test_why_blocking_deadlock_and_livelock():
    dead = why_blocking(handmade())
    assert dead.kind == "deadlock" and dead.trace.events == ("c",)
    g = Automaton.build("G", {"a": True, "b": True, "c": True, "d": True},
                        [("0", "a", "1"), ("1", "b", "2"), ("2", "c", "1"), ("0", "d", "0")], "0", ["0"])
    live = why_blocking(Problem([g]))
    assert live.kind == "livelock" and live.trace.events == ("a", "b", "c")
    assert live.trace.states[live.loop_from] == live.trace.states[-1]
    assert why_blocking(Problem([Automaton.build("G", {"a": True}, [("0", "a", "0")], "0", ["0"])])).kind \
        == "nonblocking"
