"""Successors of EFA states under ESCET data-based synthesis semantics (:mod:`symsup.model.semantics`),
vectorised over a block of states.

For event σ at state x, every automaton with σ in its alphabet picks one of its options (an enabled σ-edge, or
staying); a joint choice *exists* when the plant's state/event exclusions for σ hold at x and the target y
satisfies the plant invariants (or leaves a variable's range: a runtime error); it is *allowed* when it also
has no runtime error, no requirement blocks σ, and the requirement exclusions for σ hold at x. Allowed choices
are the transitions x → y; for σ ∈ Σu, a state with an existing choice that is not allowed is *bad*.

Fast path: an automaton whose σ-edges are unguarded, update nothing and are deterministic per location is a
*table* ``next[l]`` (target location, l itself for a monitored stay, −1 for no edge). An event whose
participants are all tables, without state/event exclusions and without a participant whose location a plant
invariant reads, is a *table event*: all of them are stepped at once on mixed-radix codes, as in a plain
synchronous product (y's code is x's code plus Σ_c (next_c − l_c)·w_c over the participants c), without
evaluating any expression; a plain-automata problem has only table events. The other events take the general
path: options from :func:`symsup.model.semantics.options` (tables among them still looked up), joint
choices enumerated, guards, updates, havoc of input variables and invariants evaluated per block.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from collections.abc import Callable, Iterator

import numpy as np

from symsup.explicit.evaluate import Evaluator, move
from symsup.explicit.index import StateCoder
from symsup.model.efa import Const, Efa, EfaAutomaton, support
from symsup.model.semantics import Option, options


@dataclass(frozen=True)
class Table:
    """Automaton ``automaton``'s edges for some events: ``next[j, l]`` is the location after the ``j``-th of
    them from location l (see the module docstring); ``columns[j]`` places that event in the caller's list.
    Precomputed per entry: ``enabled = next ≥ 0`` and ``shift``, the change (next − l)·w of the code word
    holding the location (weight w). Event-major, so that a block's columns are contiguous rows."""

    automaton: int
    loc_var: int | None
    requirement: bool
    columns: np.ndarray
    next: np.ndarray
    enabled: np.ndarray
    shift: np.ndarray


@dataclass(frozen=True)
class GeneralEvent:
    """An event on the general path: its table participants and the options of the others."""

    event: int
    tables: list[Table]
    options: list[list[Option]]


def edge_table(aut: EfaAutomaton, event: int) -> np.ndarray | None:
    """``int32[|locations|]``: ``aut``'s σ-edges as a function of its location (σ = ``event``), or ``None``
    when they are not one (a guard, an update, havoc, or two targets from one location)."""
    if aut.kind == "input":
        return None
    nxt = np.full(len(aut.locations) if aut.loc_var is not None else 1, -1, dtype=np.int32)
    for e in aut.edges:
        if e.event != event or (isinstance(e.guard, Const) and not e.guard.value):
            continue
        if e.updates or e.havoc is not None or not isinstance(e.guard, Const):
            return None
        if nxt[e.source] >= 0 and nxt[e.source] != e.target:
            return None
        nxt[e.source] = e.target
    if event in aut.monitors:
        stay = np.flatnonzero(nxt < 0)
        nxt[stay] = stay
    return nxt


class Stepper:
    """The transitions of ``efa`` (see the module docstring), on state rows and their ``coder`` codes."""

    def __init__(self, efa: Efa, evaluator: Evaluator, coder: StateCoder) -> None:
        self.efa, self.evaluator, self.coder = efa, evaluator, coder
        num_events = len(efa.events)
        self.uncontrollable = np.array([not c for _, c in efa.events], dtype=bool)
        self.event_options = [[options(i, efa.automata[i], e) for i in efa.participants(e)]
                              for e in range(num_events)]
        invariant_reads = set().union(*(support(x) for x in efa.plant_invariants))
        table_events: list[int] = []
        columns: dict[int, list[tuple[int, np.ndarray]]] = {}  # automaton -> [(column, next)]
        self.general: list[GeneralEvent] = []
        for e in range(num_events):
            parts = efa.participants(e)
            if not parts:
                continue  # in no alphabet: never occurs
            tabs = {i: edge_table(efa.automata[i], e) for i in parts}
            if (all(t is not None for t in tabs.values()) and not efa.plant_needs.get(e)
                    and not efa.requirement_needs.get(e)
                    and all(efa.automata[i].loc_var not in invariant_reads for i in parts)):
                for i, t in tabs.items():
                    assert t is not None  # all tabulated (checked above)
                    columns.setdefault(i, []).append((len(table_events), t))
                table_events.append(e)
                continue
            self.general.append(GeneralEvent(
                e, [self._table(i, [(0, t)]) for i, t in tabs.items() if t is not None],
                [o for i, o in zip(parts, self.event_options[e]) if tabs[i] is None]))
        self.table_events = np.array(table_events, dtype=np.int64)
        self.tables = [self._table(i, cols) for i, cols in columns.items()]
        # distinct joint choices of one event may reach the same target
        self.may_repeat = any(np.prod([len(o) for o in g.options]) > 1 for g in self.general)

    def _table(self, i: int, cols: list[tuple[int, np.ndarray]]) -> Table:
        aut = self.efa.automata[i]
        nxt = np.stack([t for _, t in cols])
        weight = 0 if aut.loc_var is None else int(self.coder.weight[aut.loc_var])
        shift = (nxt.astype(np.int64) - np.arange(nxt.shape[1])) * weight
        return Table(i, aut.loc_var, aut.kind == "requirement", np.array([c for c, _ in cols], dtype=np.int64),
                     nxt, nxt >= 0, shift)

    # -- the two paths ---------------------------------------------------------------------------------------
    def _location(self, table: Table, rows: np.ndarray) -> np.ndarray:
        return rows[:, table.loc_var] if table.loc_var is not None else np.zeros(len(rows), dtype=np.int64)

    def _table_step(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the plant enables, the requirements allow): ``bool[table events, len(rows)]``."""
        shape = (len(self.table_events), len(rows))
        plant_ok, spec_ok = np.ones(shape, dtype=bool), np.ones(shape, dtype=bool)
        for t in self.tables:
            (spec_ok if t.requirement else plant_ok)[t.columns] &= t.enabled[:, self._location(t, rows)]
        return plant_ok, spec_ok

    def _table_targets(self, ok: np.ndarray, rows: np.ndarray, codes: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The transitions ``ok[j, s]`` (table event j at row s) as (s, j, target code), event-major: each
        table adds its shifts to the slices of its events only."""
        j, s = np.nonzero(ok)
        tgt = codes[s]
        counts = ok.sum(axis=1)
        starts = np.cumsum(counts) - counts
        for t in self.tables:
            lens = counts[t.columns]
            total = int(lens.sum())
            if t.loc_var is None or not total:
                continue
            local = np.repeat(np.arange(len(t.columns)), lens)
            at = np.arange(total) + np.repeat(starts[t.columns] - (np.cumsum(lens) - lens), lens)
            tgt[at, self.coder.word[t.loc_var]] += t.shift[local, rows[s[at], t.loc_var]]
        return s, j, tgt

    def _choices(self, g: GeneralEvent, rows: np.ndarray, plant_only: bool
                 ) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Per joint choice of event ``g`` (requirements left out when ``plant_only``): (row positions, their
        targets, exists, allowed) with one entry per target."""
        efa, ev, n = self.efa, self.evaluator, len(rows)
        base = ev.holds_all(efa.plant_needs.get(g.event, []), rows)
        blocked = np.zeros(n, dtype=bool)  # a requirement table without the edge
        table_targets = []
        for t in g.tables:
            if plant_only and t.requirement:
                continue
            loc = self._location(t, rows)
            nxt = t.next[0, loc]
            if t.requirement:
                blocked |= nxt < 0
                nxt = np.where(nxt >= 0, nxt, loc)
            else:
                base &= nxt >= 0
            if t.loc_var is not None:
                table_targets.append((t.loc_var, nxt))
        per_automaton = []
        for opts in g.options:
            aut = efa.automata[opts[0].automaton]
            if plant_only and not aut.restricting:
                continue
            masks: list[np.ndarray | None] = []
            any_edge = np.zeros(n, dtype=bool)
            for o in opts:
                if o.edge is None:
                    masks.append(None)
                    continue
                m = ev.holds(o.edge.guard, rows)
                if aut.loc_var is not None:
                    m &= rows[:, aut.loc_var] == o.edge.source
                masks.append(m)
                any_edge |= m
            per_automaton.append([(o, ~any_edge if m is None else m) for o, m in zip(opts, masks)])
        allow = ~blocked & ev.holds_all(efa.requirement_needs.get(g.event, []), rows)
        low, high = self.coder.low, self.coder.low + self.coder.size - 1
        for combo in itertools.product(*per_automaton):
            m = base.copy()
            for _, mask in combo:
                m &= mask
            pos = np.flatnonzero(m)
            if not len(pos):
                continue
            chosen = [o for o, _ in combo]
            tgt, havoc = move(efa, chosen, rows[pos], ev.value)
            for v, nxt in table_targets:
                tgt[:, v] = nxt[pos]
            if havoc is not None:  # the input variable takes any other value of its domain
                var = efa.variables[havoc]
                tgt = np.repeat(tgt, var.size, axis=0)
                tgt[:, havoc] = np.tile(np.arange(var.low, var.high + 1), len(pos))
                pos = np.repeat(pos, var.size)
                other = tgt[:, havoc] != rows[pos, havoc]
                tgt, pos = tgt[other], pos[other]
            error = ((tgt < low) | (tgt > high)).any(axis=1)
            exists = error | ev.holds_all(efa.plant_invariants, tgt)
            allowed = exists & ~error & allow[pos] & (not any(o.violates for o in chosen))
            yield pos, tgt, exists, allowed

    # -- what the enumeration and the supervisor ask -----------------------------------------------------------
    def expand(self, rows: np.ndarray, codes: np.ndarray, check: Callable[[], None] = lambda: None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The allowed transitions from ``rows`` (codes ``codes``) as (source position, event, target code), and
        ``bad``: ``bool[len(rows)]``; ``check`` (the time limit) is called before each event of the general path."""
        srcs, evs, tgts = [], [], []
        bad = np.zeros(len(rows), dtype=bool)
        if len(self.table_events):
            plant_ok, spec_ok = self._table_step(rows)
            bad |= (plant_ok & ~spec_ok & self.uncontrollable[self.table_events, None]).any(axis=0)
            s, j, tgt = self._table_targets(plant_ok & spec_ok, rows, codes)
            srcs.append(s)
            evs.append(self.table_events[j])
            tgts.append(tgt)
        for g in self.general:
            check()
            uncontrollable = self.uncontrollable[g.event]
            for pos, tgt, exists, allowed in self._choices(g, rows, plant_only=False):
                if uncontrollable:
                    bad[pos[exists & ~allowed]] = True
                srcs.append(pos[allowed])
                evs.append(np.full(int(allowed.sum()), g.event, dtype=np.int64))
                tgts.append(self.coder.encode(tgt[allowed]))
        if not srcs:
            return (np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64),
                    np.empty((0, self.coder.words), dtype=np.int64), bad)
        return np.concatenate(srcs), np.concatenate(evs), np.concatenate(tgts), bad

    def plant_enabled(self, rows: np.ndarray) -> np.ndarray:
        """``bool[len(rows), |Σ|]``: the plant enables σ at the row (some joint choice of the plant automata
        exists; requirements ignored)."""
        out = np.zeros((len(rows), len(self.efa.events)), dtype=bool)
        if len(self.table_events):
            plant_ok, _ = self._table_step(rows)
            # a table event leaves every variable a plant invariant reads unchanged: y satisfies them iff x does
            out[:, self.table_events] = (plant_ok & self.evaluator.holds_all(self.efa.plant_invariants, rows)).T
        for g in self.general:
            for pos, _, exists, _ in self._choices(g, rows, plant_only=True):
                out[pos[exists], g.event] = True
        return out
