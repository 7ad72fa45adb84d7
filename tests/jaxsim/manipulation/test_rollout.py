"""Closed-loop rollouts under the synthesized supervisor: same seeds supervised (no violation) and not."""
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

from jaxsim.manipulation import rollout

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), *[os.pardir] * 3))


def test_bridge_matches_plant_events(loop):
    problem, _, bridge = loop
    names = [e.name for e in problem.events]
    from jaxsim.manipulation.control import COMMANDS
    from jaxsim.manipulation.detect import CHANNELS

    assert all(e >= 0 for e in np.asarray(bridge.event)), "every detection is a plant event"
    for e, c in zip(problem.events, np.asarray(bridge.command)):
        assert (c > 0) == e.controllable
        if c > 0:
            assert COMMANDS[c] == e.name
    assert set(CHANNELS) == {e.name for e in problem.events if not e.controllable}
    assert len(names) == len(set(names))


@pytest.mark.timeout(480)
def test_supervised_has_no_violations_unsupervised_does(loop, env):
    problem, tables, bridge = loop
    keys = jax.random.split(jax.random.PRNGKey(3), 16)
    builds = rollout._build.cache_info().currsize
    out = {}
    for supervised in (True, False):
        m, _ = rollout.run(env, tables, bridge, keys, 300, supervised=supervised, epsilon=0.5, rate=0.2,
                           chunk=8)
        out[supervised] = jax.tree_util.tree_map(np.asarray, m)
    assert out[True].violations.sum() == 0
    assert out[False].violations.sum() > 0
    assert out[True].commands.min() > 0 and out[False].commands.min() > 0
    # heavy exploration makes Ψ hold wanted events back: the policy then follows the supervisor (never without Ψ)
    assert out[True].guided.sum() > 0 and out[False].guided.sum() == 0
    assert rollout._build.cache_info().currsize == builds + 1       # one compiled program for both runs
    # a new supervisor of the same shapes (here Ψ enabling everything) runs in that program without a retrace
    f = rollout.compiled(env, 16, 300, epsilon=0.5, rate=0.2, chunk=8)
    traced = f._cache_size()
    everything = dataclasses.replace(tables, psi=dataclasses.replace(
        tables.psi, words=jnp.full_like(tables.psi.words, 0xFFFFFFFF)))
    m, _ = rollout.run(env, everything, bridge, keys, 300, supervised=True, epsilon=0.5, rate=0.2, chunk=8)
    assert int(np.asarray(m.violations).sum()) > 0                  # the new Ψ was used (it allows violations)
    assert f._cache_size() == traced == 1 and rollout._build.cache_info().currsize == builds + 1
    for m in out.values():
        assert m.resynced.sum() <= m.mismatches.sum() <= m.detections.sum() and m.detections.min() > 0


_SHARDED = textwrap.dedent("""
    import json, jax, numpy as np
    from jaxsim.des import compile_supervisor, des_components
    from jaxsim.manipulation import rollout
    from jaxsim.manipulation.env import ManipulationEnv
    from symsup import synthesize
    from symsup.examples.manipulation import manipulation_problem
    sup = synthesize(manipulation_problem(4))
    comps = des_components(sup.model, sup)
    tables = compile_supervisor(sup, components=comps)
    bridge = rollout.make_bridge(comps, tables)
    m, _ = rollout.run(ManipulationEnv(), tables, bridge, jax.random.split(jax.random.PRNGKey(0), 4), 100,
                       epsilon=0.0, chunk=1)
    print(json.dumps({"devices": len(jax.devices()), "shards": len(m.violations.sharding.device_set),
                      "violations": int(m.violations.sum()), "reached": np.asarray(m.reached).tolist()}))
""")


@pytest.mark.timeout(480)
def test_batch_sharded_over_two_host_devices():
    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=2", PYTHONPATH=ROOT)
    res = subprocess.run([sys.executable, "-c", _SHARDED], capture_output=True, text=True, env=env, cwd=ROOT,
                         timeout=450)
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["devices"] == 2 and out["shards"] == 2
    assert out["violations"] == 0
    assert len(out["reached"]) == 4


@pytest.mark.timeout(300)
def test_rollout_program_has_no_lapack_call(loop, env):
    """The whole rollout (policy, guide lookups, DES, physics, sharding) lowers without a LAPACK custom call,
    so it can run sharded over host devices without the deadlock of the MJX Cholesky kernels."""
    import re

    _, tables, bridge = loop
    keys = jax.random.split(jax.random.PRNGKey(0), 2)
    f = rollout.compiled(env, 2, 2, epsilon=0.3)
    hlo = f.lower(tables, bridge, jax.numpy.asarray(True), rollout.start(env, tables, keys), jax.numpy.int32(0))
    calls = set(re.findall(r"custom_call @(\w+)", hlo.as_text()))
    assert not {c for c in calls if "lapack" in c.lower() or "potrf" in c.lower() or "getrf" in c.lower()}, calls
