"""Low-level controllers behind the controllable commands: finger position set-points from a per-agent mode.

Commands (:func:`commands`, named as the events of :mod:`symsup.examples.manipulation`): approach_i, retract_i,
relocate_i, realign_i, adjust_grasp, rotate. Modes of agent i: HOME (free, at its home position), APPROACH
(towards its slot until contact; also after a held contact is lost), HOLD (grasping its slot, set-point
``grip_depth`` inside the surface), RETRACT (back home), relocation's legs LEAVE (lift off to ``clearance``),
MOVE (to the other slot at clearance; the slot switches as MOVE starts) and RETURN (onto the new slot until
contact), and BLOCKED (misaligned: waits at clearance until realign_i picks the better-aligned slot and approaches
again, or retract_i).

Holding fingers grip their slots on the object posed at the grasp reference (x₀, y₀ + h, θ_ref): (x₀, y₀) the
object's position at rest on its pegs, h the lift. Each ``rotate`` command advances the reference by one step —
first the lift, at ``lift_rate`` up to ``lift_height``, then the turn towards the goal orientation θ*:
θ_ref moves at ``turn_gain`` · (θ* − θ), at most ``rotate_rate``, and stays within ``max_lead`` of the object
(an integral action on the object's orientation: a loaded grasp holds the object off its reference, so a
reference stopped at θ* left it 0.05–0.1 rad past the goal) — and only that step: a turn goes on while rotate is
issued, and stops where it stops being issued (the supervisor's ROTATE_FC: only in force closure). No controller
stops anything by itself. ``adjust_grasp`` resets θ_ref to the object's orientation (no tangential load) and
squeezes 1.5× for ``adjust_steps`` so the contact forces come back inside the friction cones. Set-points are
clipped to each agent's workspace ring.
"""
from __future__ import annotations

import dataclasses
from functools import cache

import jax
import jax.numpy as jnp

from jaxsim.manipulation import model
from jaxsim.manipulation.model import Params

HOME, APPROACH, HOLD, RETRACT, LEAVE, MOVE, RETURN, BLOCKED = range(8)

_KINDS = ("approach", "retract", "relocate", "realign")


@cache
def commands(n: int) -> tuple[str, ...]:
    """Physics command ids of the N-agent scene (agents numbered 1..N as in the seed); 0 is no command."""
    return ("none",) + tuple(f"{k}_{i}" for k in _KINDS for i in range(1, n + 1)) + ("adjust_grasp", "rotate")


def command_id(n: int, name: str) -> int:
    """The id of command ``name`` in :func:`commands` (0: no such command)."""
    names = commands(n)
    return names.index(name) if name in names else 0


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Controller:
    """mode, slot: int32[N]; rest: the object's rest position (x₀, y₀); lift h; theta_ref; adjust: steps left."""

    mode: jax.Array
    slot: jax.Array
    rest: jax.Array
    lift: jax.Array
    theta_ref: jax.Array
    adjust: jax.Array


def initial_slots(n: int) -> jax.Array:
    """Alternate slots, so that agents on opposite faces start at opposite offsets (no net torque)."""
    return jnp.arange(n, dtype=jnp.int32) % 2


def init(obj: jax.Array, n: int) -> Controller:
    """The controllers at the start of an episode, the object at rest at pose ``obj``."""
    return Controller(mode=jnp.zeros(n, jnp.int32), slot=initial_slots(n), rest=jnp.asarray(obj[:2]),
                      lift=jnp.zeros(()), theta_ref=jnp.asarray(obj[2]), adjust=jnp.array(0, jnp.int32))


def reference(c: Controller) -> jax.Array:
    """The grasp reference pose (x₀, y₀ + h, θ_ref)."""
    return jnp.stack([c.rest[0], c.rest[1] + c.lift, c.theta_ref])


def command(c: Controller, cmd: jax.Array, obj: jax.Array, p: Params) -> Controller:
    """Start the controller of physics command ``cmd`` (0: none) with the object at pose ``obj``."""
    n = p.agents
    agent = (cmd - 1) % n
    mine = jnp.arange(n) == agent
    kind = jnp.where(cmd == 0, 0, (cmd - 1) // n + 1)  # 1..4 as _KINDS, 5: adjust_grasp or rotate
    new_mode = jnp.select([kind == 1, kind == 2, kind == 3, kind == 4], [APPROACH, RETRACT, LEAVE, APPROACH], -1)
    mode = jnp.where(mine & (new_mode >= 0), new_mode, c.mode)
    better = jnp.where(misalignment(obj, 1 - c.slot, p) < misalignment(obj, c.slot, p), 1 - c.slot, c.slot)
    slot = jnp.where(mine & (kind == 4), better, c.slot)
    is_adjust, is_rotate = cmd == command_id(n, "adjust_grasp"), cmd == command_id(n, "rotate")
    lifted = c.lift >= p.lift_height
    lift = jnp.where(is_rotate, jnp.minimum(c.lift + p.lift_rate * p.timestep, p.lift_height), c.lift)
    step = jnp.clip(p.turn_gain * (p.goal_angle - obj[2]), -p.rotate_rate, p.rotate_rate) * p.timestep
    turn = jnp.clip(c.theta_ref + step, obj[2] - p.max_lead, obj[2] + p.max_lead)
    theta_ref = jnp.where(is_rotate & lifted, turn, c.theta_ref)
    return Controller(mode=mode.astype(jnp.int32), slot=slot.astype(jnp.int32), rest=c.rest, lift=lift,
                      theta_ref=jnp.where(is_adjust, obj[2], theta_ref),
                      adjust=jnp.where(is_adjust, p.adjust_steps, c.adjust).astype(jnp.int32))


def misalignment(obj: jax.Array, slot: jax.Array, p: Params) -> jax.Array:
    """Angle between agent i's push direction (b_i → its slot) and the inward normal there: float[N]."""
    pos, n = slot_world(obj, slot, p)
    push = pos - jnp.asarray(model.bases(p))
    push = push / jnp.maximum(jnp.linalg.norm(push, axis=1, keepdims=True), 1e-9)
    return jnp.arccos(jnp.clip(jnp.sum(push * -n, axis=1), -1.0, 1.0))


def rot(theta: jax.Array) -> jax.Array:
    c, s = jnp.cos(theta), jnp.sin(theta)
    return jnp.array([[c, -s], [s, c]])


def slot_world(pose: jax.Array, slot: jax.Array, p: Params):
    """World position and outward normal of each agent's slot, object at ``pose`` (x, y, θ): float[N, 2] ×2."""
    r = rot(pose[2])
    local = jnp.asarray(model.slots(p))[jnp.arange(p.agents), slot]
    return pose[:2] + local @ r.T, jnp.asarray(model.face_normals(p)) @ r.T


def clip_ring(target: jax.Array, p: Params):
    """Set-points clipped to r_min ≤ ‖r − b_i‖ ≤ r_max; also whether each desired set-point was outside."""
    b = jnp.asarray(model.bases(p))
    d = target - b
    r = jnp.linalg.norm(d, axis=1, keepdims=True)
    rc = jnp.clip(r, p.r_min, p.r_max)
    return b + d * rc / jnp.maximum(r, 1e-9), (jnp.abs(r - rc) > 1e-3)[:, 0]


def setpoints(c: Controller, obj: jax.Array, p: Params):
    """Finger set-points float[N, 2] and the workspace flags bool[N] for the current modes."""
    pos, n = slot_world(reference(c), c.slot, p)
    pos0, n0 = slot_world(obj, c.slot, p)
    hold = pos - n * p.grip_depth * jnp.where(c.adjust > 0, 1.5, 1.0)
    home = jnp.asarray(model.homes(p))
    m = c.mode[:, None]
    target = jnp.select(
        [m == HOME, m == APPROACH, m == HOLD, m == RETRACT, (m == LEAVE) | (m == MOVE) | (m == BLOCKED)],
        [home, pos0 - n0 * p.approach_depth, hold, home, pos0 + n0 * p.clearance],
        pos0 - n0 * p.approach_depth)  # RETURN
    return clip_ring(target, p)


def advance(c: Controller, touching: jax.Array, misaligned: jax.Array, fingers: jax.Array, target: jax.Array):
    """Mode changes after a physics step (legs end at their set-points ``target``; a misaligned approach or
    return blocks, as the plant model's misaligned_i says); also which agents just finished a relocation
    (bool[N])."""
    m = c.mode
    near = jnp.linalg.norm(fingers - target, axis=1) < 0.005
    relocated = (m == RETURN) & touching & ~misaligned
    mode = jnp.select([misaligned, (m == APPROACH) & touching, relocated, (m == HOLD) & ~touching,
                       (m == RETRACT) & near, (m == LEAVE) & ~touching & near, (m == MOVE) & near],
                      [BLOCKED, HOLD, HOLD, APPROACH, HOME, MOVE, RETURN], m)
    slot = jnp.where((m == LEAVE) & (mode == MOVE), 1 - c.slot, c.slot)
    return dataclasses.replace(c, mode=mode.astype(jnp.int32), slot=slot.astype(jnp.int32),
                               adjust=jnp.maximum(c.adjust - 1, 0)), relocated
