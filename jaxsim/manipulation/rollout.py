"""Closed-loop rollouts of the manipulation environment under a compiled supervisor: jitted, vmapped ``lax.scan``.

Each step of each environment: the policy picks a controllable event among those the closed loop enables
(supervised: plant-enabled ∧ Ψ; unsupervised: plant-enabled only), the DES applies it, the physics runs its
controller one step, the detections become uncontrollable events applied in :data:`CHANNELS` order, and the
metrics advance. The batch is sharded over all JAX devices (``shard_map``: no communication) and each device
runs its share in chunks of at most ``chunk`` environments (``lax.map`` over chunks, ``vmap`` inside).
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache, partial

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh, PartitionSpec as P

from jaxsim import des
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
    ``want[e, j, q[want_comp[e, j]]]`` for j = 0, 1), ``priority[e]`` (lower first)."""

    command: jax.Array
    event: jax.Array
    want: jax.Array
    want_comp: jax.Array
    priority: jax.Array


def make_bridge(comps: des.Components) -> Bridge:
    """Match the model's events to the physics' commands and detections, and its automata (location
    components: ``GRASP``, ``TASK``, ``AGENT_i``) to the scripted policy's conditions, by name."""
    names = list(comps.events)
    command = np.array([control.CMD.get(n, 0) for n in names], np.int32)
    event = np.array([names.index(c) if c in names else -1 for c in CHANNELS], np.int32)
    want = np.zeros((len(names), 2, comps.next.shape[1]), bool)
    want_comp = np.zeros((len(names), 2), np.int32)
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
    return Bridge(*(jnp.asarray(x) for x in (command, event, want, want_comp, priority)))


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Metrics:
    """Per environment: task reached (orientation), violations, model mismatches, blocked (ever: nothing the loop
    allows and not marked), steps to done (−1 if never marked after reaching), commands issued, final θ."""

    reached: jax.Array
    violations: jax.Array
    mismatches: jax.Array
    blocked: jax.Array
    steps: jax.Array
    commands: jax.Array
    theta: jax.Array


def _policy(key, allowed, bridge: Bridge, q, rotating, epsilon: float, rate: float):
    """Scripted (first wanted allowed event by priority) with probability 1 − ε, else uniform among allowed, at
    a command rate ``rate`` per step for the random part; −1: no command."""
    k1, k2, k3 = jax.random.split(key, 3)
    want = jnp.all(bridge.want[jnp.arange(allowed.shape[0])[:, None], jnp.arange(2)[None, :],
                               q[bridge.want_comp]], axis=1)
    want = want & ~((bridge.command == control.CMD["rotate"]) & rotating)
    scripted_ok = allowed & want
    scripted = jnp.where(jnp.any(scripted_ok), jnp.argmin(jnp.where(scripted_ok, bridge.priority, 1 << 20)), -1)
    logits = jnp.where(allowed, 0.0, -jnp.inf)
    rand = jnp.where(jnp.any(allowed) & (jax.random.uniform(k2) < rate), jax.random.categorical(k1, logits), -1)
    return jnp.where(jax.random.uniform(k3) < epsilon, rand, scripted).astype(jnp.int32)


def _rollout_one(env: ManipulationEnv, tables: des.DESTables, bridge: Bridge, key, steps: int, supervised: bool,
                 epsilon: float, rate: float, trace: bool):
    k_reset, k_run = jax.random.split(key)
    s0 = env.reset(k_reset)
    d0 = des.init(tables)
    m0 = Metrics(reached=jnp.array(False), violations=jnp.int32(0), mismatches=jnp.int32(0),
                 blocked=jnp.array(False), steps=jnp.int32(-1), commands=jnp.int32(0), theta=jnp.float32(0))

    def allowed(d):
        plant = des.plant_enabled(tables, d.q)
        return plant & des.psi(tables, d.q) if supervised else plant

    def body(carry, xs):
        s, d, en, m = carry
        t, k = xs
        e = _policy(k, en & tables.controllable & (bridge.command > 0), bridge, d.q, s.ctrl.rotating, epsilon,
                    rate)
        d = des.apply(tables, d, e)
        s: State = env.step(s, bridge.command[jnp.maximum(e, 0)] * (e >= 0))
        d = des.step(tables, d, jnp.where(s.detected & (bridge.event >= 0), bridge.event, -1))
        en = allowed(d)
        marked = des.is_marked(tables, d)
        reached = m.reached | s.levels.goal
        m = Metrics(reached=reached, violations=d.violations, mismatches=d.mismatches,
                    blocked=m.blocked | (~jnp.any(en) & ~marked),
                    steps=jnp.where((m.steps < 0) & reached & marked, t + 1, m.steps),
                    commands=m.commands + (e >= 0), theta=s.pipeline_state.q[2])
        out = (s.pipeline_state.q[2], e, jnp.packbits(s.detected, bitorder="little")) if trace else None
        return (s, d, en, m), out

    keys = jax.random.split(k_run, steps)
    (_, _, _, m), out = jax.lax.scan(body, (s0, d0, allowed(d0), m0), (jnp.arange(steps), keys))
    return m, out


def run(env: ManipulationEnv, tables: des.DESTables, bridge: Bridge, keys: jax.Array, steps: int, *,
        supervised: bool = True, epsilon: float = 0.0, rate: float = 0.1, trace: bool = False,
        chunk: int = CHUNK, devices=None):
    """Roll out one environment per key (``keys``: PRNG keys, batch first); returns (Metrics, trace).

    ``trace`` (per step: orientation θ, chosen DES event or −1, packed detected channels) is None unless asked.
    Tables and bridge are arguments of the compiled function: a new supervisor of the same shapes reuses it.
    Hang-safety: the physics has no LAPACK custom call (see :mod:`jaxsim.manipulation.model`: CG solver, sparse
    Jacobian), which removes the XLA:CPU deadlock found here; in addition the batch is split evenly over
    ``devices`` (default: all) and, on each, into ``lax.map`` chunks of ``chunk`` environments.
    """
    devices = tuple(jax.devices() if devices is None else devices)
    f = _build(env, int(keys.shape[0]), steps, supervised, float(epsilon), float(rate), trace, chunk, devices)
    return f(tables, bridge, keys)


@lru_cache(maxsize=16)
def _build(env, n, steps, supervised, epsilon, rate, trace, chunk, devices):
    nd = len(devices)
    per_dev = n // nd
    if per_dev * nd != n:
        raise ValueError(f"batch {n} is not divisible by {nd} devices")
    c = min(chunk, per_dev)
    if per_dev % c:
        raise ValueError(f"per-device batch {per_dev} is not divisible by chunk {c}")
    one = partial(_rollout_one, env, steps=steps, supervised=supervised, epsilon=epsilon, rate=rate, trace=trace)

    def local(tab, br, k):
        k = k.reshape((per_dev // c, c) + k.shape[1:])
        res = jax.lax.map(lambda kk: jax.vmap(lambda x: one(tab, br, x))(kk), k)
        return jax.tree_util.tree_map(lambda x: x.reshape((per_dev,) + x.shape[2:]), res)

    mesh = Mesh(np.asarray(devices), ("env",))
    return jax.jit(jax.shard_map(local, mesh=mesh, in_specs=(P(), P(), P("env")), out_specs=P("env"),
                                 check_vma=False))
