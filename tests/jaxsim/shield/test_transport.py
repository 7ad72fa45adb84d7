"""The transport environment under the shield and Brax's training wrappers: Brax State, the DES restarted with
every episode, every fired event allowed by plant ∧ Ψ, no violation shielded; unshielded random scores
violate."""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from brax.envs.base import State
from brax.envs.wrappers import training

from jaxsim import des
from jaxsim.shield import SupervisorWrapper
from jaxsim.transport.scenario import transport

pytestmark = pytest.mark.timeout(900)


@pytest.fixture(scope="module")
def env():
    return transport(3, cache="")


def _rollout(w, n: int, steps: int, episode_length: int, seed: int):
    """Auto-resetting environments with random scores; per step the DES state before it (after a reset), the
    event fired, the violations and the pipeline clock."""
    env = training.wrap(w, episode_length=episode_length)

    def body(s, k):
        pre = jax.vmap(lambda x: w.env.begin(x, w.tables).info["des"].q)(s)
        s = env.step(s, jax.random.normal(k, (n, w.action_size)))
        return s, (pre, s.info["event"], s.metrics["violations"], s.pipeline_state.time)

    def run(key):
        s = env.reset(jax.random.split(key, n))
        return jax.lax.scan(body, s, jax.random.split(key, steps))

    return jax.jit(run)(jax.random.PRNGKey(seed))


def test_brax_state_and_shielded_events(env):
    w = SupervisorWrapper(env, env.tables, shielded=True)
    s = w.reset(jax.random.PRNGKey(0))
    assert isinstance(s, State)
    assert s.obs.shape == (env.observation_size,)
    assert env.action_size == env.num_action_events + 1
    assert set(s.metrics) >= {"violations", "mismatches", "reached", "completed", "turn", "lost", "collision",
                              "failed", "violations:QUORUM", "failed_after:NEAR_STOP", "interventions"}
    final, (pre, event, violations, time) = _rollout(w, 4, 60, 25, seed=1)
    pre, event = np.asarray(pre), np.asarray(event)
    assert (event >= 0).sum() > 20
    flat = jnp.asarray(pre.reshape(-1, pre.shape[-1]))
    psi = np.asarray(jax.vmap(lambda q: des.psi(env.tables, q))(flat))
    plant = np.asarray(jax.vmap(lambda q: des.plant_enabled(env.tables, q))(flat))
    e = event.reshape(-1)
    rows = np.flatnonzero(e >= 0)
    assert psi[rows, e[rows]].all() and plant[rows, e[rows]].all()
    assert float(np.asarray(violations).sum()) == 0.0
    time = np.asarray(time)
    first = np.flatnonzero(np.isclose(time[:, 0], env.dt))          # the first step of each 25-step episode
    assert first.tolist()[:3] == [0, 25, 50]
    assert (pre[first] == np.asarray(env.tables.initial)).all()


@pytest.mark.slow
def test_unshielded_random_scores_violate(env):
    _, (_, _, violations, _) = _rollout(SupervisorWrapper(env, env.tables, shielded=False), 8, 150, 150, seed=2)
    assert float(np.asarray(violations).sum()) > 0
