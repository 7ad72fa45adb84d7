"""Physical failures of the lift-and-turn task, judged from the physics alone (no DES event, no controller state).

Per step, three levels (:data:`KINDS`); a failure is a rising edge of one of them, so each episode of falling,
overload or overlap counts once:

- ``dropped``: the object falls — its vertical velocity below −``drop_speed`` (0.25 m/s: a free fall of 3 mm;
  a held object moves at the lift rate, 0.1 m/s) — or has slid out of the grasp, its centre more than
  ``drop_depth`` below the height the grasp holds it at (the reference y₀ + h) after it had been lifted off its
  pegs by half that (:func:`aloft`);
- ``force_over_limit``: a finger-object normal force above the fingertip's rated load ``contact_force_limit``
  (the servos push at most ``force_limit``; more comes from impacts, e.g. the falling object landing on a finger);
- ``collision``: two fingertips overlap (centres closer than two radii) or a fingertip overlaps a support peg —
  pairs the simulation does not collide, so their overlap is reported instead of simulated.
"""
from __future__ import annotations

import itertools

import jax
import jax.numpy as jnp
import numpy as np

from jaxsim.manipulation import model
from jaxsim.manipulation.contacts import Contacts
from jaxsim.manipulation.model import Params

KINDS: tuple[str, ...] = ("dropped", "force_over_limit", "collision")


def aloft(was: jax.Array, qpos: jax.Array, rest_y: jax.Array, p: Params) -> jax.Array:
    """Whether the object has been lifted off its pegs (rest height ``rest_y``) by ``drop_depth`` / 2 in this
    episode."""
    return was | (qpos[1] > rest_y + 0.5 * p.drop_depth)


def levels(qpos: jax.Array, qvel: jax.Array, con: Contacts, held_y: jax.Array, lifted: jax.Array,
           p: Params) -> jax.Array:
    """bool[len(KINDS)]: the failure levels of the state (qpos, qvel) with finger contacts ``con``, the grasp
    holding the object's centre at height ``held_y``, ``lifted``: :func:`aloft`."""
    fingers = qpos[3:3 + 2 * p.agents].reshape(-1, 2)
    i, j = (np.array(x, np.int32) for x in zip(*itertools.combinations(range(p.agents), 2)))
    gap = jnp.linalg.norm(fingers[i] - fingers[j], axis=1) - 2 * p.finger_radius
    pegs = jnp.asarray(model.pegs(p))
    peg_gap = jnp.linalg.norm(fingers[:, None, :] - pegs[None], axis=2) - p.finger_radius - p.peg_radius
    dropped = (qvel[1] < -p.drop_speed) | (lifted & (qpos[1] < held_y - p.drop_depth))
    return jnp.stack([dropped, jnp.any(con.f_n > p.contact_force_limit), jnp.any(gap < 0) | jnp.any(peg_gap < 0)])
