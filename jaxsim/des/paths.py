"""Shortest paths in a compiled supervisor's closed loop, for policies that follow the supervisor.

:func:`closed_loop` enumerates, from the tables alone, the states the closed loop (plant ∧ Ψ) reaches from q0 and
its transitions (numpy, breadth first); :func:`distances_to_enabled` gives, for every reached state and every
controllable event σ, the fewest transitions (controllable or not) to a state where the closed loop enables σ;
:func:`guide` packs both for JAX, and :func:`guide_distances` reads, inside a jitted step, the distances of q and
of its successors under given events.
"""
from __future__ import annotations

import dataclasses
import hashlib
import os

import jax
import jax.numpy as jnp
import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from jaxsim.des.tables import DenseTable, DESTables, evaluate_nodes, mixed_radix_strides

UNREACHABLE = 255
"""Distance entry for 'no path' (and for states outside the closed loop)."""


@dataclasses.dataclass(frozen=True)
class ClosedLoop:
    """The reachable closed loop: ``states`` int32[N, C] (sorted by code), edges ``src → dst`` labelled ``event``,
    ``allowed`` bool[N, |Σ|] (plant ∧ Ψ at each state)."""

    states: np.ndarray
    src: np.ndarray
    event: np.ndarray
    dst: np.ndarray
    allowed: np.ndarray


def _psi_rows(tables: DESTables, q: np.ndarray) -> np.ndarray:
    if isinstance(tables.psi, DenseTable):
        words = np.asarray(tables.psi.words)[q @ np.asarray(tables.psi.strides)]
        e = np.arange(np.asarray(tables.controllable).shape[0])
        return ((words[:, e // 32] >> (e % 32).astype(np.uint32)) & 1).astype(bool)
    return evaluate_nodes(tables.psi, q)


def closed_loop(tables: DESTables, sizes: np.ndarray, max_states: int = 1 << 22) -> ClosedLoop:
    """The closed loop's reachable states (sorted by their mixed-radix code) and transitions, breadth
    first from q0 (``sizes``: |Q_c| per component). Raises ``ValueError`` beyond ``max_states`` states."""
    nxt, plant = np.asarray(tables.next), np.asarray(tables.plant)
    strides = mixed_radix_strides(np.asarray(sizes, np.int64)).astype(np.int64)
    c = np.arange(nxt.shape[0])
    frontier = np.asarray(tables.initial, np.int64)[None, :]
    known = frontier @ strides
    states, allowed, edges = [frontier], [], []
    while frontier.shape[0]:
        succ = nxt[c[None, :], frontier]                                   # [n, C, E]
        ok = np.all((succ >= 0) | ~plant[None, :, None], axis=1) & _psi_rows(tables, frontier)
        allowed.append(ok)
        s, e = np.nonzero(ok)
        dst = np.where(succ[s, :, e] >= 0, succ[s, :, e], frontier[s])
        codes = dst @ strides
        edges.append((frontier[s] @ strides, e, codes))
        fresh, first = np.unique(codes, return_index=True)
        keep = ~np.isin(fresh, known)
        frontier = dst[first[keep]]
        known = np.union1d(known, fresh[keep])
        states.append(frontier)
        if known.size > max_states:
            raise ValueError(f"the closed loop has more than {max_states} states")
    q = np.concatenate(states)
    order = np.argsort(q @ strides)
    src, event, dst = (np.concatenate(x) for x in zip(*edges))
    return ClosedLoop(states=q[order].astype(np.int32), src=np.searchsorted(known, src), event=event.astype(np.int32),
                      dst=np.searchsorted(known, dst), allowed=np.concatenate(allowed)[order])


def distances_to(loop: ClosedLoop, targets: np.ndarray) -> np.ndarray:
    """float64[N]: fewest closed-loop transitions (controllable or not) from each state to one of ``targets``
    (bool[N]; 0 there, ∞ where none is reachable)."""
    n = loop.states.shape[0]
    if not np.any(targets):
        return np.full(n, np.inf)
    reverse = csr_matrix((np.ones(len(loop.src)), (loop.dst, loop.src)), shape=(n, n))
    return dijkstra(reverse, directed=True, indices=np.flatnonzero(targets), min_only=True, unweighted=True)


def distances_to_enabled(loop: ClosedLoop, events: np.ndarray) -> np.ndarray:
    """uint8[N, len(events)]: fewest closed-loop transitions from each state to one where ``events[k]`` is
    allowed (0 there; :data:`UNREACHABLE` where none is reachable or the distance exceeds 254)."""
    out = np.full((loop.states.shape[0], len(events)), UNREACHABLE, np.uint8)
    for k, e in enumerate(np.asarray(events).tolist()):
        d = distances_to(loop, loop.allowed[:, e])
        fin = np.isfinite(d) & (d < UNREACHABLE)
        out[fin, k] = d[fin].astype(np.uint8)
    return out


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Guide:
    """Closed-loop distances for JAX: sorted state ``codes`` (Σ_c q_c · strides_c), ``dist[row, column[e]]`` for
    the code's state (``column[e]`` = −1 for events without a column)."""

    codes: jax.Array
    strides: jax.Array
    dist: jax.Array
    column: jax.Array


def guide(tables: DESTables, sizes: np.ndarray, events: np.ndarray | None = None,
          cache_dir: str | None = None) -> Guide:
    """Distances to where each of ``events`` (default: the controllable ones) is allowed, over the closed loop
    of ``tables``. State codes are int32, so Π_c |Q_c| must be below 2³¹. With ``cache_dir``, the arrays are
    kept there (``.npz``, named by a hash of the tables, sizes and events) and read back next time."""
    sizes = np.asarray(sizes, np.int64)
    if np.prod(sizes.astype(float)) >= 2.0 ** 31:
        raise ValueError("the product of the component sizes does not fit int32 state codes")
    ctrl = np.asarray(tables.controllable)
    events = np.flatnonzero(ctrl) if events is None else np.asarray(events)
    path = None
    if cache_dir:
        h = hashlib.sha256()
        for x in jax.tree_util.tree_leaves(tables) + [sizes, events]:
            h.update(np.ascontiguousarray(np.asarray(x)).tobytes())
        path = os.path.join(cache_dir, f"guide-{h.hexdigest()[:24]}.npz")
        if os.path.exists(path):
            with np.load(path) as z:
                return Guide(**{k: jnp.asarray(z[k]) for k in ("codes", "strides", "dist", "column")})
    loop = closed_loop(tables, sizes)
    strides = mixed_radix_strides(sizes).astype(np.int64)
    column = np.full(ctrl.shape[0], -1, np.int32)
    column[events] = np.arange(len(events))
    arrays = {"codes": (loop.states.astype(np.int64) @ strides).astype(np.int32),
              "strides": strides.astype(np.int32), "dist": distances_to_enabled(loop, events), "column": column}
    if path:
        os.makedirs(cache_dir, exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, path)
    return Guide(**{k: jnp.asarray(v) for k, v in arrays.items()})


def guide_distances(g: Guide, tables: DESTables, q: jax.Array, target: jax.Array,
                    events: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Distance from q, and from δ(q, σ_e) for each e of ``events`` (int32[K]), to a state where event
    ``target`` is allowed: (int32, int32[K]); :data:`UNREACHABLE` outside the closed loop."""
    succ = tables.next[jnp.arange(q.shape[0])[:, None], q[:, None], events[None, :]]   # [C, K]
    nq = jnp.where(succ >= 0, succ, q[:, None])
    codes = jnp.concatenate([jnp.dot(q, g.strides)[None], g.strides @ nq])
    col = jnp.maximum(g.column[target], 0)
    i = jnp.clip(jnp.searchsorted(g.codes, codes), 0, g.codes.shape[0] - 1)
    d = jnp.where(g.codes[i] == codes, g.dist[i, col].astype(jnp.int32), UNREACHABLE)
    return d[0], d[1:]
