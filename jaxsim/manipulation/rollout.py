"""Closed-loop rollouts of the manipulation environment under a compiled supervisor: jitted, vmapped ``lax.scan``.

Each step of each environment: the policy picks a controllable event among those the closed loop enables
(supervised: plant-enabled ∧ Ψ; unsupervised: plant-enabled only; supervision is a traced flag, so one compiled
program serves both), the DES applies it, the physics runs its controller one step, the detections become
uncontrollable events applied in :data:`CHANNELS` order, and the metrics advance.

The policy (:func:`_policy`) is goal-directed: the first *wanted* event by priority (the task script: adjust,
realign, relocate, approach 1–4, rotate, retract after the goal) that the loop allows. When the loop forbids
every wanted event the plant enables (the supervisor holds it back), it follows the supervisor: among the allowed
commands, one on a shortest closed-loop path to a state where the first such event is allowed
(:mod:`jaxsim.des.paths`). With probability ε per step the random part instead issues, at rate ``rate``, a
uniformly random allowed command. Unsupervised, every plant-enabled event is allowed, so the same policy never
needs the supervisor's paths.

A detection the plant model forbids is a *model mismatch*: the DES refuses it (its state is unchanged). A later
detection that undoes a refused one (contact made ↔ broken, closure ↔ its loss) is dropped as a resynchronisation,
not counted again: each disagreement with the physics counts once. The batch is sharded over all JAX devices
(``shard_map``: no communication) and each device runs its share in chunks of at most ``chunk`` environments
(``lax.map`` over chunks, ``vmap`` inside).
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache, partial

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, PartitionSpec as P

from jaxsim import des
from jaxsim.des import paths
from jaxsim.manipulation import control
from jaxsim.manipulation.detect import CHANNELS
from jaxsim.manipulation.env import ManipulationEnv, State

CHUNK = 1024
"""Default environments per vmapped chunk (see :func:`run`)."""


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Bridge:
    """DES event ↔ physics: ``command[e]`` (0: none), ``event[k]`` for channel k (−1: not in the plant),
    ``want``/``want_comp``: the scripted policy's conditions (event e is wanted where
    ``want[e, j, q[want_comp[e, j]]]`` for j = 0, 1, 2), ``priority[e]`` (lower first), ``partner[k]``: the
    channel that undoes channel k (−1: none), ``commands``: the events with a physics command, ``guide``: the
    supervisor's closed-loop distances."""

    command: jax.Array
    event: jax.Array
    want: jax.Array
    want_comp: jax.Array
    priority: jax.Array
    partner: jax.Array
    commands: jax.Array
    guide: paths.Guide


def _partners() -> np.ndarray:
    pairs = [(f"contact_made_{i}", f"contact_break_{i}") for i in range(1, 5)] + [("force_closure",
                                                                                  "no_force_closure")]
    out = np.full(len(CHANNELS), -1, np.int32)
    for a, b in pairs:
        out[CHANNELS.index(a)], out[CHANNELS.index(b)] = CHANNELS.index(b), CHANNELS.index(a)
    return out


def make_bridge(comps: des.Components, tables: des.DESTables, cache_dir: str | None = None) -> Bridge:
    """Match the model's events to the physics' commands and detections, and its automata (location
    components: ``GRASP``, ``TASK``, ``AGENT_i``) to the scripted policy's conditions, by name; the guide is
    computed from ``tables`` (the closed loop of the supervisor the rollouts run under; kept in ``cache_dir``,
    see :func:`jaxsim.des.paths.guide`)."""
    names = list(comps.events)
    command = np.array([control.CMD.get(n, 0) for n in names], np.int32)
    event = np.array([names.index(c) if c in names else -1 for c in CHANNELS], np.int32)
    want = np.zeros((len(names), 3, comps.next.shape[1]), bool)
    want[:, 2] = True
    want_comp = np.zeros((len(names), 3), np.int32)
    order = ["adjust_grasp"] + [f"{k}_{i}" for k in ("realign", "relocate") for i in (4, 2, 3, 1)] \
        + [f"approach_{i}" for i in (1, 2, 3, 4)] + ["rotate"] + [f"retract_{i}" for i in (1, 2, 3, 4)]
    priority = np.full(len(names), len(order), np.int32)

    def cond(e: int, j: int, comp: str, states: set[str]) -> None:
        if comp not in comps.names:
            raise ValueError(f"the manipulation bridge needs the automaton {comp!r} as a DES component "
                             f"(components: {', '.join(comps.names)})")
        k = comps.names.index(comp)
        want_comp[e, j] = k
        want[e, j, :len(comps.locations[k])] = [s in states for s in comps.locations[k]]

    not_done = {"Idle", "Turning"}
    for rank, n in enumerate(order):
        if n not in names:
            continue
        e = names.index(n)
        priority[e] = rank
        kind, _, i = n.rpartition("_")
        if n == "adjust_grasp":
            cond(e, 0, "GRASP", {"Slip"}), cond(e, 1, "TASK", not_done)
        elif n == "rotate":
            cond(e, 0, "GRASP", {"Held"}), cond(e, 1, "TASK", not_done)
        else:
            state = {"realign": {"Misaligned"}, "relocate": {"Limit"}, "approach": {"Free"},
                     "retract": {"Contact", "Limit"}}[kind]
            cond(e, 0, f"AGENT_{i}", state), cond(e, 1, "TASK", {"Done"} if kind == "retract" else not_done)
            if kind == "relocate":  # one relocation at a time: the others keep holding
                cond(e, 2, "CONTACTS", {str(control.N_AGENTS)})
    commands = np.flatnonzero((command > 0) & np.asarray(comps.controllable)).astype(np.int32)
    return Bridge(*(jnp.asarray(x) for x in (command, event, want, want_comp, priority, _partners(), commands)),
                  guide=paths.guide(tables, comps.sizes, cache_dir=cache_dir))


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Metrics:
    """Per environment: task reached (orientation), violations, model mismatches (detections the DES refused:
    each disagreement once), detections (of plant events), resynchronised detections (dropped echoes of refused
    ones), blocked (ever, at the start of a step: nothing the
    loop allows and not marked), steps to done (−1 if never marked after reaching), commands issued (and how
    many followed the supervisor's paths), deepest finger-object penetration (m), final θ."""

    reached: jax.Array
    violations: jax.Array
    mismatches: jax.Array
    detections: jax.Array
    resynced: jax.Array
    blocked: jax.Array
    steps: jax.Array
    commands: jax.Array
    guided: jax.Array
    penetration: jax.Array
    theta: jax.Array


def _policy(key, allowed, plant_ok, bridge: Bridge, tables: des.DESTables, q, rotating, epsilon: float,
            rate: float):
    """The event to issue (−1: none) and whether it followed the supervisor's paths (module docstring)."""
    k1, k2, k3 = jax.random.split(key, 3)
    n = allowed.shape[0]
    want = jnp.all(bridge.want[jnp.arange(n)[:, None], jnp.arange(3)[None, :], q[bridge.want_comp]], axis=1)
    want = want & ~((bridge.command == control.CMD["rotate"]) & rotating)
    first = lambda m: jnp.argmin(jnp.where(m, bridge.priority, 1 << 20))  # noqa: E731
    scripted_ok = allowed & want
    held = want & plant_ok & ~allowed
    d0, d = paths.guide_distances(bridge.guide, tables, q, first(held), bridge.commands)
    d = jnp.where(allowed[bridge.commands], d * (n + 1) + bridge.priority[bridge.commands], 1 << 20)
    follow = jnp.any(held) & (jnp.min(d) < d0 * (n + 1))
    goal = jnp.where(jnp.any(scripted_ok), first(scripted_ok),
                     jnp.where(follow, bridge.commands[jnp.argmin(d)], -1))
    logits = jnp.where(allowed, 0.0, -jnp.inf)
    rand = jnp.where(jnp.any(allowed) & (jax.random.uniform(k2) < rate), jax.random.categorical(k1, logits), -1)
    explore = jax.random.uniform(k3) < epsilon
    return (jnp.where(explore, rand, goal).astype(jnp.int32),
            ~explore & ~jnp.any(scripted_ok) & follow)


def _detect(tables: des.DESTables, bridge: Bridge, d: des.DESState, detected, pending):
    """Apply the detected channels in order, dropping echoes of pending refusals; returns (DES state, pending
    refusals, resynchronised count)."""

    def one(k, carry):
        d, pending, resynced = carry
        e = jnp.where(detected[k], bridge.event[k], -1)
        echo = (e >= 0) & (bridge.partner[k] >= 0) & pending[jnp.maximum(bridge.partner[k], 0)]
        nd = des.apply(tables, d, jnp.where(echo, -1, e))
        refuse = nd.mismatches > d.mismatches
        pending = pending.at[k].set(jnp.where(e >= 0, refuse, pending[k]))
        pending = pending.at[jnp.maximum(bridge.partner[k], 0)].set(
            pending[jnp.maximum(bridge.partner[k], 0)] & ~echo)
        return nd, pending, resynced + echo

    return jax.lax.fori_loop(0, detected.shape[0], one, (d, pending, jnp.int32(0)))


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Carry:
    """One environment between rollout segments: physics, DES state, pending refusals, metrics, step key."""

    state: State
    des: des.DESState
    pending: jax.Array
    metrics: Metrics
    key: jax.Array


def _start_one(env: ManipulationEnv, tables: des.DESTables, key) -> Carry:
    k_reset, k_run = jax.random.split(key)
    z = jnp.int32(0)
    m0 = Metrics(reached=jnp.array(False), violations=z, mismatches=z, detections=z, resynced=z,
                 blocked=jnp.array(False), steps=jnp.int32(-1), commands=z, guided=z, penetration=jnp.float32(0),
                 theta=jnp.float32(0))
    return Carry(state=env.reset(k_reset), des=des.init(tables), pending=jnp.zeros(len(CHANNELS), bool),
                 metrics=m0, key=k_run)


def _segment_one(env: ManipulationEnv, tables: des.DESTables, bridge: Bridge, supervised, carry: Carry, t0,
                 steps: int, epsilon: float, rate: float, trace: bool):
    def allowed(d):
        plant = des.plant_enabled(tables, d.q)
        return plant, plant & (des.psi(tables, d.q) | ~supervised)

    def body(c: Carry, t):
        s, d, pending, m = c.state, c.des, c.pending, c.metrics
        plant, en = allowed(d)
        blocked = m.blocked | (~jnp.any(en) & ~des.is_marked(tables, d))
        ctrl = tables.controllable & (bridge.command > 0)
        e, guided = _policy(jax.random.fold_in(c.key, t), en & ctrl, plant & ctrl, bridge, tables, d.q,
                            s.ctrl.rotating, epsilon, rate)
        d = des.apply(tables, d, e)
        s: State = env.step(s, bridge.command[jnp.maximum(e, 0)] * (e >= 0))
        det = s.detected & (bridge.event >= 0)
        d, pending, resynced = _detect(tables, bridge, d, det, pending)
        marked = des.is_marked(tables, d)
        reached = m.reached | s.levels.goal
        m = Metrics(reached=reached, violations=d.violations, mismatches=d.mismatches,
                    detections=m.detections + jnp.sum(det), resynced=m.resynced + resynced,
                    blocked=blocked,
                    steps=jnp.where((m.steps < 0) & reached & marked, t + 1, m.steps),
                    commands=m.commands + (e >= 0), guided=m.guided + guided,
                    penetration=jnp.maximum(m.penetration, -jnp.min(s.contact.dist)), theta=s.pipeline_state.q[2])
        out = None
        if trace:
            ps = s.pipeline_state
            out = Trace(theta=ps.q[2], event=e, detected=jnp.packbits(s.detected, bitorder="little"),
                        q=ps.q[:11], f_n=s.contact.f_n)
        return Carry(state=s, des=d, pending=pending, metrics=m, key=c.key), out

    return jax.lax.scan(body, carry, t0 + jnp.arange(steps))


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Trace:
    """Per step: orientation θ, the DES event issued (−1: none), detected channels (packed bits), the joint
    positions (object x, y, θ, then fingers' x, y) and the fingers' normal contact forces."""

    theta: jax.Array
    event: jax.Array
    detected: jax.Array
    q: jax.Array
    f_n: jax.Array


def start(env: ManipulationEnv, tables: des.DESTables, keys: jax.Array) -> Carry:
    """The batch of environments (one per PRNG key) reset, with the DES at q0 and zero metrics."""
    return _starter(env)(tables, keys)


@lru_cache(maxsize=4)
def _starter(env):
    return jax.jit(jax.vmap(partial(_start_one, env), in_axes=(None, 0)))


def run(env: ManipulationEnv, tables: des.DESTables, bridge: Bridge, keys: jax.Array, steps: int, *,
        supervised: bool = True, epsilon: float = 0.0, rate: float = 0.1, trace: bool = False,
        chunk: int = CHUNK, devices=None):
    """Roll out one environment per key (``keys``: PRNG keys, batch first); returns (Metrics, Trace or None).

    Tables, bridge and ``supervised`` are arguments of one compiled function (:func:`compiled`): both runs, and a
    new supervisor of the same shapes, reuse it.
    Hang-safety: the physics has no LAPACK custom call (see :mod:`jaxsim.manipulation.model`: CG solver, sparse
    Jacobian), which removes the XLA:CPU deadlock found here; in addition the batch is split evenly over
    ``devices`` (default: all) and, on each, into ``lax.map`` chunks of ``chunk`` environments.
    """
    f = compiled(env, int(keys.shape[0]), steps, epsilon=epsilon, rate=rate, trace=trace, chunk=chunk,
                 devices=devices)
    carry, out = f(tables, bridge, jnp.asarray(supervised), start(env, tables, keys), jnp.int32(0))
    return carry.metrics, out


def compiled(env: ManipulationEnv, n: int, steps: int, *, epsilon: float = 0.0, rate: float = 0.1,
             trace: bool = False, chunk: int = CHUNK, devices=None):
    """The jitted segment ``f(tables, bridge, supervised, carry, t0) → (carry, trace)``: ``steps`` steps of ``n``
    environments from step ``t0`` (:func:`start` gives the first carry; cached per shape and setting;
    ``f.lower(...).compile()`` compiles ahead of time)."""
    devices = tuple(jax.devices() if devices is None else devices)
    return _build(env, n, steps, float(epsilon), float(rate), trace, chunk, devices)


@lru_cache(maxsize=16)
def _build(env, n, steps, epsilon, rate, trace, chunk, devices):
    nd = len(devices)
    per_dev = n // nd
    if per_dev * nd != n:
        raise ValueError(f"batch {n} is not divisible by {nd} devices")
    c = min(chunk, per_dev)
    if per_dev % c:
        raise ValueError(f"per-device batch {per_dev} is not divisible by chunk {c}")
    one = partial(_segment_one, env, steps=steps, epsilon=epsilon, rate=rate, trace=trace)

    def local(tab, br, sup, carry, t0):
        split = lambda x: x.reshape((per_dev // c, c) + x.shape[1:])  # noqa: E731
        res = jax.lax.map(lambda cc: jax.vmap(lambda x: one(tab, br, sup, x, t0))(cc),
                          jax.tree_util.tree_map(split, carry))
        return jax.tree_util.tree_map(lambda x: x.reshape((per_dev,) + x.shape[2:]), res)

    mesh = Mesh(np.asarray(devices), ("env",))
    return jax.jit(jax.shard_map(local, mesh=mesh, in_specs=(P(), P(), P(), P("env"), P()), out_specs=P("env"),
                                 check_vma=False))
