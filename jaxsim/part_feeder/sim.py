"""The part feeder's physics with its controllers, detectors and failure levels (MJX through Brax's
``PipelineEnv``).

``step(state, cmd)`` starts the controller of physics command ``cmd`` (:func:`command_id`, 0: none), steps the
physics toward the fences' set-points with the belt pulling the part, and reports this step's detected events
(``detected``, bool over :func:`channels`) and the rising edges of the failure levels (``failed``, over
:data:`KINDS`).

Controllers (one per fence, on its set-point φ*_k): ``extend`` ramps φ* to π/2 at ``extend_speed``,
``retract`` sets it to 0 at once (the servo swings the paddle away at its torque limit, faster than the belt
can follow: the part passes as it is), ``sweep`` ramps it to 0 at
``sweep_speed`` · max(sin φ*, ``sweep_floor``) (slowing as the paddle comes round, so that the belt keeps the
part pressed on it: v_b sin φ ≥ r φ̇ at the part's distance r from the hinge). The belt's pull is constant.

Detectors (levels with hysteresis; an event is an edge), from the part's pose (x, y, θ) and velocity:
``arrive`` (x > 0), ``reach_k`` (x > x_k − ``reach_margin``), ``passed_k`` (x > x_k + ``fence_length`` +
``pass_margin``: clear of the region fence k sweeps), each latched; ``contact_k``/``lost_k`` (the
part–paddle distance, :func:`paddle_distance`, below ``contact_dist`` / above ``lost_dist``);
``oriented_k``/``misoriented_k`` (touching fence k and settled, |v| < ``settle_speed`` and |ω| <
``settle_spin``, with θ within ``orient_tol`` of 0 / of π/2 (mod π); the level stays while it touches and θ
stays within ``orient_keep``).

Failures (:data:`KINDS`), from the part's state alone: ``jam`` (the part on the belt, arrived and not yet
passed the last fence, stalled, |v| < ``stall_speed`` and |ω| < ``stall_spin``, for ``jam_steps`` env-steps)
and ``ejected`` (its centre off the belt, |y| > ``belt_width``/2).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import PipelineEnv

from jaxsim.part_feeder import model
from jaxsim.part_feeder.model import EXTENDED, Params

KINDS: tuple[str, ...] = ("jam", "ejected")
COMMANDS: tuple[str, ...] = ("extend", "retract", "sweep")
"""Per fence k (1 … N): command 1 + 3 (k − 1) + j."""
RETRACT, EXTEND, SWEEP = range(3)
"""Controller modes."""
SWEEP_FLOOR = 0.3
"""The least of sin φ* in the sweep's rate (the sweep ends in finite time)."""


def command_id(p: Params, name: str) -> int:
    """The physics command of DES event ``name`` (``extend_2``, …; 0: none, as for detections)."""
    kind, _, k = name.rpartition("_")
    if kind in COMMANDS and k.isdigit() and 1 <= int(k) <= p.fences:
        return 1 + len(COMMANDS) * (int(k) - 1) + COMMANDS.index(kind)
    return 0


def channels(p: Params) -> tuple[str, ...]:
    """The detection channels, in the order they are applied."""
    ids = range(1, p.fences + 1)
    return (("arrive",) + tuple(f"reach_{k}" for k in ids) + tuple(f"contact_{k}" for k in ids)
            + tuple(f"oriented_{k}" for k in ids) + tuple(f"misoriented_{k}" for k in ids)
            + tuple(f"lost_{k}" for k in ids) + tuple(f"passed_{k}" for k in ids))


def partners(p: Params) -> np.ndarray:
    """partner[k]: the channel that undoes channel k (contact ↔ lost), −1 for none."""
    ch = channels(p)
    out = np.full(len(ch), -1, np.int32)
    for k in range(1, p.fences + 1):
        a, b = ch.index(f"contact_{k}"), ch.index(f"lost_{k}")
        out[a], out[b] = b, a
    return out


def wrap_pi(theta: jax.Array) -> jax.Array:
    """θ mod π in [−π/2, π/2): the orientation error of a part whose target is θ ≡ 0 (mod π)."""
    return (theta + jnp.pi / 2) % jnp.pi - jnp.pi / 2


def _point_segment(pt: jax.Array, a: jax.Array, b: jax.Array) -> jax.Array:
    ab = b - a
    t = jnp.clip(jnp.dot(pt - a, ab) / jnp.dot(ab, ab), 0.0, 1.0)
    return jnp.linalg.norm(pt - (a + t * ab))


def paddle_distance(pose: jax.Array, phi: jax.Array, p: Params) -> jax.Array:
    """float[N]: the gap between the part (a 2a × 2b rectangle at ``pose`` = (x, y, θ)) and each paddle (a
    capsule of radius r from its hinge along (cos φ_k, sin φ_k)): min over the rectangle's corners to the segment
    and the segment's ends to the rectangle, less r (0 where they overlap; exact while neither pierces the
    other)."""
    c, th = pose[:2], pose[2]
    rot = jnp.array([[jnp.cos(th), -jnp.sin(th)], [jnp.sin(th), jnp.cos(th)]])
    half = jnp.array([p.half_length, p.half_width])
    corners = c + (jnp.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * half) @ rot.T
    hinge = jnp.stack([jnp.asarray(p.fence_x), jnp.full(p.fences, p.hinge_y)], axis=1)
    tip = hinge + p.fence_length * jnp.stack([jnp.cos(phi), jnp.sin(phi)], axis=1)

    def one(h, t):
        to_seg = jax.vmap(lambda q: _point_segment(q, h, t))(corners)
        ends = (jnp.stack([h, t]) - c) @ rot                      # the ends in the part's frame
        to_rect = jnp.linalg.norm(jnp.maximum(jnp.abs(ends) - half, 0.0), axis=1)
        return jnp.minimum(jnp.min(to_seg), jnp.min(to_rect))

    return jnp.maximum(jax.vmap(one)(hinge, tip) - p.fence_radius, 0.0)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class State:
    """Physics, controllers and detection levels, and this step's events and failures."""

    pipeline_state: object
    mode: jax.Array        # int32[N]: controller mode
    setpoint: jax.Array    # float[N]: φ*_k
    arrived: jax.Array     # bool
    reached: jax.Array     # bool[N]
    passed: jax.Array      # bool[N]
    touching: jax.Array    # bool[N]
    oriented: jax.Array    # bool[N]
    misoriented: jax.Array  # bool[N]
    gap: jax.Array         # float[N]: part–paddle distances
    stalled: jax.Array     # int32: env-steps the part has been stalled on the belt
    failing: jax.Array     # bool[len(KINDS)]
    detected: jax.Array    # bool[len(channels)]
    failed: jax.Array      # bool[len(KINDS)]: rising edges of ``failing``


class FeederSim(PipelineEnv):
    """A belt carrying a part past N fences (module docstring)."""

    def __init__(self, params: Params = Params(), n_frames: int = 1):
        super().__init__(model.load_system(params), backend="mjx", n_frames=n_frames)
        self.params = params
        self.channels = channels(params)

    def reset(self, rng: jax.Array) -> State:
        p = self.params
        k1, k2, k3 = jax.random.split(rng, 3)
        x = jax.random.uniform(k1, (), minval=p.start_min, maxval=p.start_max)
        y = jax.random.uniform(k2, (), minval=-p.offset_max, maxval=p.offset_max)
        theta = jax.random.uniform(k3, (), maxval=jnp.pi)
        q = jnp.concatenate([jnp.stack([x, y, theta]), jnp.zeros(p.fences)])
        return self.initial(self.pipeline_init(q, jnp.zeros_like(q), ctrl=self.controls(jnp.zeros(p.fences))))

    def controls(self, setpoint: jax.Array) -> jax.Array:
        """The actuators' controls: the fences' set-points, then the belt's pull c v_b."""
        p = self.params
        return jnp.append(setpoint, p.traction * p.belt_speed)

    def initial(self, ps) -> State:
        """The episode's first state at pipeline state ``ps`` (every fence retracted, nothing detected)."""
        n = self.params.fences
        no = jnp.zeros(n, bool)
        none = jnp.zeros(len(KINDS), bool)
        return State(pipeline_state=ps, mode=jnp.zeros(n, jnp.int32), setpoint=ps.q[3:], arrived=jnp.array(False),
                     reached=no, passed=no, touching=no, oriented=no, misoriented=no,
                     gap=paddle_distance(ps.q[:3], ps.q[3:], self.params), stalled=jnp.int32(0), failing=none,
                     detected=jnp.zeros(len(self.channels), bool), failed=none)

    def command(self, state: State, cmd: jax.Array) -> State:
        """The controllers after physics command ``cmd`` (module docstring)."""
        fence, kind = (cmd - 1) // len(COMMANDS), (cmd - 1) % len(COMMANDS)
        mode = jnp.select([kind == 0, kind == 1, kind == 2], [EXTEND, RETRACT, SWEEP])
        mode = jnp.where(cmd >= 1, state.mode.at[fence].set(mode), state.mode)
        return dataclasses.replace(state, mode=mode)

    def step(self, state: State, cmd: jax.Array) -> State:
        p = self.params
        state = self.command(state, cmd)
        dt = self.dt
        sp = state.setpoint
        sweep = jnp.maximum(sp - p.sweep_speed * dt * jnp.maximum(jnp.sin(sp), SWEEP_FLOOR), 0.0)
        setpoint = jnp.select([state.mode == EXTEND, state.mode == SWEEP],
                              [jnp.minimum(sp + p.extend_speed * dt, EXTENDED), sweep],
                              jnp.zeros_like(sp))
        ps = self.pipeline_step(state.pipeline_state, self.controls(setpoint))
        q, qd = ps.q, ps.qd
        x, y = q[0], q[1]
        xs = jnp.asarray(p.fence_x)
        arrived = state.arrived | (x > 0)
        reached = state.reached | (x > xs - p.reach_margin)
        passed = state.passed | (x > xs + p.fence_length + p.pass_margin)
        gap = paddle_distance(q[:3], q[3:], p)
        touching = jnp.where(state.touching, gap < p.lost_dist, gap < p.contact_dist)
        speed, spin = jnp.linalg.norm(qd[:2]), jnp.abs(qd[2])
        settled = (speed < p.settle_speed) & (spin < p.settle_spin)
        err = jnp.abs(wrap_pi(q[2]))
        level = lambda was, e: touching & jnp.where(was, e < p.orient_keep, settled & (e < p.orient_tol))  # noqa
        oriented = level(state.oriented, err)
        misoriented = level(state.misoriented, jnp.abs(err - jnp.pi / 2))
        on_belt = arrived & ~passed[-1]
        stall = on_belt & (speed < p.stall_speed) & (spin < p.stall_spin)
        stalled = jnp.where(stall, state.stalled + 1, 0)
        failing = jnp.stack([state.failing[0] | (stalled >= p.jam_steps),
                             state.failing[1] | (jnp.abs(y) > p.belt_width / 2)])
        up = lambda a, b: b & ~a  # noqa: E731
        detected = jnp.concatenate([
            up(state.arrived, arrived)[None], up(state.reached, reached), up(state.touching, touching),
            up(state.oriented, oriented), up(state.misoriented, misoriented), up(touching, state.touching),
            up(state.passed, passed)])
        return State(pipeline_state=ps, mode=state.mode, setpoint=setpoint, arrived=arrived, reached=reached,
                     passed=passed, touching=touching, oriented=oriented, misoriented=misoriented, gap=gap,
                     stalled=stalled, failing=failing, detected=detected, failed=failing & ~state.failing)
