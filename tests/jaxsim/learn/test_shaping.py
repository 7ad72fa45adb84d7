"""Potential-based shaping from the closed loop: Φ = −d by hand on the Small Factory, the telescoping identity
along random trajectories, and the wrapper's reward."""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.des import paths
from jaxsim.des.env import Env
from jaxsim.learn.shaping import Potential, potential, shaping_reward
from jaxsim.shield import SupervisorWrapper
from symsup.explicit import synthesize
from symsup.examples.textbook import small_factory


@pytest.fixture(scope="module")
def env():
    return Env.from_supervisor(synthesize(small_factory()), reward={"b2": 1.0}, weights={"l1": 0.1, "l2": 0.1},
                               idle_weight=1.0)


def test_potential_is_minus_the_closed_loop_distance_to_progress(env):
    """Φ(q) = −d(q) to the states where b2 (M2 finishes: the rewarded event) is allowed; checked against a
    breadth-first search of the closed loop written here."""
    phi = potential(env.tables, env.sizes, env.event_names, progress=("b2",))
    loop = paths.closed_loop(env.tables, env.sizes)
    b2 = env.event_names.index("b2")
    index = {tuple(s): i for i, s in enumerate(loop.states.tolist())}
    succ = {i: set() for i in range(len(index))}
    for s, d in zip(loop.src.tolist(), loop.dst.tolist()):
        succ[s].add(d)
    for i, state in enumerate(loop.states.tolist()):
        frontier, seen, dist = {i}, {i}, 0
        while not any(loop.allowed[j, b2] for j in frontier):
            frontier = {k for j in frontier for k in succ[j]} - seen
            seen |= frontier
            dist += 1
        assert float(phi(jnp.asarray(state, jnp.int32))) == -dist, state
    q0 = jnp.asarray(env.tables.initial, jnp.int32)
    assert float(phi(q0)) == -3.0              # a1, b1 (buffer full), a2: then M2 works and may finish
    assert float(phi.outside) == -(float(-phi.values.min()) + 1)


def test_marked_states_are_the_targets_without_progress_events(env):
    phi = potential(env.tables, env.sizes, env.event_names)
    assert float(phi(jnp.asarray(env.tables.initial, jnp.int32))) == 0.0     # q0 is marked
    assert float(phi.values.min()) < 0.0
    with pytest.raises(ValueError, match="not in the model: nope"):
        potential(env.tables, env.sizes, env.event_names, progress=("nope",))


def test_shaped_and_unshaped_returns_differ_by_the_telescoping_term(env):
    """Σ_t γ^t (r_t + F_t) − Σ_t γ^t r_t = γ^T Φ(q_T) − Φ(q_0) for any trajectory (no episode ends inside)."""
    gamma, steps = 0.9, 60
    phi = potential(env.tables, env.sizes, env.event_names, progress=("b2",), scale=0.5)
    plain = SupervisorWrapper(env, env.tables, shielded=False, violation_penalty=1.0)
    shaped = SupervisorWrapper(env, env.tables, shielded=False, violation_penalty=1.0, potential=phi,
                               discount=gamma)

    def rollout(w, key):
        def body(s, k):
            s = w.step(s, jax.random.normal(k, (w.action_size,)))
            return s, (s.reward, s.info["des"].q)
        s0 = w.reset(key)
        _, (r, q) = jax.lax.scan(body, s0, jax.random.split(key, steps))
        return r, q, s0.info["des"].q

    disc = gamma ** jnp.arange(steps)
    for seed in range(5):
        key = jax.random.PRNGKey(seed)
        r0, q, q0 = jax.jit(rollout, static_argnums=0)(plain, key)
        r1, q1, _ = jax.jit(rollout, static_argnums=0)(shaped, key)
        assert np.array_equal(np.asarray(q), np.asarray(q1))                  # shaping changes no transition
        assert not np.allclose(np.asarray(r0), np.asarray(r1))
        lhs = float(jnp.sum(disc * r1) - jnp.sum(disc * r0))
        rhs = float(gamma ** steps * phi(q[-1]) - phi(q0))
        assert lhs == pytest.approx(rhs, abs=1e-4)


def test_shaping_reward_ends_with_the_episode():
    phi = Potential(codes=jnp.array([0, 1], jnp.int32), strides=jnp.array([1], jnp.int32),
                    values=jnp.array([0.0, -2.0]), outside=jnp.float32(-3.0))
    q0, q1, q5 = (jnp.array([k], jnp.int32) for k in (0, 1, 5))
    assert float(shaping_reward(phi, q1, q0, jnp.float32(0), 0.5)) == 2.0      # 0.5·0 − (−2)
    assert float(shaping_reward(phi, q0, q1, jnp.float32(0), 0.5)) == -1.0     # 0.5·(−2) − 0
    assert float(shaping_reward(phi, q0, q1, jnp.float32(1), 0.5)) == 0.0      # done: Φ(q′) not counted
    assert float(shaping_reward(phi, q0, q5, jnp.float32(0), 0.5)) == -1.5     # outside the loop
