"""A :class:`~symsup.model.problem.Problem` through TCT (PyPI ``pitct``, a C port of Wonham's TCT).

TCT works on ``.DES`` files in a working directory (``pitct.init``); a DES's initial state is state 0, its
alphabet is the set of events on its transitions, and event codes are integers, odd = controllable, even =
uncontrollable.  So: events get codes in order of ``problem.events`` (controllable 1, 3, 5, ..., uncontrollable
0, 2, 4, ...), states are renumbered so the initial one is 0, and an automaton with an event in its alphabet but
on no transition (which it blocks in a synchronous product) gets one extra, unreachable state carrying a
self-loop of every event of its alphabet, so the event is in TCT's alphabet of it and is still never enabled.

``load(problem, workdir)``: PLANT = sync(plants), SPEC = sync(specs) with a self-loop of every plant event that no
specification has (the lift to the plant alphabet). ``supcon``: SUP = supcon(PLANT, SPEC), its state counts;
``supconrobs``: SUP = supconrobs(PLANT, SPEC, Σuo) under partial observation, as an automaton.
"""
from __future__ import annotations

import contextlib
import multiprocessing
import time
from collections.abc import Sequence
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


def load(problem: Problem, workdir: str):
    """PLANT = sync(plants) and SPEC = sync(specs) lifted to the plant alphabet, in a fresh TCT ``workdir``;
    returns ``pitct`` and the event codes."""
    import pitct  # noqa: PLC0415 — optional (test/benchmark) dependency
    pitct.init(workdir, overwrite=True)
    codes = event_codes(problem)
    plants = []
    for i, a in enumerate(problem.plants):
        _create(pitct, f"G{i}", a, codes)
        plants.append(f"G{i}")
    specs = []
    for i, a in enumerate(problem.specs):
        _create(pitct, f"E{i}", a, codes)
        specs.append(f"E{i}")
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
    return pitct, codes


def supcon(problem: Problem, workdir: str) -> dict[str, Any]:
    """supC through TCT in ``workdir`` (created; must not be shared with another run)."""
    t0 = time.perf_counter()
    pitct, _ = load(problem, workdir)
    t1 = time.perf_counter()
    pitct.supcon("SUP", "PLANT", "SPEC")
    t2 = time.perf_counter()
    return {"plant_states": pitct.statenum("PLANT"), "controlled_states": pitct.statenum("SUP"),
            "controlled_transitions": pitct.transnum("SUP"), "convert_seconds": t1 - t0, "core_seconds": t2 - t1}


def supconrobs(problem: Problem, unobservable: Sequence[str], workdir: str,
               timeout: float | None = None) -> Automaton:
    """TCT's supremal controllable relatively observable sublanguage ``supconrobs(PLANT, SPEC, Σuo)``, as an
    :class:`Automaton` over ``problem.events`` (initial state 0; an empty result has one unmarked state).
    With ``timeout`` it runs in a child process that is killed after that many seconds (TCT's fixpoint can
    take very long; it cannot be interrupted otherwise): then :class:`TimeoutError`."""
    if timeout is None:
        return _supconrobs(problem, unobservable, workdir)
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_send, args=(child, problem, list(unobservable), workdir), daemon=True)
    proc.start()
    child.close()
    ready = parent.poll(timeout)
    if not ready:
        proc.kill()
        proc.join()
        raise TimeoutError(f"TCT supconrobs did not finish within {timeout:g} s")
    result = parent.recv()
    proc.join()
    return result


def _send(conn, problem: Problem, unobservable: list[str], workdir: str) -> None:
    conn.send(_supconrobs(problem, unobservable, workdir))
    conn.close()


def _supconrobs(problem: Problem, unobservable: Sequence[str], workdir: str) -> Automaton:
    pitct, codes = load(problem, workdir)
    with contextlib.chdir(workdir):  # supconrobs writes a scratch file into the working directory
        pitct.supconrobs("SUP", "PLANT", "SPEC", [codes[n] for n in unobservable])
    events = problem.events
    name_of = {codes[e.name]: i for i, e in enumerate(events)}
    n = pitct.statenum("SUP")
    if n == 0:
        return Automaton("SUP", events, ("empty",), 0, frozenset(), (), True)
    triples = tuple((int(t[0]), name_of[int(t[1])], int(t[2])) for t in pitct.trans("SUP", convert=False))
    marked = frozenset(int(q) for q in pitct.marker("SUP", convert=False))
    return Automaton("SUP", events, tuple(f"q{i}" for i in range(n)), 0, marked, triples)
