"""The transport scenario in closed loop (jaxsim.rollout over the shield): the same seeds supervised (no violation,
no mismatch, no physical failure, every object at its goal) and not, in one compiled program that a new
supervisor of the same shapes reuses; the explicit engine's supervisor as the shield of the same states; the
environment's sizes and its CIF model."""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import symsup
from jaxsim import rollout
from jaxsim.des import runtime
from jaxsim.shield import SupervisorWrapper
from jaxsim.transport.env import Outcome
from jaxsim.transport.scenario import transport
from symsup.examples.transport import transport_problem

pytestmark = pytest.mark.timeout(600)

ROBOTS, ENVS, STEPS, SEED, EPSILON = 4, 16, 240, 0, 0.3
"""16 environments × 240 steps of four robots under the scripted policy with exploration ε = 0.3 (seed 0)."""


@pytest.fixture(scope="module")
def env():
    return transport(ROBOTS, cache="")


@pytest.fixture(scope="module")
def explicit():
    """The explicit engine's supervisor of the same model, and the scenario built on it."""
    sup = symsup.synthesize(transport_problem(ROBOTS), method="explicit")
    return sup, transport(ROBOTS, supervisor=sup, cache="")


@pytest.fixture(scope="module")
def arms(env):
    """The same seeds supervised and not: (Outcome by shielded flag, the build count before, policy, keys, the
    final carry by shielded flag)."""
    policy = env.policy(epsilon=EPSILON)
    keys = jax.random.split(jax.random.PRNGKey(SEED), ENVS)
    builds = rollout._build.cache_info().currsize
    out, carries = {}, {}
    for shielded in (True, False):
        carry, _ = rollout.run(SupervisorWrapper(env, env.tables, shielded=shielded), policy, keys, STEPS,
                               chunk=ENVS)
        out[shielded], carries[shielded] = Outcome.of(carry.totals), carry
    return out, builds, policy, keys, carries


def test_supervised_loop_brings_every_object_to_its_goal(env, arms):
    out, *_ = arms
    sup = out[True]
    assert sup.violations.sum() == 0, {k: v.tolist() for k, v in sup.spec_violations.items()}
    assert sup.mismatches.sum() == 0                    # the physics never reported what the model forbids
    assert not sup.failed.any(), {k: v.tolist() for k, v in sup.failures.items()}
    assert sup.reached.all(), sup.reached.tolist()
    assert not sup.blocked.any()
    assert (sup.commands > 0).all() and (sup.detections > 0).all()
    assert (sup.turn < env.params.lost_angle).all(), sup.turn.tolist()


def test_unsupervised_loop_violates_and_fails(arms):
    """The same seeds without Ψ (measured, seed 0: violations in every environment, a lost object in 2 of 16,
    no model mismatch: what the supervised loop never has)."""
    out, *_ = arms
    free = out[False]
    assert free.violations.sum() > 0 and (free.violations > 0).mean() > 0.5
    assert free.failed.any()
    assert (free.violations[free.failed] > 0).all()         # no environment fails without a violation
    total = sum(free.failures.values())
    for spec, after in free.failed_after.items():          # a failure is attributed to a violation before it
        assert (after <= total).all(), spec
        assert ((after == 0) | (free.spec_violations[spec] > 0)).all(), spec
    assert sum(after.sum() for after in free.failed_after.values()) > 0


def test_violations_are_counted_per_specification(env, arms):
    out, *_ = arms
    specs = [a.name for a in env.problem.specs]
    for m in out.values():
        assert sorted(m.spec_violations) == sorted(specs) == sorted(m.failed_after)
        per_env = sum(m.spec_violations.values())
        assert ((per_env > 0) == (m.violations > 0)).all() and (per_env >= m.violations).all()
        assert (m.resynced <= m.mismatches).all() and (m.mismatches <= m.detections).all()


def test_one_program_for_both_arms_and_a_new_supervisor(env, arms):
    out, builds, policy, keys, _ = arms
    assert rollout._build.cache_info().currsize == builds + 1
    f = rollout.compiled(ENVS, STEPS, chunk=ENVS)
    assert f._cache_size() == 1
    # a supervisor of the same shapes (Ψ enabling every event) runs in that program: no retrace
    everything = dataclasses.replace(env.tables, psi=dataclasses.replace(
        env.tables.psi, words=jnp.full_like(env.tables.psi.words, 0xFFFFFFFF)))
    carry, _ = rollout.run(SupervisorWrapper(env, everything, shielded=True), policy, keys, STEPS, chunk=ENVS)
    lax = Outcome.of(carry.totals)
    assert lax.violations.sum() > 0                     # the new Ψ was the one used: it allows violations
    assert f._cache_size() == 1 and rollout._build.cache_info().currsize == builds + 1


def test_explicit_supervisor_is_the_same_shield(env, explicit):
    """On every state of the closed loop the explicit engine's tables allow exactly the events the symbolic
    engine's allow (Ψ ∧ plant-enabled), and both name the same states."""
    sup, ex = explicit
    assert ex.synthesis["controlled_states"] == env.synthesis["controlled_states"] == sup.controlled_states
    assert ex.components.names == env.components.names and ex.components.events == env.components.events
    rows = sup.state_tuples()
    q = jnp.asarray(env.components.des_states(rows), jnp.int32)
    np.testing.assert_array_equal(np.asarray(q), np.asarray(ex.components.des_states(rows)))
    allowed = jax.jit(jax.vmap(lambda t, x: runtime.plant_enabled(t, x) & runtime.psi(t, x), in_axes=(None, 0)))
    mine, theirs = np.asarray(allowed(env.tables, q)), np.asarray(allowed(ex.tables, q))
    np.testing.assert_array_equal(mine, theirs)
    controllable = np.asarray(env.tables.controllable)
    plant = np.asarray(jax.jit(jax.vmap(runtime.plant_enabled, in_axes=(None, 0)))(env.tables, q))
    assert (plant & ~mine)[:, controllable].any()       # Ψ does hold controllable events back
    names = list(env.components.events)
    for k in range(0, len(rows), max(1, len(rows) // 50)):
        row = rows[k].tolist()
        for e in np.flatnonzero(controllable):
            assert bool(mine[k, e]) == sup.enabled(names[e], row), (k, names[e])


def test_sizes(env, arms):
    """Observation: the object's pose error and velocity (6), per robot position and velocity (4 · 4), the
    smallest gap (1), one-hot q_c (Σ |Q_c|), the allowed mask (n_c); action: one score per action event and
    idle. The action events are the model's controllable events: 4 · (dock, undock) + push + stop = 10."""
    carries = arms[-1]
    n_c = env.num_action_events
    assert n_c == 10
    names = [env.components.events[e] for e in np.asarray(env.action_events)]
    assert set(names) == {e.name for e in env.problem.events if e.controllable}
    assert env.action_size == n_c + 1
    hot = sum(a.num_states for a in env.problem.components)
    assert int(np.sum(env.sizes)) == hot
    assert env.observation_size == 6 + 4 * 4 + 1 + hot + n_c
    for shielded, carry in carries.items():
        assert carry.state.obs.shape == (ENVS, env.observation_size)
        w = SupervisorWrapper(env, env.tables, shielded=shielded)
        allowed = np.asarray(jax.vmap(w.allowed)(carry.state.info["des"].q))
        np.testing.assert_array_equal(np.asarray(carry.state.obs[:, -n_c:]) > 0.5, allowed)


def test_cif_model_has_the_same_supervisor(env, tmp_path):
    from symsup.cif import load

    path = tmp_path / "transport.cif"
    path.write_text(env.cif(), encoding="ascii")
    model = load(path)
    for method in ("symbolic", "explicit"):
        sup = symsup.synthesize(model, method=method)
        assert (sup.controlled_states, sup.controlled_transitions) == (
            env.synthesis["controlled_states"], env.synthesis["controlled_transitions"]), method
