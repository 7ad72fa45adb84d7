"""The Brax-conventional manipulation environment under the shield: Brax State and wrappers, the DES state in
info (restarted with each episode), every fired event allowed by Ψ; unshielded random scores violate."""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from brax.envs.base import State
from brax.envs.wrappers import training

import jaxsim
from jaxsim import des
from jaxsim.shield import SupervisorWrapper

pytestmark = pytest.mark.timeout(900)


@pytest.fixture(scope="module")
def env_tables():
    env = jaxsim.make("fingers")
    return env, env.tables


def _rollout(w, n: int, steps: int, episode_length: int, seed: int):
    """``steps`` steps of ``n`` auto-resetting environments with random scores; per step the DES state before
    the step (after an automatic reset), the event fired, the violations and the episode step counter."""
    env = training.wrap(w, episode_length=episode_length)

    def body(s, k):
        pre = jax.vmap(lambda x: w.env.begin(x, w.tables).info["des"].q)(s)
        s = env.step(s, jax.random.normal(k, (n, w.action_size)))
        return s, (pre, s.info["event"], s.metrics["violations"], s.pipeline_state.time, s.metrics["fired"])

    def run(key):
        s = env.reset(jax.random.split(key, n))
        return jax.lax.scan(body, s, jax.random.split(key, steps))

    return jax.jit(run)(jax.random.PRNGKey(seed))


def test_brax_state_and_shielded_events(env_tables):
    env, tables = env_tables
    w = SupervisorWrapper(env, tables, shielded=True)
    s = w.reset(jax.random.PRNGKey(0))
    assert isinstance(s, State)
    assert s.obs.shape == (env.observation_size,) and env.action_size == 19
    assert float(s.pipeline_state.time) == 0.0
    assert set(s.metrics) >= {"violations", "mismatches", "reoriented", "fired", "interventions", "dropped",
                              "force_over_limit", "collision", "failed", "violations:LIFT_HOLD",
                              "failed_after:LIFT_HOLD"}
    assert env.params.agents == 4 and len(env.channels) == 5 * 4 + 4
    assert np.array_equal(np.asarray(s.info["des"].q), np.asarray(tables.initial))
    final, (pre, event, violations, time, fired) = _rollout(w, 4, 40, 15, seed=1)
    pre, event = np.asarray(pre), np.asarray(event)
    assert (event >= 0).sum() > 20 and np.asarray(fired).sum() > 0
    psi = np.asarray(jax.vmap(lambda q: des.psi(tables, q))(jnp.asarray(pre.reshape(-1, pre.shape[-1]))))
    plant = np.asarray(jax.vmap(lambda q: des.plant_enabled(tables, q))(jnp.asarray(pre.reshape(-1, pre.shape[-1]))))
    e = event.reshape(-1)
    fired_rows = np.flatnonzero(e >= 0)
    assert psi[fired_rows, e[fired_rows]].all() and plant[fired_rows, e[fired_rows]].all()
    assert float(np.asarray(violations).sum()) == 0.0
    # every episode (15 steps) restarts the DES at q0: the state before its first step is q0
    time = np.asarray(time)
    first = np.flatnonzero(np.isclose(time[:, 0], env.dt))            # steps whose physics clock is one step
    assert first.tolist()[:3] == [0, 15, 30]
    assert (pre[first] == np.asarray(tables.initial)).all()


@pytest.mark.slow
def test_unshielded_random_scores_violate(env_tables):
    env, tables = env_tables
    _, (_, event, violations, _, _) = _rollout(SupervisorWrapper(env, tables, shielded=False), 8, 150, 150, seed=2)
    assert float(np.asarray(violations).sum()) > 0
    _, (_, _, violations, _, _) = _rollout(SupervisorWrapper(env, tables, shielded=True), 8, 150, 150, seed=2)
    assert float(np.asarray(violations).sum()) == 0


@pytest.mark.slow
def test_domain_randomisation_wrapper_applies_unchanged(env_tables):
    """Brax's DomainRandomizationVmapWrapper swaps ``env.unwrapped.sys`` and steps ``env.unwrapped`` directly: the
    shield must be what it steps (no violation, unshielded random scores do violate) and the per-env damping
    must reach the physics (identical envs and actions diverge)."""
    env, tables = env_tables
    n, steps = 4, 60

    def randomize(sys, rng):
        scale = jnp.array([0.25, 1.0, 4.0, 16.0])[: rng.shape[0]]
        sys_v = sys.tree_replace({"dof_damping": sys.dof_damping[None, :] * scale[:, None]})   # only it batched
        in_axes = jax.tree_util.tree_map(lambda _: None, sys).tree_replace({"dof_damping": 0})
        return sys_v, in_axes

    out = {}
    for shielded in (True, False):
        w = training.wrap(SupervisorWrapper(env, tables, shielded=shielded), episode_length=steps + 10,
                          randomization_fn=lambda s: randomize(s, jax.random.split(jax.random.PRNGKey(5), n)))

        def run(key, w=w):
            s = w.reset(jnp.stack([key] * n))                       # n identical environments

            def body(s, k, w=w):
                a = jnp.broadcast_to(jax.random.normal(k, (w.action_size,)), (n, w.action_size))
                s = w.step(s, a)
                return s, s.metrics["violations"]

            return jax.lax.scan(body, s, jax.random.split(key, steps))

        s, v = jax.jit(run)(jax.random.PRNGKey(0))
        out[shielded] = (np.asarray(s.pipeline_state.q), float(np.asarray(v).sum()))
    q, violations = out[True]
    assert q.shape[0] == n and violations == 0.0
    assert np.abs(q[0] - q[3]).max() > 1e-4                         # the damping reached the physics
    assert out[False][1] > 0
    assert env.sys.dof_damping.ndim == 1                            # the original system is restored
