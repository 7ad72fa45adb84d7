"""Closed-loop rollouts of the fingers scenario under its synthesized supervisor (jaxsim.rollout over the shield):
same seeds supervised (no violation) and not, one compiled program for both, sharded over host devices."""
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
from jaxsim.manipulation.brax_env import Outcome
from jaxsim.shield import SupervisorWrapper

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), *[os.pardir] * 3))


def test_event_map_matches_plant_events(loop):
    problem, fingers, _ = loop
    names = [e.name for e in problem.events]
    from jaxsim.manipulation.control import COMMANDS
    from jaxsim.manipulation.detect import CHANNELS

    assert all(e >= 0 for e in np.asarray(fingers.events.event)), "every detection is a plant event"
    for e, c in zip(problem.events, np.asarray(fingers.events.command)):
        assert (c > 0) == e.controllable
        if c > 0:
            assert COMMANDS[c] == e.name
    assert set(CHANNELS) == {e.name for e in problem.events if not e.controllable}
    assert len(names) == len(set(names))


@pytest.mark.timeout(480)
def test_supervised_has_no_violations_unsupervised_does(loop):
    problem, fingers, _ = loop
    policy = fingers.policy(epsilon=0.5, rate=0.2)
    keys = jax.random.split(jax.random.PRNGKey(3), 16)
    builds = rollout._build.cache_info().currsize
    out = {}
    for supervised in (True, False):
        carry, _ = rollout.run(SupervisorWrapper(fingers, fingers.tables, shielded=supervised), policy, keys, 300,
                               chunk=8)
        out[supervised] = Outcome.of(carry.totals)
    assert out[True].violations.sum() == 0
    assert out[False].violations.sum() > 0
    assert out[True].commands.min() > 0 and out[False].commands.min() > 0
    # heavy exploration makes Ψ hold wanted events back: the policy then follows the supervisor (never without Ψ)
    assert out[True].guided.sum() > 0 and out[False].guided.sum() == 0
    assert rollout._build.cache_info().currsize == builds + 1       # one compiled program for both runs
    # a new supervisor of the same shapes (here Ψ enabling everything) runs in that program without a retrace
    f = rollout.compiled(16, 300, chunk=8)
    traced = f._cache_size()
    everything = dataclasses.replace(fingers.tables, psi=dataclasses.replace(
        fingers.tables.psi, words=jnp.full_like(fingers.tables.psi.words, 0xFFFFFFFF)))
    carry, _ = rollout.run(SupervisorWrapper(fingers, everything), policy, keys, 300, chunk=8)
    assert int(Outcome.of(carry.totals).violations.sum()) > 0       # the new Ψ was used (it allows violations)
    assert f._cache_size() == traced == 1 and rollout._build.cache_info().currsize == builds + 1
    for m in out.values():
        assert m.resynced.sum() <= m.mismatches.sum() <= m.detections.sum() and m.detections.min() > 0
        # each violation is some specification's: per environment, the per-specification counts cover the total
        specs = [n for n, plant in zip(fingers.components.names, np.asarray(fingers.tables.plant)) if not plant]
        assert sorted(m.spec_violations) == sorted(specs)
        per_env = sum(m.spec_violations.values())
        assert ((per_env > 0) == (m.violations > 0)).all() and (per_env >= m.violations).all()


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
