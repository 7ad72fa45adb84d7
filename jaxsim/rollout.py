"""The closed loop: rollouts of a wrapped Brax environment under a policy, as one jitted ``lax.scan``.

Every scenario runs through this loop, supervised or not: ``env`` is a :class:`jaxsim.shield.SupervisorWrapper`
(or any Brax env that is a pytree), so the supervisor is applied in exactly one place, the wrapper's step. Per
step t of each environment::

    action, policy_metrics = policy(env, key_t, state)
    state = env.step(state, action)

and every per-step metric m (the env's, the wrapper's and the policy's; scalars or arrays, elementwise) is
accumulated three ways:
``sums[m]`` (over the steps), ``maxes[m]`` and ``firsts[m]`` (the number of steps after which m was first
non-zero, −1: never). With ``trace_fn`` the loop also returns ``trace_fn(state)`` of every step.

Environments are independent: the batch is sharded over all JAX devices (``shard_map``, no communication) and
each device runs its share in chunks of at most ``chunk`` environments (``lax.map`` over chunks, ``vmap``
inside). The wrapper's tables and its ``shielded`` flag are leaves of ``env``, and the policy is a pytree too:
a new supervisor of the same shapes, the unshielded arm and a new policy of the same shapes reuse one compiled
program (:func:`compiled`).
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache, partial
from typing import Any
from collections.abc import Callable

import jax
import jax.numpy as jnp
import numpy as np
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import State
from jax.sharding import Mesh, PartitionSpec as P

Policy = Callable[[Any, jax.Array, State], tuple[jax.Array, dict[str, jax.Array]]]
"""policy(env, key, state) → (action, per-step metrics): a pytree whose call is jittable."""

CHUNK = 1024
"""Default environments per vmapped chunk (see :func:`compiled`)."""


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Totals:
    """Per environment and metric: the sum over the steps, the maximum, and the steps until first non-zero."""

    sums: dict[str, jax.Array]
    maxes: dict[str, jax.Array]
    firsts: dict[str, jax.Array]


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Carry:
    """One environment between rollout segments: its state, the totals so far and its step key."""

    state: State
    totals: Totals
    key: jax.Array


def _metric_shapes(env, policy: Policy, state: State, key: jax.Array) -> dict[str, Any]:
    _, extra = jax.eval_shape(policy, env, key, state)
    return {**state.metrics, **extra}


def _start_one(env, policy: Policy, key: jax.Array) -> Carry:
    k_reset, k_run = jax.random.split(key)
    state = env.reset(k_reset)
    shapes = _metric_shapes(env, policy, state, k_run)
    zeros = {k: jnp.zeros(jnp.shape(v), jnp.float32) for k, v in shapes.items()}
    return Carry(state=state, totals=Totals(sums=zeros, maxes=dict(zeros),
                                            firsts={k: jnp.full(jnp.shape(v), -1, jnp.int32)
                                                    for k, v in shapes.items()}), key=k_run)


_starter = jax.jit(jax.vmap(_start_one, in_axes=(None, None, 0)))


def start(env, policy: Policy, keys: jax.Array) -> Carry:
    """The batch of environments (one per PRNG key, batch first) reset, with zero totals."""
    return _starter(env, policy, keys)


def _accumulate(t: Totals, metrics: dict[str, jax.Array], steps: jax.Array) -> Totals:
    m = {k: jnp.asarray(metrics[k], jnp.float32) for k in t.sums}
    return Totals(sums={k: t.sums[k] + m[k] for k in m}, maxes={k: jnp.maximum(t.maxes[k], m[k]) for k in m},
                  firsts={k: jnp.where((t.firsts[k] < 0) & (m[k] != 0), steps, t.firsts[k]).astype(jnp.int32)
                          for k in m})


def _segment_one(env, policy: Policy, carry: Carry, t0: jax.Array, steps: int,
                 trace_fn: Callable[[State], Any] | None):
    def body(c: Carry, t):
        action, extra = policy(env, jax.random.fold_in(c.key, t), c.state)
        state = env.step(c.state, action)
        totals = _accumulate(c.totals, {**state.metrics, **extra}, t + 1)
        return Carry(state=state, totals=totals, key=c.key), (trace_fn(state) if trace_fn else None)

    return jax.lax.scan(body, carry, t0 + jnp.arange(steps))


def compiled(n: int, steps: int, *, trace_fn: Callable[[State], Any] | None = None, chunk: int = CHUNK,
             devices=None):
    """The jitted segment ``f(env, policy, carry, t0) → (carry, trace)``: ``steps`` steps of ``n`` environments
    from step ``t0`` (:func:`start` gives the first carry). Cached per shape and setting; ``f.lower(...).compile()``
    compiles ahead of time. ``n`` must split evenly over the devices and then into chunks (see
    :func:`padded_batch`)."""
    devices = tuple(jax.devices() if devices is None else devices)
    return _build(n, steps, trace_fn, chunk, devices)


def padded_batch(n: int, devices: int, chunk: int = CHUNK) -> int:
    """The smallest batch ≥ ``n`` that :func:`compiled` can shard: a multiple of ``devices`` whose per-device
    share is at most ``chunk`` or a multiple of it."""
    per = -(-n // devices)
    if per > chunk:
        per = -(-per // chunk) * chunk
    return per * devices


@lru_cache(maxsize=16)
def _build(n, steps, trace_fn, chunk, devices):
    nd = len(devices)
    per_dev = n // nd
    if per_dev * nd != n:
        raise ValueError(f"batch {n} is not divisible by {nd} devices")
    c = min(chunk, per_dev)
    if per_dev % c:
        raise ValueError(f"per-device batch {per_dev} is not divisible by chunk {c}")
    one = partial(_segment_one, steps=steps, trace_fn=trace_fn)

    def local(env, policy, carry, t0):
        split = lambda x: x.reshape((per_dev // c, c) + x.shape[1:])  # noqa: E731
        res = jax.lax.map(lambda cc: jax.vmap(lambda x: one(env, policy, x, t0))(cc),
                          jax.tree_util.tree_map(split, carry))
        return jax.tree_util.tree_map(lambda x: x.reshape((per_dev,) + x.shape[2:]), res)

    mesh = Mesh(np.asarray(devices), ("env",))
    return jax.jit(jax.shard_map(local, mesh=mesh, in_specs=(P(), P(), P("env"), P()), out_specs=P("env"),
                                 check_vma=False))


@dataclasses.dataclass(frozen=True)
class Programs:
    """The closed loop's two compiled programs for one batch: ``start(env, policy, keys) → carry`` (as
    :func:`start`) and ``segment(env, policy, carry, t0) → (carry, trace)`` (as :func:`compiled`'s); ``loaded``
    names those read from the cache instead of compiled."""

    start: Any
    segment: Any
    loaded: tuple[str, ...]

    def place(self, env, policy: Policy) -> tuple[Any, Policy]:
        """``env`` and ``policy`` put where ``segment`` takes them (on each of its devices), once: the segment
        calls then copy none of their tables."""
        shardings = self.segment.input_shardings[0]
        return jax.device_put((env, policy), (shardings[0], shardings[1]))


def programs(env, policy: Policy, keys: jax.Array, steps: int, *, trace_fn: Callable[[State], Any] | None = None,
             chunk: int = CHUNK, devices=None, cache: str | None = None) -> Programs:
    """Both programs for these arguments' shapes (any env of the same static content and shapes, the other arm
    included, runs on them), loaded from ``cache`` where a run before kept them (:func:`jaxsim.cache.load_program`;
    None: :func:`jaxsim.cache.cache_dir`, "": not kept), else compiled, both at once in two threads (XLA compiles
    without Python's lock), and kept (unless XLA's persistent cache, where it is on, answered a compile: such an
    executable does not serialise whole)."""
    from concurrent.futures import ThreadPoolExecutor

    from jaxsim.cache import keep_program, load_program

    devices = tuple(jax.devices() if devices is None else devices)
    n = int(keys.shape[0])
    seg = compiled(n, steps, trace_fn=trace_fn, chunk=chunk, devices=devices)
    name = ("jaxsim.rollout", n, steps, trace_fn, chunk, [str(d) for d in devices])
    made = (env, policy, keys)                                 # what both programs' arguments follow from
    first = load_program(("start",) + name, made, made, cache)
    second = None if first is None else load_program(("segment",) + name, made,
                                                      (env, policy, first.out_info, jnp.int32(0)), cache)
    loaded = tuple(k for k, exe in (("start", first), ("segment", second)) if exe is not None)

    hits = []                                   # XLA's persistent cache answering one of these compiles: what it

    def heard(event: str, **_) -> None:         # gives back does not serialise whole (it fails once loaded)
        if event == "/jax/compilation_cache/cache_hits":
            hits.append(event)

    def segment():
        return seg.lower(env, policy, jax.eval_shape(_starter, *made), jnp.int32(0)).compile()

    if first is None or second is None:
        jax.monitoring.register_event_listener(heard)
        try:
            with ThreadPoolExecutor(1) as pool:
                later = pool.submit(segment) if second is None else None
                fresh = {"start": _starter.lower(*made).compile()} if first is None else {}
                if later is not None:
                    fresh["segment"] = later.result()
        finally:
            jax.monitoring.unregister_event_listener(heard)
        for part, exe in fresh.items() if not hits else ():
            keep_program(exe, (part,) + name, made, cache)
        first, second = fresh.get("start", first), fresh.get("segment", second)
    return Programs(start=first, segment=second, loaded=loaded)


def run(env, policy: Policy, keys: jax.Array, steps: int, *, trace_fn: Callable[[State], Any] | None = None,
        chunk: int = CHUNK, devices=None) -> tuple[Carry, Any]:
    """Roll out one environment per key for ``steps`` steps; returns the final carry (``carry.totals``) and the
    trace (None without ``trace_fn``)."""
    f = compiled(int(keys.shape[0]), steps, trace_fn=trace_fn, chunk=chunk, devices=devices)
    return f(env, policy, start(env, policy, keys), jnp.int32(0))
