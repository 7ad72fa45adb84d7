"""Control equivalence of a reduced supervisor R with S, by language equality: L(R) ∩ L(G) = L(S/G) and
Lm(R) ∩ Lm(G) = Lm(S/G), where G = (Q, Σ, δ, q0, Qm) is the reachable plant of the supervisor's model."""
from __future__ import annotations

import numpy as np

from symsup.explicit.language import distinguishing_string as _distinguishing
from symsup.model.automaton import Automaton, Event
from symsup.model.efa import Efa
from symsup.supervisor import Supervisor


def plant_graph(model: Efa) -> tuple[np.ndarray, np.ndarray]:
    """The reachable plant G: ``next[q, σ]`` (−1 where δ(q, σ) is undefined; q itself where the plant enables
    σ without a move of its own, e.g. an event only requirements have) and ``marked[q]`` = q ∈ Qm; q0 = 0."""
    from symsup.explicit.statespace import StateSpace
    from symsup.reduction.supreduce import plant_enabled_rows, plant_marked_rows
    plant = StateSpace(model.plant_part())
    if len(plant.initial_index) != 1:
        raise ValueError(f"the plant has {len(plant.initial_index)} initial states; the closed loop needs one")
    n = plant.num_states
    nxt = np.full((n, len(model.events)), -1, dtype=np.int64)
    nxt[plant.src, plant.event] = plant.dst
    enabled = plant_enabled_rows(model, plant.states)
    nxt = np.where((nxt < 0) & enabled, np.arange(n)[:, None], nxt)
    return nxt, plant_marked_rows(model, plant.states)


def closed_loop(reduced: Automaton, model: Efa, name: str = "R/G") -> Automaton:
    """The reachable synchronous product R ‖ G over the model's Σ (R's events matched by name; an event of Σ
    outside R's alphabet is not restricted by R): (r, q) →σ (κ(r, σ), δ(q, σ)) where both are defined; marked
    where r ∈ Rm and q ∈ Qm. Its events are the model's, in order."""
    pnext, pmarked = plant_graph(model)
    own = reduced.table().astype(np.int64)
    rnext = np.repeat(np.arange(reduced.num_states, dtype=np.int64)[:, None], len(model.events), axis=1)
    for e, (n, _) in enumerate(model.events):
        if n in reduced.event_index:
            rnext[:, e] = own[:, reduced.event_index[n]]
    rmarked = reduced.marked_mask()
    np_ = pnext.shape[0]
    visited = np.array([reduced.initial * np_], dtype=np.int64)  # codes r·|Q| + q, in order of discovery
    frontier = visited
    srcs, evs, dsts = [], [], []
    while frontier.size:
        r, q = frontier // np_, frontier % np_
        found = []
        for e in range(len(model.events)):
            rt, qt = rnext[r, e], pnext[q, e]
            ok = (rt >= 0) & (qt >= 0)
            if ok.any():
                srcs.append(frontier[ok])
                evs.append(np.full(int(ok.sum()), e, dtype=np.int64))
                code = rt[ok] * np_ + qt[ok]
                dsts.append(code)
                found.append(code)
        fresh = np.unique(np.concatenate(found)) if found else np.zeros(0, dtype=np.int64)
        fresh = fresh[~np.isin(fresh, visited)]
        visited = np.concatenate([visited, fresh])
        frontier = fresh
    order = np.argsort(visited, kind="stable")
    number = lambda codes: order[np.searchsorted(visited[order], codes)]  # noqa: E731
    src = number(np.concatenate(srcs)) if srcs else np.zeros(0, dtype=np.int64)
    dst = number(np.concatenate(dsts)) if dsts else np.zeros(0, dtype=np.int64)
    ev = np.concatenate(evs) if evs else np.zeros(0, dtype=np.int64)
    marked = np.flatnonzero(rmarked[visited // np_] & pmarked[visited % np_])
    events = tuple(Event(n, c) for n, c in model.events)
    return Automaton(name, events, tuple(f"c{i}" for i in range(len(visited))), 0, frozenset(marked.tolist()),
                     tuple(zip(src.tolist(), ev.tolist(), dst.tolist())), True)


def distinguishing_string(sup: Supervisor, reduced: Automaton) -> list[str] | None:
    """A shortest string on which L(R) ∩ L(G) and L(S/G), or Lm(R) ∩ Lm(G) and Lm(S/G), differ; else None."""
    if sup.empty:
        return None if not reduced.transitions and not reduced.marked else []
    return _distinguishing(closed_loop(reduced, sup.model), sup.closed_loop())


def control_equivalent(sup: Supervisor, reduced: Automaton) -> bool:
    """L(R) ∩ L(G) = L(S/G) and Lm(R) ∩ Lm(G) = Lm(S/G)."""
    return distinguishing_string(sup, reduced) is None
