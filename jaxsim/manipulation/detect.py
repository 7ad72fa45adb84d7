"""Uncontrollable events detected from the physics each step, as rising edges of boolean levels.

Levels (:class:`Levels`): touching(i) (hysteresis on the true finger-box surface distance
:func:`jaxsim.manipulation.contacts.surface`, not MJX's ``dist``, which is a 1.0 sentinel off the surface: on
when dist ≤ 0 and f_n > ``touch_force``, off when dist > ``break_dist``; a retracting finger only loses contact:
a touch while it turns back, e.g. when retract races the contact in one step, is part of the commanded
retraction; so does a blocked one: a finger found misaligned just before it touches may still hit the surface
while it backs off to its stand-off, and the plant model has no contact_made_i in Misaligned; nor does a finger
at home: contact_made_i is an approach reaching the surface, and the plant model's Free has none — what touches a
finger at rest is the object released after the goal, falling onto it), force closure of
the touching contacts (:func:`jaxsim.manipulation.grasp.force_closure` with the model's μ ``mu_model``) over the
contacts the plant model counts (:func:`grasping`: not those of a relocating, blocked or free finger), unstable
contact (a contact of a finger that holds, mode HOLD and still touching, slides: its force is at the edge of the
physical friction cone, f_t² ≥ (``slip_ratio`` · ``friction``)² f_n², and the finger moves over the surface
faster than ``slip_speed``, for ``slip_steps`` steps in a row; impacts are transient, retracting and relocating
fingers slide by command, and a ratio inside the physical cone does not slip whatever the model's μ),
workspace(i) (agent i's desired set-point lies outside its ring while it holds, judged after this step's contact
update: a finger that loses contact in this step does not report it; latched while it holds, so the limit is
reported once per grasp), misaligned(i) (before contact, the angle between agent i's push direction b_i → slot
and the inward surface normal exceeds ``misalign_angle``), goal (the object lifted at least half ``lift_height``
off its pegs, its orientation within ``goal_tol`` of the target, in force closure and at rest: |ω| <
``rest_omega`` and its speed below ``rest_speed`` for ``rest_steps`` steps in a row, so it does not fire while
the object still turns or slides out of the grasp; ω is the orientation's change over the step divided by
``timestep``, which is MJX's hinge velocity exactly under its semi-implicit Euler step with one physics step per
environment step, as the environment runs; latched: reported once).
Detected events (:func:`channels`) are the rising edges of these levels (contact_break_i and no_force_closure:
falling edges of touching(i) and closure), restricted to where the controllers' abstraction defines them: contact
edges of an agent that is relocating are part of the commanded relocation (its end is relocated_i), misalignment is
judged while approaching or returning, and the work-space limit while holding. Force closure is reported with at
least ``min_closure_contacts`` contacts (two antipodal frictional contacts are already closed; the plant model
counts closure from three).
"""
from __future__ import annotations

import dataclasses
from functools import cache

import jax
import jax.numpy as jnp

from jaxsim.manipulation import control, grasp
from jaxsim.manipulation.contacts import Contacts
from jaxsim.manipulation.model import Params


@cache
def channels(n: int) -> tuple[str, ...]:
    """Detection channels of the N-agent scene (the uncontrollable events of :mod:`symsup.examples.manipulation`),
    in the fixed order in which they are applied to the DES each step."""
    a = range(1, n + 1)
    return (tuple(f"contact_made_{i}" for i in a) + tuple(f"contact_break_{i}" for i in a)
            + tuple(f"relocated_{i}" for i in a) + tuple(f"misaligned_{i}" for i in a)
            + tuple(f"workspace_{i}" for i in a)
            + ("force_closure", "no_force_closure", "unstable_contact", "reoriented"))


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Levels:
    touching: jax.Array     # bool[N]
    closure: jax.Array      # bool
    unstable: jax.Array     # bool
    slip_steps: jax.Array   # int32: consecutive steps with a contact outside its friction cone
    workspace: jax.Array    # bool[N]
    misaligned: jax.Array   # bool[N]
    goal: jax.Array         # bool
    theta: jax.Array        # last step's orientation
    rest_steps: jax.Array   # int32: consecutive steps at rest


def init_levels(n: int, theta: jax.Array | float = 0.0) -> Levels:
    """All levels low for ``n`` agents, the object at orientation ``theta`` (at rest)."""
    off = jnp.zeros(n, bool)
    return Levels(touching=off, closure=jnp.array(False), unstable=jnp.array(False),
                  slip_steps=jnp.array(0, jnp.int32), workspace=off, misaligned=off, goal=jnp.array(False),
                  theta=jnp.asarray(theta, jnp.float32), rest_steps=jnp.int32(0))


def levels(prev: Levels, con: Contacts, obj: jax.Array, ctrl: control.Controller,
           clipped: jax.Array, p: Params, velocity: jax.Array | None = None) -> Levels:
    """The detection levels after a physics step; ``velocity``: the object's linear velocity (vx, vy) (None: at
    rest, as for a hand-placed object)."""
    mode = ctrl.mode
    commanded = (mode != control.HOME) & (mode != control.RETRACT) & (mode != control.BLOCKED)
    rise = (con.dist <= 0) & (con.f_n > p.touch_force) & commanded
    touching = jnp.where(prev.touching, con.dist <= p.break_dist, rise)
    holding = (mode == control.HOLD) & touching     # holds after this step (control.advance: HOLD & ~touching
    #                                                 → APPROACH); not approaching, retracting or relocating
    at_edge = con.f_t ** 2 >= (p.slip_ratio * p.friction) ** 2 * con.f_n ** 2
    sliding = jnp.abs(con.v_t) > p.slip_speed
    slipping = jnp.any(holding & (con.f_n > p.touch_force) & at_edge & sliding)
    slip_steps = jnp.where(slipping, prev.slip_steps + 1, 0).astype(jnp.int32)
    pushing = (mode == control.APPROACH) | (mode == control.RETURN)
    misaligned = pushing & ~touching & (control.misalignment(obj, ctrl.slot, p) > p.misalign_angle)
    counted = touching & grasping(mode, misaligned)
    closure = grasp.force_closure(con.pos, con.normal, counted, obj[:2], p.mu_model, p.half_size, p.fc_margin)
    closure = closure & (jnp.sum(counted) >= p.min_closure_contacts)
    omega = (obj[2] - prev.theta) / p.timestep
    speed = jnp.zeros(()) if velocity is None else jnp.linalg.norm(velocity)
    at_rest = (jnp.abs(omega) < p.rest_omega) & (speed < p.rest_speed)
    rest_steps = jnp.where(at_rest, prev.rest_steps + 1, 0).astype(jnp.int32)
    lifted = obj[1] - ctrl.rest[1] >= 0.5 * p.lift_height
    goal = prev.goal | (closure & lifted & (jnp.abs(obj[2] - p.goal_angle) < p.goal_tol)
                        & (rest_steps >= p.rest_steps))
    return Levels(touching=touching, closure=closure, unstable=slip_steps >= p.slip_steps, slip_steps=slip_steps,
                  workspace=holding & (clipped | prev.workspace),
                  misaligned=misaligned, goal=goal, theta=jnp.asarray(obj[2], jnp.float32), rest_steps=rest_steps)


def grasping(mode: jax.Array, misaligned: jax.Array) -> jax.Array:
    """bool[N]: the agents whose touching contact the plant model counts (its CONTACTS): approaching (the contact
    is being made), holding, retracting (until the contact breaks) or ending a relocation; not those lifting off,
    moving, blocked, or free at home."""
    return ((mode == control.APPROACH) | (mode == control.HOLD) | (mode == control.RETRACT)
            | ((mode == control.RETURN) & ~misaligned))


def edges(prev: Levels, new: Levels, relocating: jax.Array, relocated: jax.Array) -> jax.Array:
    """The detected events of this step, bool[len(channels(N))]; ``relocating``: agents in a relocation leg."""
    up = lambda a, b: b & ~a  # noqa: E731
    free = ~relocating
    return jnp.concatenate([
        up(prev.touching, new.touching) & free, up(new.touching, prev.touching) & free, relocated,
        up(prev.misaligned, new.misaligned), up(prev.workspace, new.workspace),
        jnp.stack([up(prev.closure, new.closure), up(new.closure, prev.closure), up(prev.unstable, new.unstable),
                   up(prev.goal, new.goal)])])
