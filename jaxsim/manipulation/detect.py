"""Uncontrollable events detected from the physics each step, as rising edges of boolean levels.

Levels (:class:`Levels`): touching(i) (hysteresis: on when dist ≤ 0 and f_n > ``touch_force``, off when dist >
``break_dist``; a retracting finger only loses contact: a touch while it turns back, e.g. when retract races the
contact in one step, is part of the commanded retraction), force closure of the touching contacts
(:func:`jaxsim.manipulation.grasp.force_closure` with the model's μ) over the contacts the plant model counts
(:func:`grasping`: not those of a relocating, blocked or free finger), unstable contact (some touching contact has
f_t² > μ² f_n² for ``slip_steps`` steps in a row: impacts are transient), workspace(i) (agent i's desired set-point
lies outside its ring while holding; latched while it holds, so the limit is reported once per grasp), misaligned(i)
(before contact, the angle between agent i's push direction b_i → slot and the inward surface normal exceeds
``misalign_angle``), goal (orientation within ``goal_tol`` of the target, in force closure; latched: reported once).
Detected events (:data:`CHANNELS`) are the rising edges of these levels (contact_break_i and no_force_closure:
falling edges of touching(i) and closure), restricted to where the controllers' abstraction defines them: contact
edges of an agent that is relocating are part of the commanded relocation (its end is relocated_i), misalignment is
judged while approaching or returning, and the work-space limit while holding. Force closure is reported with at
least ``min_closure_contacts`` contacts (two antipodal frictional contacts are already closed; the plant model
counts closure from three).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from jaxsim.manipulation import control, grasp
from jaxsim.manipulation.contacts import Contacts
from jaxsim.manipulation.model import N_AGENTS, Params

_A = range(1, N_AGENTS + 1)
CHANNELS: tuple[str, ...] = (tuple(f"contact_made_{i}" for i in _A) + tuple(f"contact_break_{i}" for i in _A)
                             + tuple(f"relocated_{i}" for i in _A) + tuple(f"misaligned_{i}" for i in _A)
                             + tuple(f"workspace_{i}" for i in _A)
                             + ("force_closure", "no_force_closure", "unstable_contact", "reoriented"))
"""Detection channels (the uncontrollable events of :mod:`symsup.examples.manipulation`), in the fixed order in
which they are applied to the DES each step."""


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Levels:
    touching: jax.Array     # bool[4]
    closure: jax.Array      # bool
    unstable: jax.Array     # bool
    slip_steps: jax.Array   # int32: consecutive steps with a contact outside its friction cone
    workspace: jax.Array    # bool[4]
    misaligned: jax.Array   # bool[4]
    goal: jax.Array         # bool


def init_levels() -> Levels:
    f4 = jnp.zeros(N_AGENTS, bool)
    return Levels(touching=f4, closure=jnp.array(False), unstable=jnp.array(False),
                  slip_steps=jnp.array(0, jnp.int32), workspace=f4,
                  misaligned=f4, goal=jnp.array(False))


def levels(prev: Levels, con: Contacts, obj: jax.Array, ctrl: control.Controller,
           clipped: jax.Array, p: Params) -> Levels:
    """The detection levels after a physics step."""
    rise = (con.dist <= 0) & (con.f_n > p.touch_force) & (ctrl.mode != control.RETRACT)
    touching = jnp.where(prev.touching, con.dist <= p.break_dist, rise)
    outside = jnp.any(touching & (con.f_t ** 2 > p.mu_model ** 2 * con.f_n ** 2) & (con.f_n > p.touch_force))
    slip_steps = jnp.where(outside, prev.slip_steps + 1, 0).astype(jnp.int32)
    mode = ctrl.mode
    pushing = (mode == control.APPROACH) | (mode == control.RETURN)
    misaligned = pushing & ~touching & (control.misalignment(obj, ctrl.slot, p) > p.misalign_angle)
    counted = touching & grasping(mode, misaligned)
    closure = grasp.force_closure(con.pos, con.normal, counted, obj[:2], p.mu_model, p.half_size, p.fc_margin)
    closure = closure & (jnp.sum(counted) >= p.min_closure_contacts)
    goal = prev.goal | (closure & (jnp.abs(obj[2] - p.goal_angle) < p.goal_tol))
    hold = mode == control.HOLD
    return Levels(touching=touching, closure=closure, unstable=slip_steps >= p.slip_steps, slip_steps=slip_steps,
                  workspace=hold & (clipped | prev.workspace),
                  misaligned=misaligned, goal=goal)


def grasping(mode: jax.Array, misaligned: jax.Array) -> jax.Array:
    """bool[4]: the agents whose touching contact the plant model counts (its CONTACTS): approaching (the contact
    is being made), holding, retracting (until the contact breaks) or ending a relocation; not those lifting off,
    moving, blocked, or free at home."""
    return ((mode == control.APPROACH) | (mode == control.HOLD) | (mode == control.RETRACT)
            | ((mode == control.RETURN) & ~misaligned))


def edges(prev: Levels, new: Levels, relocating: jax.Array, relocated: jax.Array) -> jax.Array:
    """The detected events of this step, bool[len(CHANNELS)]; ``relocating``: agents in a relocation leg."""
    up = lambda a, b: b & ~a  # noqa: E731
    free = ~relocating
    return jnp.concatenate([
        up(prev.touching, new.touching) & free, up(new.touching, prev.touching) & free, relocated,
        up(prev.misaligned, new.misaligned), up(prev.workspace, new.workspace),
        jnp.stack([up(prev.closure, new.closure), up(new.closure, prev.closure), up(prev.unstable, new.unstable),
                   up(prev.goal, new.goal)])])
