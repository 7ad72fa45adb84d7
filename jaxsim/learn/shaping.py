"""Potential-based reward shaping from the supervisor's closed loop (Ng, Harada & Russell 1999).

The potential of a DES state q is Φ(q) = −d(q), where d(q) is the fewest closed-loop transitions (plant ∧ Ψ,
controllable or not) from q to a *target* state: one where a progress event is allowed (``progress``), or, with
no progress events, a marked state (q ∈ Qm). A state outside the closed loop, or with no target reachable, gets
Φ = −(d_max + 1), one step worse than the farthest state that has a path. The shaped reward of a transition
q → q′ is

    F(q, q′) = γ Φ(q′) (1 − done) − Φ(q),

so along any trajectory the shaped discounted return differs from the unshaped one by γ^T Φ(q_T)(1 − done_T) −
Φ(q_0) alone: shaping of this form keeps every optimal policy. Unlike a shield, which only says what is
forbidden, Φ tells the learner where progress lies.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from jaxsim.des import paths
from jaxsim.des.tables import DESTables, mixed_radix_strides


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Potential:
    """Φ over the closed loop's states: sorted state ``codes`` (Σ_c q_c · strides_c) and their ``values``;
    ``outside`` for every other state."""

    codes: jax.Array
    strides: jax.Array
    values: jax.Array
    outside: jax.Array

    def __call__(self, q: jax.Array) -> jax.Array:
        """Φ(q) (float32; q: int32[C])."""
        code = jnp.dot(q, self.strides)
        i = jnp.clip(jnp.searchsorted(self.codes, code), 0, self.codes.shape[0] - 1)
        return jnp.where(self.codes[i] == code, self.values[i], self.outside)


def potential(tables: DESTables, sizes: np.ndarray, events: tuple[str, ...] | list[str], progress: tuple[str, ...] = (),
              scale: float = 1.0) -> Potential:
    """Φ = −``scale`` · d (module docstring) for the supervisor of ``tables`` (``sizes``: |Q_c| per component,
    ``events``: the event names in table order); ``progress``: the progress events' names (none: the marked
    states are the targets). State codes are int32: Π_c |Q_c| must be below 2³¹."""
    sizes = np.asarray(sizes, np.int64)
    if np.prod(sizes.astype(float)) >= 2.0 ** 31:
        raise ValueError("the product of the component sizes does not fit int32 state codes")
    unknown = sorted(set(progress) - set(events))
    if unknown:
        raise ValueError(f"progress events not in the model: {', '.join(unknown)}")
    loop = paths.closed_loop(tables, sizes)
    if progress:
        cols = [list(events).index(e) for e in progress]
        targets = np.any(loop.allowed[:, cols], axis=1)
    else:
        marked = np.asarray(tables.marked)
        targets = np.all(marked[np.arange(loop.states.shape[1])[None, :], loop.states], axis=1)
    d = paths.distances_to(loop, targets)
    far = float(np.max(d[np.isfinite(d)], initial=0.0)) + 1.0
    d = np.where(np.isfinite(d), d, far)
    strides = mixed_radix_strides(sizes).astype(np.int64)
    return Potential(codes=jnp.asarray((loop.states.astype(np.int64) @ strides).astype(np.int32)),
                     strides=jnp.asarray(strides.astype(np.int32)),
                     values=jnp.asarray(-scale * d, jnp.float32), outside=jnp.float32(-scale * far))


def shaping_reward(phi: Potential, q: jax.Array, q_next: jax.Array, done: jax.Array, discount: float) -> jax.Array:
    """F(q, q′) = γ Φ(q′)(1 − done) − Φ(q)."""
    return discount * phi(q_next) * (1.0 - done) - phi(q)
