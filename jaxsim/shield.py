"""The synthesized supervisor as a vectorised RL shield for Brax environments.

A *DES-driven* environment (:class:`EventEnv`: :class:`jaxsim.des.env.Env`, :class:`jaxsim.manipulation.brax_env.Env`)
keeps the discrete-event state q = (q_0, …, q_{C−1}) of a plant G (and the specifications E, which only count
violations) in ``state.info["des"]`` and is stepped by one controllable event per env-step:
``step_event(state, e, tables)`` fires σ_e ∈ Σc (e = −1: none), then lets the plant produce its uncontrollable
events σ ∈ Σu (drawn, or detected from physics).

The policy's action is a score vector a ∈ R^{n_c (+1)}: one score per controllable event of
``env.action_events`` (then, with ``idle``, one score for "fire nothing"). The event fired is

    e(a, q) = argmax_{σ ∈ A(q)} a_σ        (−1 if A(q) = ∅ or the idle score wins)

over the allowed set A(q) = {σ ∈ Σc : δ_G(σ, q) defined} ∩ {σ : Ψ(σ, q) = 1} (shielded) or without the Ψ term
(the unshielded baseline, plant-enabled only). A specification violation (δ_E(σ, q) undefined while δ_G(σ, q) is
defined, see :func:`jaxsim.des.apply`) is counted in ``metrics["violations"]`` (this step) and
``info["violations_total"]`` (over the environment's lifetime, across automatic resets); the unshielded arm can
be charged ``violation_penalty`` per violation. Under a controllable, nonblocking supervisor Ψ the shielded loop
never leaves X, so it has no violations at all.

:class:`SupervisorWrapper` is a Brax ``Wrapper`` and a pytree whose only leaves are the tables: jitting
``lambda w, s, a: w.step(s, a)`` and calling it with a wrapper of another supervisor with the same array shapes
reuses the compiled code. Everything is pure (no Python state), jittable and vmappable.
"""
from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import Env as BraxEnv, State, Wrapper

from jaxsim.des import runtime
from jaxsim.des.tables import DESTables
from jaxsim.learn.shaping import Potential, shaping_reward
from jaxsim.scenarios.base import EventEnv, is_fresh, select_event

__all__ = ["EventEnv", "SupervisorWrapper", "select_event", "is_fresh", "Tally", "CountingWrapper", "brax_ppo_train"]


@jax.tree_util.register_pytree_node_class
class SupervisorWrapper(Wrapper):
    """The shield: A(q) = plant-enabled ∧ Ψ(·, q) (``shielded=False``: plant-enabled only, the baseline).

    ``tables`` holds Ψ (and the automata the DES state advances by; they replace the wrapped env's, which must
    have the same components). ``violation_penalty`` is subtracted from the reward per violation.
    Metrics added: ``violations`` (this step), ``violated`` (1 at the episode's first violation: its episode
    sum says whether the episode had one; the DES counters restart with each episode), ``interventions`` (1
    where Ψ disabled the event the action scored highest among the plant-enabled ones) and ``blocked`` (1 where
    nothing is allowed in a state that is not marked); ``info["event"]`` is the controllable event fired (−1:
    none). This is the one place where the closed loop's allowed set is computed (:meth:`allowed`).

    ``shielded`` is a leaf of the pytree as well as the tables: one compiled program serves both arms.

    ``potential`` (a :class:`jaxsim.learn.shaping.Potential` of the same supervisor) adds potential-based
    shaping: the reward gains γΦ(q′)(1 − done) − Φ(q) with γ = ``discount`` (the learner's), reported as the
    metric ``shaping``; it leaves every optimal policy optimal (:mod:`jaxsim.learn.shaping`).
    """

    def __init__(self, env: EventEnv, tables: DESTables, shielded: bool | jax.Array = True,
                 violation_penalty: float = 0.0, potential: Potential | None = None, discount: float = 0.97):
        super().__init__(env)
        self.tables = tables
        self.shielded = jnp.asarray(shielded, bool)
        self.violation_penalty = float(violation_penalty)
        self.potential = potential
        self.discount = float(discount)

    # pytree: tables, the shielded flag and the potential are the leaves, so a new supervisor of the same shapes,
    # and the other arm, reuse compiled code
    def tree_flatten(self) -> tuple[tuple[DESTables, jax.Array, Potential | None], tuple[Any, float, float]]:
        return (self.tables, self.shielded, self.potential), (self.env, self.violation_penalty, self.discount)

    @classmethod
    def tree_unflatten(cls, aux: tuple[Any, float, float],
                       leaves: tuple[DESTables, jax.Array, Potential | None]) -> SupervisorWrapper:
        w = object.__new__(cls)
        w.env, w.violation_penalty, w.discount = aux
        w.tables, w.shielded, w.potential = leaves
        return w

    @property
    def unwrapped(self) -> SupervisorWrapper:
        """The shield itself. Brax's ``DomainRandomizationVmapWrapper`` swaps ``env.unwrapped.sys`` and steps
        ``env.unwrapped`` directly, past every wrapper in between: were this the wrapped env, domain
        randomisation would silently train without the shield. ``sys`` is forwarded to the wrapped env."""
        return self

    @property
    def sys(self):
        return self.env.sys

    @sys.setter
    def sys(self, value) -> None:
        self.env.unwrapped.sys = value

    def allowed(self, q: jax.Array) -> jax.Array:
        """A(q) as bool[n_c] over ``env.action_events``."""
        return self.closed_loop(q)[1][self.env.action_events]

    def closed_loop(self, q: jax.Array) -> tuple[jax.Array, jax.Array]:
        """bool[|Σ|] twice: plant-enabled, and what the loop allows (plant-enabled ∧ Ψ; Ψ ≡ 1 unshielded)."""
        plant = runtime.plant_enabled(self.tables, q)
        return plant, plant & (runtime.psi(self.tables, q) | ~self.shielded)

    def _psi(self, q: jax.Array) -> jax.Array:
        """Ψ(·, q) over the action's events; all True unshielded."""
        return runtime.psi(self.tables, q)[self.env.action_events] | ~self.shielded

    def _observe(self, state: State) -> State:
        """The env wrote the plant-enabled mask at the end of the observation; it becomes A(q) by one Ψ lookup
        (no second evaluation of the plant)."""
        n = self.env.num_action_events
        tail = state.obs[..., state.obs.shape[-1] - n:]
        mask = tail * self._psi(state.info["des"].q).astype(state.obs.dtype)
        return state.replace(obs=state.obs.at[..., state.obs.shape[-1] - n:].set(mask))

    def reset(self, rng: jax.Array) -> State:
        state = self.env.reset(rng)
        state = self.env.begin(state, self.tables)
        zero = jnp.zeros(())
        state.info["violations_total"] = jnp.zeros((), jnp.int32)
        state.info["event"] = jnp.int32(runtime.NO_EVENT)
        state.metrics.update(violations=zero, violated=zero, interventions=zero, blocked=zero)
        if self.potential is not None:
            state.metrics["shaping"] = zero
        return self._observe(state)

    def step(self, state: State, action: jax.Array) -> State:
        state = self.env.begin(state, self.tables)
        before = state.info["des"]
        plant_all, allowed_all = self.closed_loop(before.q)
        plant, allowed = plant_all[self.env.action_events], allowed_all[self.env.action_events]
        event = select_event(action, allowed, self.env.action_events, self.env.idle)
        plant_choice = select_event(action, plant, self.env.action_events, self.env.idle)
        blocked = ~jnp.any(allowed_all) & ~runtime.is_marked(self.tables, before)
        nstate = self.env.step_event(state, event, self.tables)
        dv = nstate.info["des"].violations - before.violations
        info = dict(nstate.info, violations_total=state.info["violations_total"] + dv, event=event)
        violated = (before.violations == 0) & (nstate.info["des"].violations > 0)
        metrics = dict(nstate.metrics, violations=dv.astype(jnp.float32), violated=violated.astype(jnp.float32),
                       interventions=(plant_choice != event).astype(jnp.float32),
                       blocked=blocked.astype(jnp.float32))
        reward = nstate.reward - self.violation_penalty * dv.astype(nstate.reward.dtype)
        if self.potential is not None:
            shaped = shaping_reward(self.potential, before.q, nstate.info["des"].q, nstate.done, self.discount)
            reward = reward + shaped.astype(reward.dtype)
            metrics["shaping"] = shaped.astype(jnp.float32)
        return self._observe(nstate.replace(reward=reward, info=info, metrics=metrics))


class Tally:
    """Host-side totals over every env-step a :class:`CountingWrapper` takes: ``env_steps`` and the sums of
    the named per-step metrics (``totals``). Accounting only, outside the pure shield."""

    def __init__(self, keys: tuple[str, ...] = ("violations",)):
        self.keys = tuple(keys)
        self.env_steps = 0
        self.totals = {k: 0.0 for k in self.keys}

    def add(self, steps, *sums) -> None:
        self.env_steps += int(steps)
        for k, v in zip(self.keys, sums):
            self.totals[k] += float(v)

    def read(self) -> dict[str, float]:
        """The totals so far, after every pending callback ran (``jax.effects_barrier``)."""
        jax.effects_barrier()
        return {"env_steps": self.env_steps, **self.totals}


class CountingWrapper(Wrapper):
    """Counts, on the host, every env-step of a batched environment and the batch sums of some metrics
    (``jax.debug.callback`` per step: counted, not sampled). Wrap it outermost, e.g. in PPO's ``wrap_env_fn``."""

    def __init__(self, env: BraxEnv, tally: Tally):
        super().__init__(env)
        self.tally = tally

    def step(self, state: State, action: jax.Array) -> State:
        nstate = self.env.step(state, action)
        jax.debug.callback(self.tally.add, jnp.size(nstate.reward),
                           *(jnp.sum(nstate.metrics[k]) for k in self.tally.keys))
        return nstate


def brax_ppo_train():
    """``brax.training.agents.ppo.train.train``. Brax 0.14 still calls ``jax.device_put_replicated``, which
    JAX 0.10 only keeps as a deprecated name that raises; the function itself is still in ``jax._src.api``,
    and is put back under its public name when missing (nothing else is changed)."""
    try:
        jax.device_put_replicated  # noqa: B018
    except AttributeError:
        from jax._src import api as _api

        jax.device_put_replicated = _api.device_put_replicated
    from brax.training.agents.ppo import train as ppo

    return ppo.train
