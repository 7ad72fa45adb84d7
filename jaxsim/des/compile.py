"""Compile a supervisor (S, Ψ) of either engine, for a ``.gen`` problem or a CIF model, into :class:`DESTables`.

Only the :class:`~symsup.supervisor.Supervisor` interface is used. The components come from the model
(:mod:`jaxsim.des.components`); Ψ from ``sup.psi_nodes(care)``, the supervisor's ROBDD over the codes
x_v − low_v of the model variables:

- location components: q_c is the location x_v of component c's automaton (low_v = 0), so the supervisor's
  table is read on q directly, variable v as component c (:func:`~jaxsim.des.tables.node_table`);
- reachable components: Ψ reads component 1 only: Ψ(σ, q) = Ψ_sup(σ, x_{q_1}), evaluated on the listed
  states of G ‖ E and rebuilt as a ROBDD over the bits of q_1 that is exact on them
  (:func:`symsup.explicit.psi.psi_nodes_from_rows`, restricted to the listed states).

``care="controlled"``: Ψ exact on X and free elsewhere (reachable components: X listed); ``care="all"``: also
Ψ(σ, q) = 0 for σ ∈ Σc off X (reachable components: every state of G ‖ E listed). A dense table tabulates the
node table over the components it reads.
"""
from __future__ import annotations

from typing import Literal

import jax.numpy as jnp
import numpy as np

from jaxsim.des.components import Components, LocationMap, des_components
from jaxsim.des.tables import (DENSE_MAX_BYTES, DESTables, NodeTable, dense_bytes, dense_from_nodes, evaluate_nodes,
                               node_table, read_sizes)
from symsup.explicit.psi import psi_nodes_from_rows
from symsup.supervisor import Supervisor

CARES = ("controlled", "all")
FORMS = ("auto", "dense", "nodes")


def compile_supervisor(sup: Supervisor, form: Literal["auto", "dense", "nodes"] = "auto",
                       care: Literal["controlled", "all"] = "controlled", dense_max_bytes: int = DENSE_MAX_BYTES,
                       components: Components | None = None) -> DESTables:
    """The :class:`DESTables` of ``sup`` (module docstring). ``form="auto"`` picks the dense table when its
    words take at most ``dense_max_bytes``, else the node table; ``components``: those of ``sup.model`` when
    already built (:func:`~jaxsim.des.components.des_components`)."""
    if care not in CARES:
        raise ValueError(f"unknown care set {care!r} (choose from {', '.join(CARES)})")
    if form not in FORMS:
        raise ValueError(f"unknown table form {form!r} (choose from {', '.join(FORMS)})")
    comps = des_components(sup.model, sup) if components is None else components
    psi = psi_table(sup, comps, care)
    ne = len(comps.events)
    if form == "dense" or (form == "auto" and dense_bytes(read_sizes(comps.sizes, psi), ne) <= dense_max_bytes):
        psi = dense_from_nodes(comps.sizes, psi)
    return DESTables(psi=psi, **{k: jnp.asarray(v) for k, v in comps.arrays().items()})


def psi_table(sup: Supervisor, comps: Components, care: str) -> NodeTable:
    """Ψ of ``sup`` as a node table over the DES states of ``comps``."""
    nodes = sup.psi_nodes(care)
    if isinstance(comps.state_map, LocationMap):
        component = np.empty(comps.state_map.variables.shape[0], dtype=np.int64)
        component[comps.state_map.variables] = np.arange(component.shape[0])
        return node_table(nodes, component)
    n = int(comps.sizes[1])
    if care == "all":
        listed = np.arange(n, dtype=np.int64)
    else:
        q = comps.des_states(sup.state_tuples(max_states=max(n, 1)))[:, 1]
        listed = np.unique(q[q >= 0])  # X ⊆ G‖E once reachable: other states of X are never visited
    rows = comps.model_states(np.stack([np.zeros_like(listed), listed], axis=1))
    low = np.array([v.low for v in sup.model.variables], dtype=np.int64)
    values = evaluate_nodes(node_table(nodes), rows - low)
    return node_table(psi_nodes_from_rows(np.array([n]), listed[:, None], values, ~comps.controllable,
                                          care="listed"), np.array([1]))
