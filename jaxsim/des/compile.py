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

A reduced supervisor R (:func:`symsup.reduce`, ``reduced=``) compiles as one more component, R itself, whose
state y is read alongside the plant's; Ψ is then a table over y alone (:func:`compile_reduced`).
"""
from __future__ import annotations

import dataclasses
from typing import Literal

import jax.numpy as jnp
import numpy as np

from jaxsim.des.components import Components, LocationMap, RowIndex, StateMap, des_components
from jaxsim.des.tables import (DENSE_MAX_BYTES, DESTables, NodeTable, dense_bytes, dense_from_nodes, evaluate_nodes,
                               node_table, read_sizes)
from symsup.explicit.psi import psi_nodes_from_rows
from symsup.reduction.supreduce import Reduced
from symsup.supervisor import Supervisor

CARES = ("controlled", "all")
FORMS = ("auto", "dense", "nodes")


def compile_supervisor(sup: Supervisor, form: Literal["auto", "dense", "nodes"] = "auto",
                       care: Literal["controlled", "all"] = "controlled", dense_max_bytes: int = DENSE_MAX_BYTES,
                       components: Components | None = None, reduced: Reduced | None = None) -> DESTables:
    """The :class:`DESTables` of ``sup`` (module docstring). ``form="auto"`` picks the dense table when its
    words take at most ``dense_max_bytes``, else the node table; ``components``: those of ``sup.model`` when
    already built (:func:`~jaxsim.des.components.des_components`); ``reduced``: a reduced supervisor R of
    ``sup`` (:func:`symsup.reduce`), compiled instead of Ψ by :func:`compile_reduced` (``care`` then has no
    effect: R's table is exact on every y)."""
    if care not in CARES:
        raise ValueError(f"unknown care set {care!r} (choose from {', '.join(CARES)})")
    if form not in FORMS:
        raise ValueError(f"unknown table form {form!r} (choose from {', '.join(FORMS)})")
    if reduced is not None:
        return compile_reduced(sup, reduced, form, dense_max_bytes, components)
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


# -- a reduced supervisor (symsup.reduce) ----------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class ReducedMap(StateMap):
    """q = (q_base, y): the DES state of x under ``base`` with the state y = cell(x) of R appended (−1 in every
    component of a state off X)."""

    base: StateMap
    rows: RowIndex
    cells: np.ndarray

    def des_states(self, rows: np.ndarray) -> np.ndarray:
        q = self.base.des_states(rows)
        at = self.rows(rows)
        inside = at >= 0
        y = np.full(at.shape, -1, dtype=np.int32)
        y[inside] = self.cells[at[inside]]  # (no cell to read when X, and so Y, is empty)
        out = np.concatenate([q, y[:, None]], axis=1)
        out[(out < 0).any(axis=1)] = -1
        return out

    def model_states(self, q: np.ndarray) -> np.ndarray:
        return self.base.model_states(np.asarray(q)[:, :-1])


def with_reduced(comps: Components, model_events: list[str], reduced: Reduced) -> Components:
    """``comps`` and R = (Y, Σ, κ, y0, Ym) as one more component, last, of the specification kind (the runtime
    counts a violation where κ(y, σ) is undefined, which the closed loop never meets: L(S/G) ⊆ L(R)); κ over
    the model's events by name, y itself for an event outside R's alphabet; q0_R = y0 = 0, marked Ym."""
    r = reduced.automaton
    own = r.table()
    kappa = np.repeat(np.arange(r.num_states, dtype=np.int32)[:, None], len(model_events), axis=1)
    for e, n in enumerate(model_events):
        if n in r.event_index:
            kappa[:, e] = own[:, r.event_index[n]]
    width = max(int(comps.next.shape[1]), r.num_states)
    nxt = np.full((comps.next.shape[0] + 1, width, len(model_events)), -1, dtype=np.int32)
    nxt[:-1, :comps.next.shape[1]] = comps.next
    nxt[-1, :r.num_states] = kappa
    marked = np.zeros(nxt.shape[:2], dtype=bool)
    marked[:-1, :comps.marked.shape[1]] = comps.marked
    marked[-1, :r.num_states] = r.marked_mask()
    low = np.min(reduced.rows, axis=0) if reduced.rows.shape[0] else np.zeros(reduced.rows.shape[1], np.int64)
    size = (np.max(reduced.rows, axis=0) - low + 1) if reduced.rows.shape[0] else np.ones_like(low)
    return dataclasses.replace(
        comps, names=comps.names + (r.name,), locations=comps.locations + (tuple(r.states),),
        sizes=np.append(comps.sizes, r.num_states).astype(np.int64), next=nxt,
        plant=np.append(comps.plant, False), marked=marked,
        initial=np.append(comps.initial, r.initial).astype(np.int32),
        state_map=ReducedMap(comps.state_map, RowIndex.of(reduced.rows, low, size), reduced.cells))


def compile_reduced(sup: Supervisor, reduced: Reduced, form: Literal["auto", "dense", "nodes"], dense_max_bytes: int,
                    components: Components | None) -> DESTables:
    """The :class:`DESTables` of the reduced supervisor R of ``sup`` (:func:`symsup.reduce`): the components of
    ``sup.model`` plus R's own state y (:func:`with_reduced`), read alongside the plant state, and
    Ψ(σ, q) = [κ(y, σ)!] for σ ∈ Σc (1 for σ ∈ Σu), a table over y alone: by control equivalence,
    L(R) ∩ L(G) = L(S/G), the closed loop is that of S. The arguments as for :func:`compile_supervisor`
    (which checks them)."""
    if reduced.supervisor_states != sup.controlled_states:
        raise ValueError(f"the reduced supervisor was made from a supervisor of {reduced.supervisor_states} states, "
                         f"this one has {sup.controlled_states}")
    base = des_components(sup.model, sup) if components is None else components
    names = [n for n, _ in sup.model.events]
    comps = with_reduced(base, names, reduced)
    ny = int(comps.sizes[-1])
    return tables_over_last(comps, comps.next[-1, :ny] >= 0, form, dense_max_bytes)


def tables_over_last(comps: Components, allowed: np.ndarray, form: Literal["auto", "dense", "nodes"],
                     dense_max_bytes: int) -> DESTables:
    """The :class:`DESTables` of ``comps`` with Ψ a table over the last component y alone:
    Ψ(σ, q) = ``allowed[y, σ]`` for σ ∈ Σc, 1 for σ ∈ Σu (``allowed``: one row per state of y)."""
    ny = int(comps.sizes[-1])
    always = ~comps.controllable
    nodes = psi_nodes_from_rows(np.array([ny]), np.arange(ny, dtype=np.int64)[:, None], allowed | always[None, :],
                                always, care="all")
    psi = node_table(nodes, np.array([comps.sizes.shape[0] - 1]))
    if form == "dense" or (form == "auto" and dense_bytes(read_sizes(comps.sizes, psi), len(comps.events))
                           <= dense_max_bytes):
        psi = dense_from_nodes(comps.sizes, psi)
    return DESTables(psi=psi, **{k: jnp.asarray(v) for k, v in comps.arrays().items()})
