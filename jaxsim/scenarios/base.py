"""The base of every scenario: a Brax environment driven by the events of a discrete-event system.

A scenario's DES is a plant G (with specifications E, which only count violations) over events Σ = Σc ∪ Σu; its
state q = (q_0, …, q_{C−1}) lives in ``state.info["des"]``. One env-step fires one controllable event σ_e ∈ Σc
(e = −1: none), then lets the plant produce its uncontrollable events σ ∈ Σu (drawn, or detected from physics).
The action is a score vector a ∈ R^{n_c (+1)}, one score per event of ``action_events`` (then, with ``idle``, one
for "fire nothing"); the event fired is e(a, q) = argmax_{σ ∈ A(q)} a_σ (:func:`select_event`), A(q) the allowed
set: here plant-enabled, under :class:`jaxsim.shield.SupervisorWrapper` plant-enabled ∧ Ψ.

Physics scenarios detect their uncontrollable events as *channels* and apply them with
:func:`apply_detections`: a detection the plant model forbids is a model mismatch (the DES refuses it and its
state is unchanged), and a later detection that undoes a refused one (its *partner*: contact made ↔ broken) is
dropped as a resynchronisation, so each disagreement with the physics counts once.
"""
from __future__ import annotations

import abc
import dataclasses

import jax
import jax.numpy as jnp
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import Env as BraxEnv, State

from jaxsim.des import runtime
from jaxsim.des.tables import DESTables


def select_event(scores: jax.Array, allowed: jax.Array, events: jax.Array, idle: bool) -> jax.Array:
    """e = events[argmax_{i : allowed[i]} scores[i]], or −1 when nothing is allowed or (``idle``) the last score,
    the idle score, is at least every allowed one. ``scores``: float[n_c (+1)], ``allowed``: bool[n_c]."""
    n = events.shape[0]
    masked = jnp.where(allowed, scores[:n], -jnp.inf)
    best = jnp.argmax(masked)
    fire = jnp.any(allowed)
    if idle:
        fire = fire & (masked[best] > scores[n])
    return jnp.where(fire, events[best], runtime.NO_EVENT).astype(jnp.int32)


def is_fresh(pipeline_time: jax.Array) -> jax.Array:
    """An episode starts where the pipeline's clock is 0: after ``reset`` and after Brax's ``AutoResetWrapper``
    restored the first pipeline state (it does not touch ``state.info``)."""
    return pipeline_time == 0


class EventEnv(BraxEnv, abc.ABC):
    """A Brax environment driven by DES events, with the DES state in ``state.info["des"]``.

    Subclasses set ``tables`` (the default :class:`~jaxsim.des.DESTables`), ``action_events`` (int32[n_c]: the
    controllable events the action scores, in order) and ``idle`` and implement :meth:`begin` and
    :meth:`step_event`. The observation ends with the n_c-entry mask of the allowed events at the new state
    (here: plant-enabled; :class:`jaxsim.shield.SupervisorWrapper` writes its own mask there).
    """

    tables: DESTables
    action_events: jax.Array
    idle: bool

    @abc.abstractmethod
    def begin(self, state: State, tables: DESTables) -> State:
        """``state`` with its episode-local info (the DES state among it) re-initialised where the episode has
        just started (:func:`is_fresh`), unchanged otherwise. Idempotent."""

    @abc.abstractmethod
    def step_event(self, state: State, event: jax.Array, tables: DESTables | None = None) -> State:
        """One env-step firing controllable event ``event`` (−1: none) under ``tables`` (default: the env's)."""

    def plant_mask(self, tables: DESTables, q: jax.Array) -> jax.Array:
        """bool[n_c]: δ_G(σ, q) defined for the action's events."""
        return runtime.plant_enabled(tables, q)[self.action_events]

    def step(self, state: State, action: jax.Array) -> State:
        """Brax step without a shield: fire the best-scoring plant-enabled event (:func:`select_event`)."""
        state = self.begin(state, self.tables)
        mask = self.plant_mask(self.tables, state.info["des"].q)
        return self.step_event(state, select_event(action, mask, self.action_events, self.idle), self.tables)

    @property
    def action_size(self) -> int:
        return int(self.action_events.shape[0]) + int(self.idle)

    @property
    def num_action_events(self) -> int:
        return int(self.action_events.shape[0])


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class EventMap:
    """DES events ↔ a physics scenario: ``command[e]`` the physics command of event e (0: none), ``event[k]`` the
    event of detection channel k (−1: not a model event), ``partner[k]`` the channel that undoes channel k (−1:
    none)."""

    command: jax.Array
    event: jax.Array
    partner: jax.Array


def apply_detections(tables: DESTables, events: EventMap, d: runtime.DESState, detected: jax.Array,
                     pending: jax.Array) -> tuple[runtime.DESState, jax.Array, jax.Array, jax.Array]:
    """Apply the detected channels (bool[K]) in channel order, dropping echoes of pending refusals (``pending``:
    bool[K], channel k's last detection was refused); returns (DES state, pending refusals, resynchronised
    count, int32[C]: the violations of each specification among them, :func:`jaxsim.des.violated`)."""

    def one(k, carry):
        d, pending, resynced, hits = carry
        e = jnp.where(detected[k], events.event[k], -1)
        partner = jnp.maximum(events.partner[k], 0)
        echo = (e >= 0) & (events.partner[k] >= 0) & pending[partner]
        applied = jnp.where(echo, -1, e)
        nd = runtime.apply(tables, d, applied)
        refuse = nd.mismatches > d.mismatches
        pending = pending.at[k].set(jnp.where(e >= 0, refuse, pending[k]))
        pending = pending.at[partner].set(pending[partner] & ~echo)
        return nd, pending, resynced + echo, hits + runtime.violated(tables, d, applied)

    hits = jnp.zeros(d.q.shape, jnp.int32)
    return jax.lax.fori_loop(0, detected.shape[0], one, (d, pending, jnp.int32(0), hits))
