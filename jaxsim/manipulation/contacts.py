"""Per-contact forces decoded from MJX's constraint forces.

MJX lays out one contact slot per finger-object pair (found by the finger's geom, :func:`decode`) with
pyramidal friction: condim 3 gives 4 rows of ``efc_force`` at ``efc_address`` (pyramid edges p0..p3).
Decoded in the contact frame (rows of ``frame``: normal from geom1 to geom2, turned into the object; tangents t1, t2):
f_n = Σ p, f_t1 = (p0 − p1) μ, f_t2 = (p2 − p3) μ. The in-plane tangential force is the projection of
f_t1 t1 + f_t2 t2 onto ẑ × n (the tangent frame rows are not always ordered the same way). Slots with
MJX ``dist > 0`` are not in contact and report zero force.

The distance is not MJX's: its sphere-box collider reports ``dist = 1.0`` (a sentinel) whenever the finger is
off the surface, so a gap of 1 mm and one of 10 cm look the same. :func:`surface` computes the true signed
finger-box distance from the poses instead (the sphere centre against the box's rectangle in the object frame,
minus the finger radius: exact for the box, equal to MJX's ``dist`` in contact), so the contact-break hysteresis
(``Params.break_dist``) sees the real gap. ``v_t`` is the finger's sliding velocity over the object's surface
(the finger's velocity less that of the surface point under it, along ẑ × n): the slip detector's motion test.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from jaxsim.manipulation.model import Params


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Contacts:
    """Per finger: signed surface distance (geometric, :func:`surface`), contact position (xy), inward normal on
    the object (xy, unit), f_n ≥ 0, signed in-plane f_t and the finger's sliding velocity v_t over the surface."""

    dist: jax.Array      # float[N]: m, < 0 penetrating
    pos: jax.Array       # float[N, 2]
    normal: jax.Array    # float[N, 2]
    f_n: jax.Array       # float[N]
    f_t: jax.Array       # float[N]: along ẑ × normal
    v_t: jax.Array       # float[N]: m/s, along ẑ × normal


def surface(obj: jax.Array, fingers: jax.Array, p: Params):
    """Signed distance of each finger sphere to the box (float[N], m), the closest surface point (float[N, 2],
    world) and the box's outward normal there (float[N, 2], unit); object pose ``obj`` = (x, y, θ), finger
    centres ``fingers`` float[N, 2]. Exact for the box: the centre's signed distance to the rectangle
    [−a, a]² in the object frame (outside: to the nearest point of its boundary, corners included; inside:
    minus the depth below the nearest face) less the finger radius."""
    c, s = jnp.cos(obj[2]), jnp.sin(obj[2])
    d = fingers - obj[:2]
    local = jnp.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)   # R(−θ) d
    q = jnp.abs(local) - p.half_size
    qp = jnp.maximum(q, 0.0)
    out = jnp.sqrt(jnp.maximum(jnp.sum(qp ** 2, axis=1), 1e-30))
    outside = jnp.any(q > 0, axis=1)
    sdf = jnp.where(outside, out, jnp.max(q, axis=1))
    sign = jnp.where(local >= 0, 1.0, -1.0)
    face = jnp.where((q[:, 0] >= q[:, 1])[:, None], jnp.array([1.0, 0.0]), jnp.array([0.0, 1.0]))
    n_local = jnp.where(outside[:, None], qp / out[:, None], face) * sign
    point_local = local - n_local * sdf[:, None]
    rot = jnp.array([[c, -s], [s, c]])
    return sdf - p.finger_radius, obj[:2] + point_local @ rot.T, n_local @ rot.T


def finger_geoms(mj_model, p: Params) -> np.ndarray:
    """The geom ids of the N fingers in ``mj_model`` (the scene's, :func:`jaxsim.manipulation.model.mjcf_xml`)."""
    import mujoco

    return np.array([mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_GEOM, f"finger{i}") for i in range(p.agents)],
                    np.int32)


def decode(pipeline_state, p: Params, geoms: np.ndarray) -> Contacts:
    """Contact geometry, forces and sliding velocities of the N finger-object pairs; ``geoms``: the fingers' geom
    ids (:func:`finger_geoms`). Each finger's contact slot is found by its geom (MJX orders its contacts by geom,
    not as the pairs are listed), and the slot's frame is turned so that its normal points into the object
    whichever of the pair MuJoCo made geom1."""
    n_f = p.agents
    data = pipeline_state._impl if hasattr(pipeline_state, "_impl") else pipeline_state
    con = data.contact
    finger = jnp.asarray(geoms)
    slot = jnp.argmax(jnp.any(con.geom[None, :, :] == finger[:, None, None], axis=2), axis=1)
    sign = jnp.where(con.geom[slot, 0] == finger, 1.0, -1.0)[:, None]  # geom1 the finger: n inward
    frame = con.frame.reshape(-1, 3, 3)[slot]
    addr = jnp.asarray(con.efc_address)[slot]
    rows = data.efc_force[addr[:, None] + jnp.arange(4)[None, :]]
    mu = con.friction[slot, :2]
    f_n = rows.sum(axis=1)
    f_tan = sign * (((rows[:, 0] - rows[:, 1]) * mu[:, 0])[:, None] * frame[:, 1]
                    + ((rows[:, 2] - rows[:, 3]) * mu[:, 1])[:, None] * frame[:, 2])
    n = sign * frame[:, 0, :2]
    n = n / jnp.maximum(jnp.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    t = jnp.stack([-n[:, 1], n[:, 0]], axis=1)
    touching = con.dist[slot] <= 0
    f_t = jnp.sum(f_tan[:, :2] * t, axis=1)
    qpos, qvel = pipeline_state.qpos, pipeline_state.qvel
    obj, fingers = qpos[:3], qpos[3:3 + 2 * n_f].reshape(-1, 2)
    dist, point, _ = surface(obj, fingers, p)
    r = point - obj[:2]
    v_surface = qvel[:2] + qvel[2] * jnp.stack([-r[:, 1], r[:, 0]], axis=1)      # v_o + ω ẑ × r
    v_t = jnp.sum((qvel[3:3 + 2 * n_f].reshape(-1, 2) - v_surface) * t, axis=1)
    return Contacts(dist=dist, pos=con.pos[slot, :2], normal=n,
                    f_n=jnp.where(touching, f_n, 0.0), f_t=jnp.where(touching, f_t, 0.0), v_t=v_t)
