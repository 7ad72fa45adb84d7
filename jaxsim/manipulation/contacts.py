"""Per-contact forces decoded from MJX's constraint forces.

MJX lays out one contact slot per finger-object pair (slot i ↔ finger i, geom1 = finger, geom2 = object) with
pyramidal friction: condim 3 gives 4 rows of ``efc_force`` at ``efc_address`` (pyramid edges p0..p3).
Decoded in the contact frame (rows of ``frame``: normal from geom1 to geom2, tangents t1, t2):
f_n = Σ p, f_t1 = (p0 − p1) μ, f_t2 = (p2 − p3) μ. The in-plane tangential force is the projection of
f_t1 t1 + f_t2 t2 onto ẑ × n (the tangent frame rows are not always ordered the same way). Slots with
``dist > 0`` are not in contact and report zero force.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Contacts:
    """Per finger: dist, position (xy), inward normal on the object (xy, unit), f_n ≥ 0 and signed in-plane f_t."""

    dist: jax.Array      # float[4]
    pos: jax.Array       # float[4, 2]
    normal: jax.Array    # float[4, 2]
    f_n: jax.Array       # float[4]
    f_t: jax.Array       # float[4]: along ẑ × normal


def decode(pipeline_state) -> Contacts:
    """Contact geometry and forces of the four finger-object slots."""
    data = pipeline_state._impl if hasattr(pipeline_state, "_impl") else pipeline_state
    con = data.contact
    frame = con.frame.reshape(-1, 3, 3)
    addr = jnp.asarray(con.efc_address)
    rows = data.efc_force[addr[:, None] + jnp.arange(4)[None, :]]
    mu = con.friction[:, :2]
    f_n = rows.sum(axis=1)
    f_tan = ((rows[:, 0] - rows[:, 1]) * mu[:, 0])[:, None] * frame[:, 1] \
        + ((rows[:, 2] - rows[:, 3]) * mu[:, 1])[:, None] * frame[:, 2]
    n = frame[:, 0, :2]
    n = n / jnp.maximum(jnp.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    t = jnp.stack([-n[:, 1], n[:, 0]], axis=1)
    touching = con.dist <= 0
    f_t = jnp.sum(f_tan[:, :2] * t, axis=1)
    return Contacts(dist=con.dist, pos=con.pos[:, :2], normal=n,
                    f_n=jnp.where(touching, f_n, 0.0), f_t=jnp.where(touching, f_t, 0.0))
