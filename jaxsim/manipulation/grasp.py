"""Planar force closure: do the contact wrenches positively span the wrench space (f_x, f_y, τ/ρ) = R³?

Each contact (point p, inward unit normal n, friction μ) contributes the two friction-cone edges f = n ± μ t
(t = ẑ × n) with wrenches w = (f, (p − c) × f / ρ). The planar grasp matrix G = [w_k] has rank 3 in every
force-closure grasp, but rank 3 is not sufficient: closure needs G to *positively* span R³ (origin in the
interior of conv{w_k}).

:func:`force_closure` is a fixed-size, jittable test. The vectors positively span R³ iff no d ≠ 0 has
d·w_k ≤ 0 for all k. If such d exist and G has rank 3, the cone {d : Gᵀd ≤ 0} is pointed, so it has an extreme
ray, which is orthogonal to two independent w_i, w_j: d = ±(w_i × w_j). Hence: closure iff some pair is
independent and, for every independent pair, both ±(w_i × w_j) see some w_k strictly on their positive side.
Rank ≤ 2 fails automatically (the spanning plane's normal is a pair's cross product with every d·w_k = 0).
:func:`force_closure_lp` is the LP reference (scipy): rank 3 and ∃ λ ≥ 1 with G λ = 0.
"""
from __future__ import annotations

import itertools

import jax
import jax.numpy as jnp
import numpy as np


def wrenches(pos: jax.Array, normal: jax.Array, active: jax.Array, center: jax.Array, mu: float,
             rho: float) -> jax.Array:
    """Friction-cone edge wrenches float[2K, 3] (zero rows for inactive contacts)."""
    t = jnp.stack([-normal[:, 1], normal[:, 0]], axis=1)
    f = jnp.concatenate([normal + mu * t, normal - mu * t], axis=0)
    r = jnp.concatenate([pos, pos], axis=0) - center
    tau = (r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]) / rho
    w = jnp.concatenate([f, tau[:, None]], axis=1)
    return w * jnp.concatenate([active, active])[:, None]


def positively_spans(w: jax.Array, margin: float = 1e-6) -> jax.Array:
    """True iff the rows of ``w`` (float[M, 3]) positively span R³, with margin on normalised vectors."""
    m = w.shape[0]
    i, j = (np.array(x) for x in zip(*itertools.combinations(range(m), 2)))
    wn = w / jnp.maximum(jnp.linalg.norm(w, axis=1, keepdims=True), 1e-12)
    d = jnp.cross(wn[i], wn[j])
    norm = jnp.linalg.norm(d, axis=1)
    valid = norm > 1e-6
    dots = (d / jnp.maximum(norm, 1e-12)[:, None]) @ wn.T
    ok = (dots.max(axis=1) > margin) & (dots.min(axis=1) < -margin)
    return jnp.any(valid) & jnp.all(ok | ~valid)


def force_closure(pos: jax.Array, normal: jax.Array, active: jax.Array, center: jax.Array, mu: float,
                  rho: float, margin: float = 1e-6) -> jax.Array:
    """Planar frictional force closure of the active contacts (jittable, fixed size)."""
    return positively_spans(wrenches(pos, normal, active.astype(pos.dtype), center, mu, rho), margin)


def grasp_rank(pos, normal, active, center, mu: float, rho: float) -> int:
    """Rank of the planar grasp matrix (numpy): necessary, not sufficient, for closure when it is 3."""
    w = np.asarray(wrenches(jnp.asarray(pos), jnp.asarray(normal), jnp.asarray(active, float),
                            jnp.asarray(center), mu, rho))
    return int(np.linalg.matrix_rank(w, tol=1e-9))


def force_closure_lp(pos, normal, active, center, mu: float, rho: float) -> bool:
    """Reference test (scipy LP): rank G = 3 and G λ = 0 has a solution with λ ≥ 1."""
    from scipy.optimize import linprog

    w = np.asarray(wrenches(jnp.asarray(pos), jnp.asarray(normal), jnp.asarray(active, float),
                            jnp.asarray(center), mu, rho), dtype=float)
    w = w[np.linalg.norm(w, axis=1) > 0]
    if w.shape[0] < 4 or np.linalg.matrix_rank(w, tol=1e-9) < 3:
        return False
    res = linprog(np.zeros(w.shape[0]), A_eq=w.T, b_eq=np.zeros(3), bounds=[(1, None)] * w.shape[0],
                  method="highs")
    return bool(res.status == 0)
