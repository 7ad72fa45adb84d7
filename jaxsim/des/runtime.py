"""A discrete-event runtime over compiled tables: pure functions of (tables, state), jittable and vmappable.

The DES state holds q = (q_0, …, q_{C−1}) (plants, then specifications) and two counters. An event σ applied at q:
- **model mismatch** if some plant has δ_c(σ, q_c) undefined: the event is dropped (q unchanged), counted;
- otherwise every component with δ_c(σ, q_c) defined moves; if some specification has it undefined, that is a
  **specification violation** (counted; those specifications stay where they are).
Event index −1 is "no event" and leaves the state unchanged. Tables are arguments, never closed over, so a new
supervisor with the same array shapes reuses the compiled code.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from jaxsim.des.tables import DenseTable, DESTables, psi_dense, psi_nodes

NO_EVENT = -1


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class DESState:
    """q: int32[C] component states; mismatches, violations: int32 counters."""

    q: jax.Array
    mismatches: jax.Array
    violations: jax.Array


def init(tables: DESTables) -> DESState:
    """The initial state q0 = (q0_0, …, q0_{C−1}) with zero counters."""
    zero = jnp.zeros((), jnp.int32)
    return DESState(q=jnp.asarray(tables.initial, jnp.int32), mismatches=zero, violations=zero)


def psi(tables: DESTables, q: jax.Array) -> jax.Array:
    """Ψ(σ_e, q) for every e: bool[|Σ|] (True for every σ ∈ Σu)."""
    if isinstance(tables.psi, DenseTable):
        return psi_dense(tables.psi, q, tables.controllable.shape[0])
    return psi_nodes(tables.psi, q)


def successors(tables: DESTables, q: jax.Array) -> jax.Array:
    """δ_c(σ_e, q_c) for every component and event: int32[C, |Σ|], −1 where undefined."""
    return tables.next[jnp.arange(q.shape[0]), q]


def plant_enabled(tables: DESTables, q: jax.Array) -> jax.Array:
    """σ_e is enabled by the plant G at q: δ_c(σ_e, q_c) is defined for every plant c."""
    return jnp.all((successors(tables, q) >= 0) | ~tables.plant[:, None], axis=0)


def enabled(tables: DESTables, state: DESState) -> jax.Array:
    """The events the closed loop allows at q: plant-enabled ∧ Ψ, bool[|Σ|]."""
    return plant_enabled(tables, state.q) & psi(tables, state.q)


def is_marked(tables: DESTables, state: DESState) -> jax.Array:
    """q ∈ Qm: every component is in a marked state."""
    return jnp.all(tables.marked[jnp.arange(state.q.shape[0]), state.q])


def apply(tables: DESTables, state: DESState, event: jax.Array) -> DESState:
    """Apply σ_event (or nothing when ``event`` is −1), counting model mismatches and specification violations."""
    target = tables.next[jnp.arange(state.q.shape[0]), state.q, jnp.maximum(event, 0)]
    defined = target >= 0
    real = event >= 0
    plant_ok = jnp.all(defined | ~tables.plant)
    spec_ok = jnp.all(defined | tables.plant)
    move = real & plant_ok
    return DESState(q=jnp.where(move & defined, target, state.q),
                    mismatches=state.mismatches + (real & ~plant_ok).astype(jnp.int32),
                    violations=state.violations + (move & ~spec_ok).astype(jnp.int32))


def violated(tables: DESTables, state: DESState, event: jax.Array) -> jax.Array:
    """bool[C]: the specifications that σ_event violates at q (the plant takes it, δ_c(σ, q_c) is undefined for
    specification c); all False for −1 and for a model mismatch. ``apply`` counts one violation where any is."""
    target = tables.next[jnp.arange(state.q.shape[0]), state.q, jnp.maximum(event, 0)]
    defined = target >= 0
    move = (event >= 0) & jnp.all(defined | ~tables.plant)
    return move & ~defined & ~tables.plant


def step(tables: DESTables, state: DESState, events: jax.Array) -> DESState:
    """Apply a fixed-size batch of events int32[K] serially in index order (−1 entries are skipped)."""
    return jax.lax.fori_loop(0, events.shape[0], lambda k, s: apply(tables, s, events[k]), state)


def sample_event(key: jax.Array, allowed: jax.Array) -> jax.Array:
    """An event drawn uniformly from those with ``allowed[e]`` (the (r+1)-th one, r ~ U{0..n−1}), or −1 when
    there is none."""
    n = jnp.sum(allowed, dtype=jnp.int32)
    r = jax.random.randint(key, (), 0, jnp.maximum(n, 1))
    e = jnp.argmax(jnp.cumsum(allowed, dtype=jnp.int32) > r)
    return jnp.where(n > 0, e, NO_EVENT).astype(jnp.int32)
