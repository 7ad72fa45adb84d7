"""The language-equality oracle itself: ``distinguishing_string`` finds a shortest string on which L or Lm differ,
and none for equal languages (every "same language" assertion in the suite rests on it)."""
from __future__ import annotations

from symsup.explicit.language import distinguishing_string, equivalent
from symsup.model.automaton import Automaton

EVENTS = {"a": True, "b": False, "c": True}


def chain(transitions, marked, states=None) -> Automaton:
    return Automaton.build("A", EVENTS, transitions, "0", marked, states)


def test_equal_languages_of_different_automata():
    small = chain([("0", "a", "1"), ("1", "b", "0")], ["0"])
    unrolled = chain([("0", "a", "1"), ("1", "b", "2"), ("2", "a", "3"), ("3", "b", "0")], ["0", "2"])
    assert distinguishing_string(small, unrolled) is None
    assert equivalent(unrolled, small)


def test_closed_languages_differ_at_the_shortest_string():
    a = chain([("0", "a", "1"), ("1", "b", "2"), ("2", "c", "3")], ["0"])
    b = chain([("0", "a", "1"), ("1", "b", "2")], ["0"])
    assert distinguishing_string(a, b) == ["a", "b", "c"]
    assert distinguishing_string(b, a) == ["a", "b", "c"]
    assert not equivalent(a, b)


def test_marked_languages_differ_with_equal_closed_languages():
    a = chain([("0", "a", "1"), ("1", "b", "0")], ["0"])
    b = chain([("0", "a", "1"), ("1", "b", "0")], ["0", "1"])
    assert distinguishing_string(a, b) == ["a"]


def test_the_first_difference_wins_over_a_later_one():
    a = chain([("0", "a", "1"), ("1", "b", "2"), ("2", "c", "3"), ("0", "c", "4")], ["0"])
    b = chain([("0", "a", "1"), ("1", "b", "2")], ["0"])  # differs after "c" (depth 1) and after "abc"
    assert distinguishing_string(a, b) == ["c"]


def test_initial_marking_differs_on_the_empty_string():
    a = chain([("0", "a", "1")], ["0"])
    b = chain([("0", "a", "1")], [])
    assert distinguishing_string(a, b) == []
