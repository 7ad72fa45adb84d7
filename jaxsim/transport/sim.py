"""The transport's physics with its controllers, detectors and failure levels (MJX through Brax's
``PipelineEnv``).

``step(state, cmd)`` starts the controller of physics command ``cmd`` (:func:`command_id`, 0: none), steps the
physics toward the robots' velocity set-points and reports this step's detected events (``detected``, bool over
:func:`channels`) and the rising edges of the failure levels (``failed``, over :data:`KINDS`).

Floor. The drag on the object, −c v_P at its friction centre P (velocity v_P) and −c_r ω about it, is applied
as an external wrench each step (``xfrc_applied``).

Controllers. Robot j drives toward the waypoint ``wp_j`` of its route (:mod:`jaxsim.transport.model`) with
velocity v = d · min(``gain``, ``speed`` / |d|), d the waypoint less its centre. While the team moves (u > 0),
the slots are a formation across the path (at the object's x, each in its lane: the object with heading 0 on
its path): a tilted face is turned back, and the contacts' friction holds the object on the path. ``dock_j``
(mode DOCK) goes on along the route, a waypoint passed within ``reach``, to the slot (its set-point
``approach`` inside the face until it touches, then on the face, with the position gain ``hold_gain``);
``undock_j`` (mode HOME) turns back along it to its safe stop (the staging point when it was in its lane,
waypoint ≥ staging; else the depot) and halts there. ``push`` sets the team pushing: the team's speed u ramps
(``push_accel``) toward min(``push_speed``, ``goal_gain`` (goal − x)), and every robot docking at its slot adds
u along x and holds its set-point ``press`` · u / ``push_speed`` inside the face. ``stop`` ends the push, u
ramping down at ``stop_decel`` (the pushers stay on the decelerating object in their formation), and halts
every robot that does not touch the object (mode IDLE: zero velocity); a halted robot that touches the object
at its slot is docking again.

Detectors (levels with hysteresis; an event is an edge): ``contact_j``/``lost_j`` (robot–face distance below
``contact_dist`` / above ``lost_dist``), ``home_j`` (the robot reached its safe stop), ``halted`` (after a stop
of the push, once u = 0 and the object is at rest: below ``rest_speed`` and ``rest_spin``), ``near``/``clear``
(the smallest gap between two disks below ``near_gap`` / every gap above ``clear_gap``), ``slip``/``aligned`` (the
object turned from the push heading by more than ``slip_angle`` / less than ``aligned_angle``),
``at_goal``/``left_goal`` (the object within ``goal_tol`` of the goal along the path, ``goal_lateral`` across
it and ``goal_angle`` of its heading / beyond ``goal_leave`` along it or ``goal_lateral`` across it).

Failures (:data:`KINDS`), from the physical state alone: ``lost`` (the object turned by more than
``lost_angle`` or more than ``lost_offset`` off its path, the line y = 0) and ``collision`` (two disks
overlapping: their centres closer than 2r).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import PipelineEnv

from jaxsim.transport import model
from jaxsim.transport.model import DEPOT, SLOT, STAGING, Params

KINDS: tuple[str, ...] = ("lost", "collision")
COMMANDS: tuple[str, ...] = ("dock", "undock")
"""Per robot (command 1 + 2 j + k, j 0-based); ``push`` and ``stop`` are the last two."""
IDLE, DOCK, HOME = range(3)
"""Controller modes."""


def command_id(p: Params, name: str) -> int:
    """The physics command of DES event ``name`` (``dock_3``, ``push``, …; 0: none, as for detections)."""
    if name in ("push", "stop"):
        return 1 + len(COMMANDS) * p.robots + ("push", "stop").index(name)
    kind, _, i = name.rpartition("_")
    if kind in COMMANDS and i.isdigit() and 1 <= int(i) <= p.robots:
        return 1 + len(COMMANDS) * (int(i) - 1) + COMMANDS.index(kind)
    return 0


def channels(p: Params) -> tuple[str, ...]:
    """The detection channels, in the order they are applied."""
    ids = range(1, p.robots + 1)
    return (tuple(f"contact_{i}" for i in ids) + tuple(f"lost_{i}" for i in ids) + tuple(f"home_{i}" for i in ids)
            + ("halted", "near", "clear", "slip", "aligned", "at_goal", "left_goal"))


def partners(p: Params) -> np.ndarray:
    """partner[k]: the channel that undoes channel k (contact ↔ lost, near ↔ clear, …), −1 for none."""
    ch = channels(p)
    out = np.full(len(ch), -1, np.int32)
    pairs = [(f"contact_{i}", f"lost_{i}") for i in range(1, p.robots + 1)]
    pairs += [("near", "clear"), ("slip", "aligned"), ("at_goal", "left_goal")]
    for a, b in pairs:
        out[ch.index(a)], out[ch.index(b)] = ch.index(b), ch.index(a)
    return out


def to_world(pose: jax.Array, local: jax.Array) -> jax.Array:
    """Points ``local`` (float[..., 2], object frame) in the world, the object at ``pose`` = (x, y, θ)."""
    c, s = jnp.cos(pose[2]), jnp.sin(pose[2])
    return pose[:2] + jnp.stack([c * local[..., 0] - s * local[..., 1], s * local[..., 0] + c * local[..., 1]], -1)


def face_distance(pose: jax.Array, centres: jax.Array, p: Params) -> jax.Array:
    """float[N]: each disk's signed distance to the box (the centre's signed distance to the rectangle
    [−a_x, a_x] × [−a_y, a_y] in the object frame, less r)."""
    c, s = jnp.cos(pose[2]), jnp.sin(pose[2])
    d = centres - pose[:2]
    local = jnp.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)
    q = jnp.abs(local) - jnp.array([p.half_depth, p.half_width])
    out = jnp.sqrt(jnp.maximum(jnp.sum(jnp.maximum(q, 0.0) ** 2, axis=1), 1e-30))
    return jnp.where(jnp.any(q > 0, axis=1), out, jnp.max(q, axis=1)) - p.radius


def smallest_gap(centres: jax.Array, p: Params) -> jax.Array:
    """The smallest gap between two disks (m; negative: overlapping)."""
    d = jnp.linalg.norm(centres[:, None, :] - centres[None, :, :] + 0.0, axis=-1)
    d = jnp.where(jnp.eye(centres.shape[0], dtype=bool), jnp.inf, d)
    return jnp.min(d) - 2 * p.radius


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class State:
    """Physics, controllers and detection levels, and this step's events and failures."""

    pipeline_state: object
    depot: jax.Array       # float[N, 2]: the episode's depots (world)
    centre: jax.Array      # float: the friction centre's e (m, object frame y)
    mode: jax.Array        # int32[N]: IDLE, DOCK, HOME
    wp: jax.Array          # int32[N]: the waypoint a robot heads for (0 … 4)
    safe: jax.Array        # int32[N]: a returning robot's safe stop (DEPOT or STAGING)
    pushing: jax.Array     # bool: the team pushes
    u: jax.Array           # float: the team's speed (m/s)
    braking: jax.Array     # bool: stopped, not yet halted
    touching: jax.Array    # bool[N]
    near: jax.Array        # bool
    slipping: jax.Array    # bool
    at_goal: jax.Array     # bool
    gap: jax.Array         # float: the smallest gap between two disks (m)
    failing: jax.Array     # bool[len(KINDS)]
    detected: jax.Array    # bool[len(channels)]
    failed: jax.Array      # bool[len(KINDS)]: rising edges of ``failing``


class TransportSim(PipelineEnv):
    """N robots dock on a box and push it to a goal (module docstring)."""

    def __init__(self, params: Params = Params(), n_frames: int = 1):
        import mujoco

        super().__init__(model.load_system(params), backend="mjx", n_frames=n_frames)
        self.params = params
        self.body = mujoco.mj_name2id(self.sys.mj_model, mujoco.mjtObj.mjOBJ_BODY, "object")
        self.channels = channels(params)
        p = params
        lanes = jnp.asarray(p.lanes)
        back = -(p.half_depth + p.radius)
        self.local = jnp.stack([                                  # float[N, 3, 2]: pre-stage, staging, slot
            jnp.stack([jnp.full_like(lanes, back - p.staging - p.pre_stage), lanes], -1),
            jnp.stack([jnp.full_like(lanes, back - p.staging), lanes], -1),
            jnp.stack([jnp.full_like(lanes, back), lanes], -1)], axis=1)

    def centres(self, q: jax.Array) -> jax.Array:
        """float[N, 2]: the disks' centres (world)."""
        return q[3:].reshape(-1, 2)

    def waypoints(self, pose: jax.Array, depot: jax.Array, press: jax.Array, pushing: jax.Array) -> jax.Array:
        """float[N, 5, 2]: every robot's route (world), each slot ``press`` (m, float[N]) inside the face; while
        ``pushing`` the slots are the team's formation: across the path at the object's x, in their lanes."""
        lane_out = depot + jnp.array([self.params.lane_out, 0.0])
        local = self.local.at[:, 2, 0].add(press)
        staged = to_world(pose, local[:, :2])
        slot = to_world(pose * jnp.where(pushing, jnp.array([1.0, 0.0, 0.0]), 1.0), local[:, 2])
        return jnp.concatenate([depot[:, None], lane_out[:, None], staged, slot[:, None]], axis=1)

    def reset(self, rng: jax.Array) -> State:
        p = self.params
        k1, k2, k3, k4 = jax.random.split(rng, 4)
        xy = jax.random.uniform(k1, (2,), minval=-p.offset_max, maxval=p.offset_max)
        theta = jax.random.uniform(k2, (), minval=-p.angle_max, maxval=p.angle_max)
        pairs = p.robots // 2
        swap = jax.random.bernoulli(k3, 0.5, (pairs,))
        lane = jnp.arange(p.robots)
        partner = jnp.where(lane % 2 == 0, lane + 1, lane - 1)
        swapped = jnp.concatenate([jnp.repeat(swap, 2), jnp.zeros(p.robots - 2 * pairs, bool)])
        lane = jnp.where(swapped & (partner < p.robots), partner, lane)
        depot = jnp.stack([jnp.full(p.robots, p.depot_x), jnp.asarray(p.lanes)[lane]], -1)
        q = jnp.concatenate([xy, theta[None], depot.reshape(-1)])
        ps = self.pipeline_init(q, jnp.zeros_like(q), ctrl=jnp.zeros(2 * p.robots))
        return self.initial(ps, depot, jax.random.uniform(k4, (), minval=-p.max_offset, maxval=p.max_offset))

    def initial(self, ps, depot: jax.Array, centre: jax.Array) -> State:
        """The episode's first state at pipeline state ``ps`` (every robot idle at its depot ``depot``; the
        friction centre at ``centre``)."""
        n = self.params.robots
        none = jnp.zeros(len(KINDS), bool)
        return State(pipeline_state=ps, depot=depot, centre=centre, mode=jnp.zeros(n, jnp.int32),
                     wp=jnp.zeros(n, jnp.int32), safe=jnp.zeros(n, jnp.int32), pushing=jnp.array(False),
                     u=jnp.zeros(()), braking=jnp.array(False), touching=jnp.zeros(n, bool),
                     near=jnp.array(False), slipping=jnp.array(False), at_goal=jnp.array(False),
                     gap=smallest_gap(self.centres(ps.q), self.params), failing=none,
                     detected=jnp.zeros(len(self.channels), bool), failed=none)

    def command(self, state: State, cmd: jax.Array) -> State:
        """The controllers after physics command ``cmd`` (module docstring)."""
        p = self.params
        j, kind = (cmd - 1) // len(COMMANDS), (cmd - 1) % len(COMMANDS)
        is_robot = (cmd >= 1) & (cmd < command_id(p, "push"))
        one = is_robot & (jnp.arange(p.robots) == j)
        dock, undock = one & (kind == 0), one & (kind == 1)
        turn = undock & (state.mode != HOME)          # turn back along the route, once
        in_lane = state.wp >= STAGING
        safe = jnp.where(turn, jnp.where(in_lane, STAGING, DEPOT), state.safe)
        wp = jnp.where(turn, jnp.where(in_lane, STAGING, jnp.maximum(state.wp - 1, DEPOT)), state.wp)
        mode = jnp.where(dock, DOCK, jnp.where(undock, HOME, state.mode))
        stop = cmd == command_id(p, "stop")
        mode = jnp.where(stop & ~state.touching, IDLE, mode)
        push = cmd == command_id(p, "push")
        pushing = jnp.where(push, True, jnp.where(stop, False, state.pushing))
        braking = ~push & (state.braking | (stop & state.pushing))
        return dataclasses.replace(state, mode=mode, wp=wp, safe=safe, pushing=pushing, braking=braking)

    def resting(self, qd: jax.Array) -> jax.Array:
        """The object at rest (joint velocities ``qd``)."""
        p = self.params
        return (jnp.linalg.norm(qd[:2]) < p.rest_speed) & (jnp.abs(qd[2]) < p.rest_spin)

    def drag(self, pose: jax.Array, vel: jax.Array, centre: jax.Array) -> jax.Array:
        """float[6]: the floor's wrench on the object (force, torque about its centre; module docstring)."""
        p = self.params
        r = to_world(jnp.array([0.0, 0.0, pose[2]]), jnp.array([0.0, centre]))
        v = vel[:2] + vel[2] * jnp.array([-r[1], r[0]])
        f = -p.drag * v
        tau = r[0] * f[1] - r[1] * f[0] - p.rot_drag * vel[2]
        return jnp.array([f[0], f[1], 0.0, 0.0, 0.0, tau])

    def step(self, state: State, cmd: jax.Array) -> State:
        p = self.params
        state = self.command(state, cmd)
        ps = state.pipeline_state
        pose, pos = ps.q[:3], self.centres(ps.q)
        want = jnp.where(state.pushing, jnp.clip(p.goal_gain * (p.goal_distance - pose[0]), 0.0, p.push_speed), 0.0)
        dt = self.dt
        u = jnp.clip(want, state.u - p.stop_decel * dt, state.u + p.push_accel * dt)
        formation = u > 0
        press = jnp.where(state.touching, p.press * u / p.push_speed, p.approach)
        route = self.waypoints(pose, state.depot, press, formation)
        target = jnp.take_along_axis(route, state.wp[:, None, None], axis=1)[:, 0]
        d = target - pos
        dist = jnp.linalg.norm(d, axis=1)
        pusher = (state.mode == DOCK) & (state.wp == SLOT)
        gain = jnp.where(pusher & state.touching, p.hold_gain, p.gain)
        v = d * jnp.minimum(gain, p.speed / jnp.maximum(dist, 1e-9))[:, None]
        v = v + jnp.where(pusher, u, 0.0)[:, None] * jnp.array([1.0, 0.0])
        v = jnp.where((state.mode == IDLE)[:, None], 0.0, v)
        wrench = jnp.zeros_like(ps.xfrc_applied).at[self.body].set(self.drag(pose, ps.qd[:3], state.centre))
        ps = self.pipeline_step(ps.replace(xfrc_applied=wrench), v.reshape(-1))
        q = ps.q
        pose, pos = q[:3], self.centres(q)
        route = self.waypoints(pose, state.depot, jnp.zeros(p.robots), formation)
        dist = jnp.linalg.norm(jnp.take_along_axis(route, state.wp[:, None, None], axis=1)[:, 0] - pos, axis=1)
        at_safe = (state.mode == HOME) & (state.wp == state.safe) & (dist < p.settle)
        forward = (state.mode == DOCK) & (state.wp < SLOT)
        passed = (forward | ((state.mode == HOME) & (state.wp > state.safe))) & (dist < p.reach)
        wp = jnp.where(passed, jnp.where(forward, state.wp + 1, state.wp - 1), state.wp)
        gap_face = face_distance(pose, pos, p)
        touching = jnp.where(state.touching, gap_face < p.lost_dist, gap_face < p.contact_dist)
        mode = jnp.where(at_safe, IDLE, state.mode)
        mode = jnp.where((mode == IDLE) & touching & (wp == SLOT), DOCK, mode)   # halted at its slot: docked
        gap = smallest_gap(pos, p)
        near = jnp.where(state.near, gap < p.clear_gap, gap < p.near_gap)
        turned = jnp.abs(pose[2])
        slipping = jnp.where(state.slipping, turned > p.aligned_angle, turned > p.slip_angle)
        off, side = jnp.abs(pose[0] - p.goal_distance), jnp.abs(pose[1])
        at_goal = jnp.where(state.at_goal, (off < p.goal_leave) & (side < p.goal_lateral),
                            (off < p.goal_tol) & (side < p.goal_lateral) & (turned < p.goal_angle))
        failing = jnp.stack([(turned > p.lost_angle) | (jnp.abs(pose[1]) > p.lost_offset), gap < 0.0])
        halted = state.braking & (u == 0) & self.resting(ps.qd)
        up = lambda a, b: b & ~a  # noqa: E731
        detected = jnp.concatenate([
            up(state.touching, touching), up(touching, state.touching), at_safe,
            jnp.stack([halted, up(state.near, near), up(near, state.near),
                       up(state.slipping, slipping),
                       up(slipping, state.slipping), up(state.at_goal, at_goal), up(at_goal, state.at_goal)])])
        return State(pipeline_state=ps, depot=state.depot, centre=state.centre, mode=mode, wp=wp, safe=state.safe,
                     pushing=state.pushing, u=u, braking=state.braking & ~halted, touching=touching, near=near,
                     slipping=slipping, at_goal=at_goal,
                     gap=gap, failing=failing, detected=detected, failed=failing & ~state.failing)
