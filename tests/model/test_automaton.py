import pytest

from symsup import Automaton, Event, InputError, Problem


def test_build_names_and_table():
    a = Automaton.build("M", {"a": True, "b": False}, [("I", "a", "W"), ("W", "b", "I")], "I", ["I"])
    assert a.states == ("I", "W") and a.initial == 0 and a.marked == {0}
    assert a.table().tolist() == [[1, -1], [-1, 0]]
    assert a.controllable == {"a"} and a.uncontrollable == {"b"}
    assert a.delta("a", "I") == "W" and a.delta("b", "I") is None


@pytest.mark.parametrize("kwargs, message", [
    (dict(transitions=[("I", "a", "W"), ("I", "a", "I")]), "nondeterministic"),
    (dict(transitions=[("I", "z", "W")]), "undeclared event 'z'"),
    (dict(transitions=[("I", "a", "X")], states=["I", "W"]), "undeclared state 'X'"),
    (dict(transitions=[], initial="Q", states=["I"]), "initial state 'Q'"),
])
def test_build_rejects_bad_automata(kwargs, message):
    args = dict(name="M", events={"a": True}, transitions=[], initial="I", marked=[])
    args.update(kwargs)
    with pytest.raises(InputError, match=message):
        Automaton.build(**args)


def test_no_states_means_no_initial_state():
    with pytest.raises(InputError, match="no initial state"):
        Automaton("E", (Event("a", True),), (), 0, frozenset(), ())


def test_problem_checks_controllability_agreement_and_spec_alphabet():
    p = Automaton.build("P", {"a": True}, [("0", "a", "0")], "0", ["0"])
    q = Automaton.build("Q", {"a": False}, [("0", "a", "0")], "0", ["0"])
    with pytest.raises(InputError, match="controllable in 'P' but uncontrollable in 'Q'"):
        Problem([p, q])
    e = Automaton.build("E", {"b": True}, [("0", "b", "0")], "0", ["0"])
    with pytest.raises(InputError, match="uses events that no plant has: b"):
        Problem([p], [e])
    with pytest.raises(InputError, match="no plant"):
        Problem([], [p])


def test_repeated_transition_counts_once():
    a = Automaton.build("M", {"a": True}, [("I", "a", "W"), ("I", "a", "W")], "I")
    assert a.num_transitions == 1
