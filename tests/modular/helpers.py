"""Shared checks of the modular tests: language equality with the monolithic supervisor, witness replay, and
seeded random problems whose plant is a product of asynchronous subsystems."""
from __future__ import annotations

from collections import deque

import numpy as np

import symsup
from symsup.examples.random_models import random_automaton
from symsup.explicit.language import distinguishing_string
from symsup.model.automaton import Event
from symsup.model.problem import Problem


def psr_problem(seed: int) -> Problem:
    """2–4 subsystems of 1–2 plant automata (automata of one subsystem share events, subsystems none), 2–3
    specifications each over events of one or two subsystems."""
    rng = np.random.default_rng(seed)
    plants, sub_events = [], []
    for s in range(2 + seed % 3):
        sigma = [Event(f"s{s}e{k}", bool(rng.random() < 0.6)) for k in range(2 + int(rng.integers(3)))]
        sub_events.append(sigma)
        members = 1 + int(rng.random() < 0.4)
        for m in range(members):
            alphabet = sigma if members == 1 else [e for k, e in enumerate(sigma) if k % 2 == m or k == 0]
            plants.append(random_automaton(rng, f"G{s}_{m}", alphabet, int(rng.integers(1, 4)), 0.6, 0.7,
                                           cyclic=True))
    specs = []
    for k in range(2 + seed % 2):
        chosen = rng.choice(len(sub_events), size=min(len(sub_events), 1 + int(rng.random() < 0.6)),
                            replace=False)
        pool = [e for c in sorted(chosen) for e in sub_events[c]]
        alphabet = [pool[i] for i in sorted(rng.choice(len(pool), size=max(1, len(pool) // 2), replace=False))]
        specs.append(random_automaton(rng, f"E{k}", alphabet, int(rng.integers(1, 4)), 0.8, 0.9, 0.8, cyclic=True))
    return Problem(plants, specs)


def assert_matches_monolithic(problem: Problem, result: symsup.Supervisor, method: str = "symbolic") -> None:
    """The modular result equals supC(E, G): the same counts and closed and marked languages."""
    mono = symsup.synthesize(problem, method=method)
    assert (result.controlled_states, result.controlled_transitions) == \
        (mono.controlled_states, mono.controlled_transitions)
    if not mono.empty:
        witness = distinguishing_string(result.to_automaton(), mono.to_automaton())
        assert witness is None, f"closed loops differ on {witness}"


def assert_witness_replays(result) -> None:
    """The witness is a string of the closed loop that ends in a state from which no marked state is
    reachable, and no shorter string reaches such a state."""
    loop = result.to_automaton()
    succ: dict[int, dict[str, int]] = {}
    for s, e, d in loop.transitions:
        succ.setdefault(s, {})[loop.events[e].name] = d
    q = loop.initial
    for ev in result.witness:
        assert ev in succ.get(q, {}), f"{ev} is not possible after the witness's prefix"
        q = succ[q][ev]
    pred: dict[int, set[int]] = {}
    for s, _, d in loop.transitions:
        pred.setdefault(d, set()).add(s)
    coreach, todo = set(loop.marked), list(loop.marked)
    while todo:
        for p in pred.get(todo.pop(), ()):
            if p not in coreach:
                coreach.add(p)
                todo.append(p)
    assert q not in coreach, "the witness ends in a coreachable state"
    assert tuple(result.state_tuples()[q].tolist()) == result.blocking_state
    dist, queue = {loop.initial: 0}, deque([loop.initial])
    while queue:
        x = queue.popleft()
        for d in succ.get(x, {}).values():
            if d not in dist:
                dist[d] = dist[x] + 1
                queue.append(d)
    assert min(dist[x] for x in dist if x not in coreach) == len(result.witness)
