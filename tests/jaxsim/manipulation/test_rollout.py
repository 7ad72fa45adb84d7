"""Closed-loop rollouts of the fingers scenario under its synthesized supervisor (jaxsim.rollout over the shield):
same seeds supervised (no violation, no physical failure) and not, one compiled program for both, sharded over
host devices; and (slow) the six- and eight-finger scenes under their supervisors."""
import json
import os
import subprocess
import sys
import textwrap

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import rollout
from jaxsim.manipulation import control, detect, failures
from jaxsim.manipulation.brax_env import Outcome
from jaxsim.shield import SupervisorWrapper

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), *[os.pardir] * 3))


def test_event_map_matches_plant_events(loop):
    problem, fingers, _ = loop
    names = [e.name for e in problem.events]
    commands, channels = control.commands(4), detect.channels(4)
    assert all(e >= 0 for e in np.asarray(fingers.events.event)), "every detection is a plant event"
    for e, c in zip(problem.events, np.asarray(fingers.events.command)):
        assert (c > 0) == e.controllable
        if c > 0:
            assert commands[c] == e.name
    assert set(channels) == {e.name for e in problem.events if not e.controllable}
    assert [names[k] for k in np.asarray(fingers.events.event)] == list(channels)
    partner = np.asarray(fingers.events.partner)
    for a, b in [(f"contact_made_{i}", f"contact_break_{i}") for i in range(1, 5)] + [("force_closure",
                                                                                       "no_force_closure")]:
        assert partner[channels.index(a)] == channels.index(b) and partner[channels.index(b)] == channels.index(a)
    assert (partner >= 0).sum() == 10
    assert len(names) == len(set(names))


EPSILON, RATE, ENVS, STEPS, SEED = 0.3, 0.1, 8, 300, 3
"""The closed-loop runs of this module: 8 environments × 300 steps under the scripted policy with exploration
ε = 0.3 at rate 0.1, the seed the earlier version of this test used (3). Seed 0 shows the same contrast of
failures (supervised none, unsupervised 3 of 8 environments) but no guided step."""


@pytest.fixture(scope="module")
def arms(loop):
    """The same seeds supervised and not, one compiled program for both: (Outcome by shielded flag, the build
    count before, the policy, the keys)."""
    problem, fingers, _ = loop
    policy = fingers.policy(epsilon=EPSILON, rate=RATE)
    keys = jax.random.split(jax.random.PRNGKey(SEED), ENVS)
    builds = rollout._build.cache_info().currsize
    out = {}
    for supervised in (True, False):
        carry, _ = rollout.run(SupervisorWrapper(fingers, fingers.tables, shielded=supervised), policy, keys, STEPS,
                               chunk=ENVS)
        out[supervised] = Outcome.of(carry.totals)
    return out, builds, policy, keys


@pytest.mark.timeout(600)
def test_supervised_has_no_violations_unsupervised_does(loop, arms):
    problem, fingers, _ = loop
    out, builds, policy, keys = arms
    assert out[True].violations.sum() == 0
    assert out[False].violations.sum() > 0
    assert out[True].commands.min() > 0 and out[False].commands.min() > 0
    # exploration makes Ψ hold wanted events back: the policy then follows the supervisor (never without Ψ)
    assert out[True].guided.sum() > 0 and out[False].guided.sum() == 0
    assert rollout._build.cache_info().currsize == builds + 1       # one compiled program for both runs
    # a new supervisor of the same shapes (here Ψ enabling everything) runs in that program without a retrace
    f = rollout.compiled(ENVS, STEPS, chunk=ENVS)
    traced = f._cache_size()
    everything = dataclasses.replace(fingers.tables, psi=dataclasses.replace(
        fingers.tables.psi, words=jnp.full_like(fingers.tables.psi.words, 0xFFFFFFFF)))
    carry, _ = rollout.run(SupervisorWrapper(fingers, everything), policy, keys, STEPS, chunk=ENVS)
    assert int(Outcome.of(carry.totals).violations.sum()) > 0       # the new Ψ was used (it allows violations)
    assert f._cache_size() == traced == 1 and rollout._build.cache_info().currsize == builds + 1
    specs = [n for n, plant in zip(fingers.components.names, np.asarray(fingers.tables.plant)) if not plant]
    assert "LIFT_HOLD" in specs
    for m in out.values():
        assert m.resynced.sum() <= m.mismatches.sum() <= m.detections.sum() and m.detections.min() > 0
        # each violation is some specification's: per environment, the per-specification counts cover the total
        assert sorted(m.spec_violations) == sorted(specs) == sorted(m.failed_after)
        per_env = sum(m.spec_violations.values())
        assert ((per_env > 0) == (m.violations > 0)).all() and (per_env >= m.violations).all()


@pytest.mark.timeout(600)
def test_supervised_has_no_physical_failure_unsupervised_does(arms):
    """The same seeds and exploration: under the supervisor no environment drops the object, overloads a
    fingertip or collides; without it some do (measured: 4 of 8 environments, 6 drops and an overload, 6 of
    them within the window after a LIFT_HOLD violation), and each failure attributed to a specification follows
    one of its violations."""
    out, *_ = arms
    sup, free = out[True], out[False]
    assert sorted(sup.failures) == sorted(failures.KINDS)
    assert not sup.failed.any(), {k: v.tolist() for k, v in sup.failures.items()}
    assert all(v.sum() == 0 for v in sup.failed_after.values())
    assert sup.mismatches.sum() <= 1e-3 * sup.detections.sum()
    assert sup.reached.any()
    assert free.failed.any()
    total = sum(free.failures.values())
    assert (total > 0).tolist() == free.failed.tolist()
    for spec, after in free.failed_after.items():
        assert (after <= total).all(), spec
        assert ((after == 0) | (free.spec_violations[spec] > 0)).all(), spec
    assert free.failed_after["LIFT_HOLD"].sum() > 0                  # the reason for the specification


@pytest.mark.slow
@pytest.mark.timeout(1200)
@pytest.mark.parametrize("agents", [6, 8])
def test_many_fingers_under_their_supervisors(agents):
    """Six and eight fingers (two agents on some faces) under the supervisors synthesized for them (closed loops
    of 3.5e7 and 6.0e9 states: the policy has no guide), with exploration: no violation, no physical failure,
    model mismatches at most 0.1% of the detections (measured, seed 0: none; 3 of 4 environments reach the goal
    in 300 steps)."""
    from jaxsim.manipulation.model import Params
    from jaxsim.manipulation.scenario import Fingers, compile_tables, fingers_problem
    from symsup import synthesize

    problem = fingers_problem(agents)
    fingers = Fingers(problem, *compile_tables(synthesize(problem)), params=Params(agents=agents))
    policy = fingers.policy(epsilon=EPSILON, rate=RATE)
    assert policy.guide is None                                  # too large to list
    keys = jax.random.split(jax.random.PRNGKey(0), 4)
    carry, _ = rollout.run(SupervisorWrapper(fingers, fingers.tables), policy, keys, STEPS, chunk=4)
    m = Outcome.of(carry.totals)
    assert m.violations.sum() == 0, {k: v.tolist() for k, v in m.spec_violations.items()}
    assert not m.failed.any(), {k: v.tolist() for k, v in m.failures.items()}
    assert m.detections.min() > 0 and m.commands.min() > 0
    assert m.mismatches.sum() <= 1e-3 * m.detections.sum(), (m.mismatches.tolist(), m.detections.tolist())
    assert m.reached.any()


_SHARDED = textwrap.dedent("""
    import json, jax, numpy as np
    from jaxsim import make, rollout
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.shield import SupervisorWrapper
    env = make("fingers")
    carry, _ = rollout.run(SupervisorWrapper(env, env.tables), env.policy(),
                           jax.random.split(jax.random.PRNGKey(0), 4), 100, chunk=1)
    m = Outcome.of(carry.totals)
    print(json.dumps({"devices": len(jax.devices()),
                      "shards": len(carry.totals.sums["violations"].sharding.device_set),
                      "violations": int(m.violations.sum()), "reached": m.reached.tolist()}))
""")


@pytest.mark.timeout(480)
def test_batch_sharded_over_two_host_devices(tmp_path):
    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=2", PYTHONPATH=ROOT,
               SYMSUP_CACHE_DIR=str(tmp_path))
    res = subprocess.run([sys.executable, "-c", _SHARDED], capture_output=True, text=True, env=env, cwd=ROOT,
                         timeout=450)
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["devices"] == 2 and out["shards"] == 2
    assert out["violations"] == 0
    assert len(out["reached"]) == 4


@pytest.mark.timeout(300)
def test_rollout_program_has_no_lapack_call(loop):
    """The whole rollout (policy, guide lookups, shield, DES, physics, sharding) lowers without a LAPACK custom
    call, so it can run sharded over host devices without the deadlock of the MJX Cholesky kernels."""
    import re

    _, fingers, policy = loop
    keys = jax.random.split(jax.random.PRNGKey(0), 2)
    w = SupervisorWrapper(fingers, fingers.tables)
    f = rollout.compiled(2, 2, trace_fn=fingers.trace)
    hlo = f.lower(w, policy, rollout.start(w, policy, keys), jax.numpy.int32(0))
    calls = set(re.findall(r"custom_call @(\w+)", hlo.as_text()))
    assert not {c for c in calls if "lapack" in c.lower() or "potrf" in c.lower() or "getrf" in c.lower()}, calls


def test_the_scenario_s_fingerprint_is_what_its_programs_are_made_of(loop):
    """A kept rollout program is found again by the env's content: equal for an env built anew from the same
    supervisor, also with another synthesis summary (its time differs in every run), changed by one physical
    parameter (baked into the MJX system) or another supervisor's tables."""
    from jaxsim.cache import fingerprint
    from jaxsim.manipulation.model import Params
    from jaxsim.manipulation.scenario import Fingers

    problem, fingers, _ = loop
    comps, tables, summary = fingers.components, fingers.tables, fingers.synthesis
    before = fingerprint(fingers)
    timed = dict(summary, synthesis_seconds=summary.get("synthesis_seconds", 0.0) + 1.0)
    assert fingerprint(Fingers(problem, comps, tables, timed)) == fingerprint(fingers) == before
    assert fingerprint(Fingers(problem, comps, tables, summary, params=Params(agents=4, friction=0.7))) != before
    everything = dataclasses.replace(tables, psi=dataclasses.replace(
        tables.psi, words=np.full_like(np.asarray(tables.psi.words), 0xFFFFFFFF)))
    assert fingerprint(Fingers(problem, comps, everything, summary)) != before
