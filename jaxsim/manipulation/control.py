"""Low-level controllers behind the controllable commands: finger position set-points from a per-agent mode.

Commands (:data:`COMMANDS`, named as the events of :mod:`symsup.examples.manipulation`): approach_i, retract_i,
relocate_i, realign_i, adjust_grasp, rotate. Modes of agent i: HOME (free, at its home position), APPROACH
(towards its slot until contact; also after a held contact is lost), HOLD (grasping its slot, set-point
``grip_depth`` inside the surface), RETRACT (back home), relocation's legs LEAVE (lift off to ``clearance``),
MOVE (to the other slot at clearance; the slot switches as MOVE starts) and RETURN (onto the new slot until
contact), and BLOCKED (misaligned: waits at clearance until realign_i picks the better-aligned slot and approaches
again, or retract_i).

Holding fingers grip their slots on the object posed at the reference orientation θ_ref (so the grasp resists
turning away from it); ``rotate`` ramps θ_ref at ``rotate_rate`` (at most ``max_lead`` ahead of the object: the
fingers carry it round) up to the goal orientation (the reference stops there, so the object comes to rest at the
goal instead of overshooting it: ``reoriented`` needs it at rest), until the object reaches the goal, a holding
finger hits its workspace limit or force closure is lost;
``adjust_grasp`` stops rotating, resets θ_ref to the object's orientation (no tangential load) and squeezes 1.5×
for ``adjust_steps`` so the contact forces come back inside the friction cones. Set-points are clipped to each
agent's workspace ring.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp

from jaxsim.manipulation import model
from jaxsim.manipulation.model import N_AGENTS, Params

HOME, APPROACH, HOLD, RETRACT, LEAVE, MOVE, RETURN, BLOCKED = range(8)

_KINDS = ("approach", "retract", "relocate", "realign")
COMMANDS: tuple[str, ...] = (("none",) + tuple(f"{k}_{i}" for k in _KINDS for i in range(1, N_AGENTS + 1))
                             + ("adjust_grasp", "rotate"))
"""Physics command ids (agents numbered 1..4 as in the seed); 0 is no command."""
CMD = {name: k for k, name in enumerate(COMMANDS)}


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Controller:
    """mode, slot: int32[4]; theta_ref: grasp reference orientation; rotating: bool; adjust: steps left."""

    mode: jax.Array
    slot: jax.Array
    theta_ref: jax.Array
    rotating: jax.Array
    adjust: jax.Array


INITIAL_SLOTS = (1, 0, 1, 0)
"""Torque-free start: opposite agents sit at opposite offsets; agents 2 and 4 at the slots a turn carries away."""


def init(theta: jax.Array) -> Controller:
    return Controller(mode=jnp.zeros(N_AGENTS, jnp.int32), slot=jnp.asarray(INITIAL_SLOTS, jnp.int32),
                      theta_ref=jnp.asarray(theta), rotating=jnp.array(False), adjust=jnp.array(0, jnp.int32))


def command(c: Controller, cmd: jax.Array, obj: jax.Array, p: Params) -> Controller:
    """Start the controller of physics command ``cmd`` (0: none) with the object at pose ``obj``."""
    agent = (cmd - 1) % N_AGENTS
    mine = jnp.arange(N_AGENTS) == agent
    kind = jnp.where(cmd == 0, 0, (cmd - 1) // N_AGENTS + 1)  # 1..4 as _KINDS, 5: adjust_grasp or rotate
    new_mode = jnp.select([kind == 1, kind == 2, kind == 3, kind == 4], [APPROACH, RETRACT, LEAVE, APPROACH], -1)
    mode = jnp.where(mine & (new_mode >= 0), new_mode, c.mode)
    better = jnp.where(misalignment(obj, 1 - c.slot, p) < misalignment(obj, c.slot, p), 1 - c.slot, c.slot)
    slot = jnp.where(mine & (kind == 4), better, c.slot)
    is_adjust, is_rotate = cmd == CMD["adjust_grasp"], cmd == CMD["rotate"]
    return Controller(mode=mode.astype(jnp.int32), slot=slot.astype(jnp.int32),
                      theta_ref=jnp.where(is_adjust, obj[2], c.theta_ref),
                      rotating=(c.rotating | is_rotate) & ~is_adjust,
                      adjust=jnp.where(is_adjust, p.adjust_steps, c.adjust).astype(jnp.int32))


def misalignment(obj: jax.Array, slot: jax.Array, p: Params) -> jax.Array:
    """Angle between agent i's push direction (b_i → its slot) and the inward normal there: float[4]."""
    pos, n = slot_world(obj, slot, p)
    push = pos - jnp.asarray(model.bases(p))
    push = push / jnp.maximum(jnp.linalg.norm(push, axis=1, keepdims=True), 1e-9)
    return jnp.arccos(jnp.clip(jnp.sum(push * -n, axis=1), -1.0, 1.0))


def rot(theta: jax.Array) -> jax.Array:
    c, s = jnp.cos(theta), jnp.sin(theta)
    return jnp.array([[c, -s], [s, c]])


def slot_world(obj: jax.Array, slot: jax.Array, p: Params, theta: jax.Array | None = None):
    """World position and outward normal of each agent's slot, object at (x, y, θ or ``theta``): float[4, 2] ×2."""
    r = rot(obj[2] if theta is None else theta)
    local = jnp.asarray(model.slots(p))[jnp.arange(N_AGENTS), slot]
    return obj[:2] + local @ r.T, jnp.asarray(model.face_normals()) @ r.T


def clip_ring(target: jax.Array, p: Params):
    """Set-points clipped to r_min ≤ ‖r − b_i‖ ≤ r_max; also whether each desired set-point was outside."""
    b = jnp.asarray(model.bases(p))
    d = target - b
    r = jnp.linalg.norm(d, axis=1, keepdims=True)
    rc = jnp.clip(r, p.r_min, p.r_max)
    return b + d * rc / jnp.maximum(r, 1e-9), (jnp.abs(r - rc) > 1e-3)[:, 0]


def setpoints(c: Controller, obj: jax.Array, p: Params):
    """Finger set-points float[4, 2] and the workspace flags bool[4] for the current modes."""
    pos, n = slot_world(obj, c.slot, p, c.theta_ref)
    pos0, n0 = slot_world(obj, c.slot, p)
    hold = pos - n * p.grip_depth * jnp.where(c.adjust > 0, 1.5, 1.0)
    home = jnp.asarray(model.homes(p))
    m = c.mode[:, None]
    target = jnp.select(
        [m == HOME, m == APPROACH, m == HOLD, m == RETRACT, (m == LEAVE) | (m == MOVE) | (m == BLOCKED)],
        [home, pos0 - n0 * p.approach_depth, hold, home, pos0 + n0 * p.clearance],
        pos0 - n0 * p.approach_depth)  # RETURN
    return clip_ring(target, p)


def advance(c: Controller, touching: jax.Array, misaligned: jax.Array, closure: jax.Array, fingers: jax.Array,
            target: jax.Array, clipped: jax.Array, theta: jax.Array, p: Params):
    """Mode changes after a physics step (legs end at their set-points ``target``; a misaligned approach or
    return blocks), θ_ref ramp (at most to the goal angle; rotation stops at the goal, at a workspace limit and
    when force closure is lost); also which agents just finished a relocation (bool[4])."""
    m = c.mode
    near = jnp.linalg.norm(fingers - target, axis=1) < 0.005
    relocated = (m == RETURN) & touching & ~misaligned
    mode = jnp.select([misaligned, (m == APPROACH) & touching, relocated, (m == HOLD) & ~touching,
                       (m == RETRACT) & near, (m == LEAVE) & ~touching & near, (m == MOVE) & near],
                      [BLOCKED, HOLD, HOLD, APPROACH, HOME, MOVE, RETURN], m)
    slot = jnp.where((m == LEAVE) & (mode == MOVE), 1 - c.slot, c.slot)
    rotating = c.rotating & closure & ~jnp.any(clipped & (mode == HOLD)) & (theta < p.goal_angle)
    ramp = jnp.minimum(jnp.minimum(c.theta_ref + p.rotate_rate * p.timestep, theta + p.max_lead), p.goal_angle)
    return Controller(mode=mode.astype(jnp.int32), slot=slot.astype(jnp.int32),
                      theta_ref=jnp.where(rotating, jnp.maximum(ramp, c.theta_ref), c.theta_ref),
                      rotating=rotating, adjust=jnp.maximum(c.adjust - 1, 0)), relocated
