"""The oracle of the written supervisor's guards (used by test_writer.py and the fuzz tests).

Re-synthesizing the written file would not test the guards (its requirements alone give the same result), so
the oracle takes the requirements' power away: each requirement automaton becomes an *observer* (a plant that
tracks the run — for every location and event of its alphabet a self-loop guarded by "no edge of mine is
enabled" — so it never blocks), requirement invariants and event conditions are dropped, and the reachable
states of plants ‖ observers ‖ written supervisor are explored without any synthesis. They must be exactly the
controlled states of the original synthesis, none bad, every one nonblocking, and, where small, the closed
loop must have the language of S/G.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from symsup.cif import load, write_controlled
from symsup.cif.model import CifModel
from symsup.explicit.fixpoint import reach
from symsup.explicit.language import distinguishing_string
from symsup.explicit.statespace import StateSpace
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import BOOL, TRUE, Efa, EfaEdge, Op, any_of
from symsup.supervisor import Supervisor

LANGUAGE_LIMIT = 3_000  # closed loops up to this many states are compared as languages too


def observers(efa: Efa) -> Efa:
    """The model with every requirement automaton made a non-blocking observer and the requirement
    invariants and event conditions dropped (plants and supervisors unchanged)."""
    automata = []
    for a in efa.automata:
        if a.kind != "requirement":
            automata.append(a)
            continue
        stay = []
        for e in sorted(a.alphabet - a.monitors):
            for loc in range(max(1, len(a.locations))):
                guards = [x.guard for x in a.edges if x.event == e and x.source == loc]
                blocked = Op("not", (any_of(guards),), BOOL) if guards else TRUE
                stay.append(EfaEdge(e, loc, loc, blocked, ()))
        automata.append(dataclasses.replace(a, kind="plant", edges=list(a.edges) + stay))
    return Efa(efa.variables, efa.events, automata, efa.initial, efa.marked, efa.plant_invariants, [],
               efa.plant_needs, {})


def rows_by_name(variables, rows: np.ndarray, names: list[str]) -> set[tuple[int, ...]]:
    col = {v.name: i for i, v in enumerate(variables)}
    return {tuple(r) for r in rows[:, [col[n] for n in names]].tolist()}


def closed_loop_automaton(space: StateSpace) -> Automaton:
    """The explored closed loop as an automaton over the model's events (one initial state)."""
    return Automaton("closed loop", tuple(Event(n, c) for n, c in space.efa.events),
                     tuple(str(i) for i in range(space.num_states)), int(space.initial_index[0]),
                     frozenset(np.flatnonzero(space.marked).tolist()),
                     tuple(zip(space.src.tolist(), space.event.tolist(), space.dst.tolist())))


def deterministic(space: StateSpace) -> bool:
    pairs = space.src.astype(np.int64) * (len(space.efa.events) + 1) + space.event
    return len(space.initial_index) == 1 and len(np.unique(pairs)) == len(pairs)


def check_written_guards(model: CifModel, sup: Supervisor, out: Path) -> str | None:
    """None if ``sup`` (synthesized for ``model``), written to ``out``, produces its controlled system, else
    what differs."""
    write_controlled(model, sup, out)
    written = load(out)
    space = StateSpace(observers(written.efa))
    names = [v.name for v in model.efa.variables]
    reached = rows_by_name(written.efa.variables, space.states, names)
    controlled = rows_by_name(model.efa.variables, np.asarray(sup.state_tuples()), names)
    if reached != controlled:
        return f"{len(reached)} states reached under the written guards, {len(controlled)} controlled"
    if space.bad.any():
        return f"{int(space.bad.sum())} reached states violate the requirements"
    if not reach(space.num_states, space.dst, space.src, space.marked).all():
        return "a reached state cannot reach a marked state"
    if deterministic(space) and space.num_states <= LANGUAGE_LIMIT:
        witness = distinguishing_string(closed_loop_automaton(space), sup.closed_loop())
        if witness is not None:
            return f"the closed loop's language differs from L(S/G) on {witness}"
    return None
