"""The Brax-conventional manipulation environment under the shield: Brax State and wrappers, the DES state in
info (restarted with each episode), every fired event allowed by Ψ; unshielded random scores violate."""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from brax.envs.base import State
from brax.envs.wrappers import training

from jaxsim import des
from jaxsim.manipulation.brax_env import make_env
from jaxsim.shield import SupervisorWrapper

pytestmark = pytest.mark.timeout(900)


@pytest.fixture(scope="module")
def env_tables():
    return make_env()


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
    assert set(s.metrics) >= {"violations", "mismatches", "reoriented", "fired", "interventions"}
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
    """Brax's DomainRandomizationVmapWrapper swaps ``env.unwrapped.sys`` through the shield: per-env damping."""
    env, tables = env_tables
    n = 4

    def randomize(sys, rng):
        scale = jax.vmap(lambda k: jax.random.uniform(k, (), minval=0.5, maxval=2.0))(rng)
        sys_v = jax.vmap(lambda s: sys.tree_replace({"dof_damping": sys.dof_damping * s}))(scale)
        in_axes = jax.tree_util.tree_map(lambda _: None, sys).tree_replace({"dof_damping": 0})
        return sys_v, in_axes

    w = training.wrap(SupervisorWrapper(env, tables), episode_length=20,
                      randomization_fn=lambda s: randomize(s, jax.random.split(jax.random.PRNGKey(5), n)))
    s = jax.jit(w.reset)(jax.random.split(jax.random.PRNGKey(0), n))
    step = jax.jit(w.step)
    for k in range(5):
        s = step(s, jax.random.normal(jax.random.PRNGKey(k), (n, w.action_size)))
    assert s.obs.shape == (n, env.observation_size)
    assert float(np.asarray(s.metrics["violations"]).sum()) == 0.0
    assert env.sys.dof_damping.ndim == 1            # the original system is restored after tracing
