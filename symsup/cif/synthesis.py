"""``synthesize``: supC of a CIF model by either engine (ESCET data-based synthesis semantics, forward
reachability on, so ``controlled_states`` is exact)."""
from __future__ import annotations

import time
import traceback
from typing import Callable

import numpy as np

from symsup.cif.explicit import DEFAULT_MAX_STATES, explore
from symsup.cif.model import CifModel
from symsup.cif.ordering import DEFAULT_ORDER
from symsup.cif.supervisor import CifSupervisor, ExplicitCifSupervisor
from symsup.cif.symbolic import SymbolicEfa, check_determinism, synthesize_symbolic
from symsup.explicit.fixpoint import supremal

METHODS = ("symbolic", "explicit")


def synthesize(model: CifModel, *, method: str = "symbolic", max_nodes: int | None = None,
               time_limit: float | None = None, progress: Callable[[str], None] | None = None,
               backend: str = "cudd", order: str = DEFAULT_ORDER, reorder: bool = False) -> CifSupervisor:
    """The supervisor of ``model``; ``max_nodes`` bounds live BDD nodes (symbolic) or states (explicit).

    Symbolic only: ``order`` is the static BDD variable order (one of :data:`symsup.cif.ordering.ORDERS`),
    ``reorder`` enables the BDD package's dynamic reordering (sifting) during the fixpoints."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r} (choose from {', '.join(METHODS)})")
    t0 = time.perf_counter()
    try:
        if method == "symbolic":
            sup = synthesize_symbolic(model.efa, backend=backend, order=order, reorder=reorder,
                                      max_nodes=max_nodes, time_limit=time_limit, progress=progress)
        else:
            check_determinism(SymbolicEfa(model.efa, backend, "model"))
            sup = _explicit(model, max_nodes, time_limit, progress)
    except BaseException as exc:
        # The failed call's frames hold BDD nodes and their manager. Left to the cycle collector (when the caller
        # keeps the exception, as pytest.raises does), the manager may go first: dd then reports "Still N nodes
        # referenced upon shutdown" and leaks it. Dropping the frames' locals now frees them in reference order.
        traceback.clear_frames(exc.__traceback__)
        raise
    sup.stats["seconds"] = time.perf_counter() - t0
    return sup


def _explicit(model: CifModel, max_states: int | None, time_limit: float | None,
              progress: Callable[[str], None] | None) -> ExplicitCifSupervisor:
    deadline = None if time_limit is None else time.monotonic() + time_limit
    en, g = explore(model.efa, max_states=max_states or DEFAULT_MAX_STATES, deadline=deadline, progress=progress)
    stats: dict = {}
    keep = supremal(g, progress=progress, stats=stats)
    n = g.num_states - 1  # the virtual root is the last state
    keep_states = keep[:n]
    new_index = np.cumsum(keep_states) - 1
    inside = keep[g.src] & keep[g.dst] & (g.src < n)
    triples = np.unique(np.stack([new_index[g.src[inside]], g.event[inside], new_index[g.dst[inside]]]), axis=1)
    src, ev, dst = triples  # one transition per (source, event, target), whichever edges produced it
    init = np.unique(en.initial_index)
    kept_init = new_index[init[keep_states[init]]]
    stats["plant_states"] = n
    return ExplicitCifSupervisor(model.efa, en.states[keep_states], g.marked[:n][keep_states], src, ev, dst,
                                 kept_init, len(init), stats)
