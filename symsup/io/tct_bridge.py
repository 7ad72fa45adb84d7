"""A :class:`~symsup.model.problem.Problem` through TCT (PyPI ``pitct``, a C port of Wonham's TCT).

TCT works on ``.DES`` files in a working directory (``pitct.init``); a DES's initial state is state 0, its
alphabet is the set of events on its transitions, and event codes are integers, odd = controllable, even =
uncontrollable.  So: events get codes in order of ``problem.events`` (controllable 1, 3, 5, ..., uncontrollable
0, 2, 4, ...), states are renumbered so the initial one is 0, and an automaton with an event in its alphabet but
on no transition (which it blocks in a synchronous product) gets one extra, unreachable state carrying a
self-loop of every event of its alphabet, so the event is in TCT's alphabet of it and is still never enabled.

``supcon(problem, workdir)``: PLANT = sync(plants), SPEC = sync(specs) with a self-loop of every plant event
that no specification has (the lift to the plant alphabet), SUP = supcon(PLANT, SPEC); returns the state counts.
"""
from __future__ import annotations

import time
from typing import Any

from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def event_codes(problem: Problem) -> dict[str, int]:
    """TCT codes of the events: odd for controllable, even for uncontrollable."""
    codes: dict[str, int] = {}
    nc = nu = 0
    for e in problem.events:
        if e.controllable:
            codes[e.name], nc = 2 * nc + 1, nc + 1
        else:
            codes[e.name], nu = 2 * nu, nu + 1
    return codes


def _create(pitct, name: str, a: Automaton, codes: dict[str, int]) -> None:
    n = len(a.states)
    perm = list(range(n))
    perm[0], perm[a.initial] = a.initial, 0  # swap the initial state to index 0
    trans = [(perm[s], codes[a.events[e].name], perm[d]) for s, e, d in a.transitions]
    if {e for _, e, _ in a.transitions} != set(range(len(a.events))):
        trans += [(n, codes[e.name], n) for e in a.events]  # unreachable: keeps the alphabet, enables nothing
        n += 1
    pitct.create(name, n, trans, sorted(perm[q] for q in a.marked))


def _sync(pitct, name: str, parts: list[str]) -> None:
    pitct.sync(name, *parts) if len(parts) > 1 else pitct.sync(name, parts[0], parts[0])


def supcon(problem: Problem, workdir: str) -> dict[str, Any]:
    """supC through TCT in ``workdir`` (created; must not be shared with another run)."""
    import pitct
    pitct.init(workdir, overwrite=True)
    t0 = time.perf_counter()
    codes = event_codes(problem)
    plants = []
    for i, a in enumerate(problem.plants):
        _create(pitct, f"G{i}", a, codes)
        plants.append(f"G{i}")
    specs = []
    for i, a in enumerate(problem.specs):
        _create(pitct, f"E{i}", a, codes)
        specs.append(f"E{i}")
    t1 = time.perf_counter()
    _sync(pitct, "PLANT", plants)
    if specs:
        _sync(pitct, "SPEC0", specs)
        spec_events = {codes[e.name] for s in problem.specs for e in s.events}
    else:
        pitct.create("SPEC0", 1, [], [0])
        spec_events = set()
    missing = sorted(c for c in codes.values() if c not in spec_events)
    if missing:
        pitct.selfloop("SPEC", "SPEC0", missing)
    else:
        _sync(pitct, "SPEC", ["SPEC0"])
    pitct.supcon("SUP", "PLANT", "SPEC")
    t2 = time.perf_counter()
    return {"plant_states": pitct.statenum("PLANT"), "controlled_states": pitct.statenum("SUP"),
            "controlled_transitions": pitct.transnum("SUP"), "convert_seconds": t1 - t0, "core_seconds": t2 - t1}
