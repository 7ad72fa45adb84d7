"""The language-equality oracle itself: ``distinguishing_string`` finds a shortest string on which L or Lm differ,
and none for equal languages (every "same language" assertion in the suite rests on it)."""
from __future__ import annotations

import numpy as np
import pytest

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


def accepts(a: Automaton, word: list[str]) -> tuple[bool, bool]:
    """(word ∈ L(a), word ∈ Lm(a)) by running ``a`` (independent of the pair search)."""
    delta = {(s, a.events[e].name): d for s, e, d in a.transitions}
    q = a.initial
    for ev in word:
        if (q, ev) not in delta:
            return False, False
        q = delta[q, ev]
    return True, q in a.marked


def random_automaton(rng, n: int) -> Automaton:
    trans = [(str(q), e, str(int(rng.integers(n)))) for q in range(n) for e in EVENTS if rng.random() < 0.6]
    marked = [str(q) for q in range(n) if rng.random() < 0.5]
    return chain(trans, marked, [str(q) for q in range(n)])


def reachable(a: Automaton) -> set[int]:
    seen, todo = {a.initial}, [a.initial]
    while todo:
        s = todo.pop()
        for x, _, d in a.transitions:
            if x == s and d not in seen:
                seen.add(d)
                todo.append(d)
    return seen


@pytest.mark.parametrize("seed", range(200))
def test_a_random_edit_is_found_and_the_witness_is_real(seed):
    """Edit a reachable state of a random automaton (flip its marking, or add / remove / redirect to a fresh
    state one transition); the edited copy differs in L or Lm exactly when the witness says so, and a witness
    is a string on which the two automata really disagree (checked by running both)."""
    rng = np.random.default_rng(seed)
    a = random_automaton(rng, int(rng.integers(1, 7)))
    states = [str(q) for q in range(len(a.states))]
    trans = [(a.states[s], a.events[e].name, a.states[d]) for s, e, d in a.transitions]
    marked = [a.states[q] for q in a.marked]
    q = a.states[int(rng.choice(sorted(reachable(a))))]
    free = [e for e in EVENTS if not any(s == q and x == e for s, x, _ in trans)]
    edit = int(rng.integers(3)) if free else int(rng.integers(2))
    if edit == 0:  # flip the marking of a reachable state: Lm changes
        marked = [m for m in marked if m != q] if q in marked else marked + [q]
    elif edit == 1 and any(s == q for s, _, _ in trans):  # remove a transition of a reachable state: L changes
        trans.remove(next(t for t in trans if t[0] == q))
    else:  # a new transition from a reachable state to a fresh state: L changes
        ev = free[int(rng.integers(len(free)))] if free else "a"
        trans = [t for t in trans if not (t[0] == q and t[1] == ev)] + [(q, ev, "fresh")]
        states = states + ["fresh"]
    b = chain(trans, marked, states)
    witness = distinguishing_string(a, b)
    assert witness is not None, (seed, edit)
    assert accepts(a, witness) != accepts(b, witness)
    assert not equivalent(a, b) and not equivalent(b, a)
    prefixes = [witness[:k] for k in range(len(witness))]
    assert all(accepts(a, p) == accepts(b, p) for p in prefixes)  # shortest: every proper prefix agrees


@pytest.mark.parametrize("seed", range(100))
def test_unrolled_copies_are_equivalent(seed):
    """A ⊗ (a two-state counter on every event) accepts the same language as A, with more states."""
    rng = np.random.default_rng(1000 + seed)
    a = random_automaton(rng, int(rng.integers(1, 6)))
    trans = [(f"{a.states[s]}.{k}", a.events[e].name, f"{a.states[d]}.{1 - k}") for s, e, d in a.transitions
             for k in (0, 1)]
    marked = [f"{a.states[q]}.{k}" for q in a.marked for k in (0, 1)]
    doubled = Automaton.build("D", EVENTS, trans, f"{a.states[a.initial]}.0", marked,
                              [f"{s}.{k}" for s in a.states for k in (0, 1)])
    assert distinguishing_string(a, doubled) is None and equivalent(doubled, a)
