"""The closed loop (jaxsim.rollout) on the DES environment of Wonham's Small Factory (no physics, fast): its totals
are those of stepping the wrapper by hand; the shielded flag and a new supervisor of the same shapes reuse one
compiled program; the trace is the trace function of every step; the batch pads as the sharding needs."""
from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import textwrap

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import rollout
from jaxsim.des.env import Env
from jaxsim.shield import SupervisorWrapper
from symsup.examples.textbook import small_factory
from symsup.explicit import synthesize

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir, os.pardir))
pytestmark = pytest.mark.timeout(300)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class RandomScores:
    """Random action scores; its per-step metric ``scored`` is the largest score (a value the test can redo)."""

    scale: jax.Array

    def __call__(self, env, key, state):
        a = self.scale * jax.random.normal(key, (env.action_size,))
        return a, {"scored": jnp.max(a)}


@pytest.fixture(scope="module")
def env():
    sup = synthesize(small_factory())
    return Env.from_supervisor(sup, reward={"b2": 1.0}, weights={"l1": 0.3, "l2": 0.3}, idle_weight=1.0)


def _by_hand(w, policy, key, steps):
    """The loop's definition, one Python step at a time (one environment)."""
    k_reset, k_run = jax.random.split(key)
    s = w.reset(k_reset)
    rows = []
    for t in range(steps):
        a, extra = policy(w, jax.random.fold_in(k_run, t), s)
        s = w.step(s, a)
        rows.append({**{k: float(v) for k, v in s.metrics.items()}, **{k: float(v) for k, v in extra.items()}})
    return s, rows


@pytest.mark.parametrize("shielded", [True, False])
def test_totals_are_those_of_stepping_by_hand(env, shielded):
    w = SupervisorWrapper(env, env.tables, shielded=shielded)
    policy = RandomScores(jnp.float32(1.0))
    keys = jax.random.split(jax.random.PRNGKey(7), 2)
    steps = 25
    carry, trace = rollout.run(w, policy, keys, steps, trace_fn=lambda s: s.info["event"], chunk=1)
    assert trace.shape == (2, steps)
    for i in range(2):
        final, rows = _by_hand(w, policy, keys[i], steps)
        for k in rows[0]:
            col = np.array([r[k] for r in rows], np.float32)
            nz = np.flatnonzero(col != 0)
            assert float(carry.totals.sums[k][i]) == pytest.approx(col.sum(), rel=1e-5, abs=1e-5), k
            assert float(carry.totals.maxes[k][i]) == pytest.approx(max(col.max(), 0.0)), k
            assert int(carry.totals.firsts[k][i]) == (int(nz[0]) + 1 if nz.size else -1), k
        assert np.array_equal(np.asarray(carry.state.info["des"].q[i]), np.asarray(final.info["des"].q))
    sums = carry.totals.sums
    assert float(sums["violations"].sum()) == 0 if shielded else float(sums["violations"].sum()) > 0
    assert float(sums["scored"].min()) > 0 and int(carry.totals.firsts["fired"].max()) > 0


def test_one_program_for_both_arms_and_a_new_supervisor(env):
    policy = RandomScores(jnp.float32(1.0))
    keys = jax.random.split(jax.random.PRNGKey(0), 4)
    f = rollout.compiled(4, 30, chunk=2)
    outs = {}
    for shielded in (True, False):
        w = SupervisorWrapper(env, env.tables, shielded=shielded)
        outs[shielded], _ = f(w, policy, rollout.start(w, policy, keys), jnp.int32(0))
    everything = dataclasses.replace(env.tables, psi=dataclasses.replace(
        env.tables.psi, words=jnp.full_like(env.tables.psi.words, 0xFFFFFFFF)))
    w = SupervisorWrapper(env, everything, shielded=True)
    lax, _ = f(w, RandomScores(jnp.float32(2.0)), rollout.start(w, policy, keys), jnp.int32(0))
    assert f._cache_size() == 1
    assert float(outs[True].totals.sums["violations"].sum()) == 0
    assert float(outs[False].totals.sums["violations"].sum()) > 0
    assert float(lax.totals.sums["violations"].sum()) > 0              # the new Ψ was used: it allows violations


def test_segments_continue_where_they_stopped(env):
    """Two segments of 10 steps from t0 = 0 and 10 give the totals of one of 20."""
    w = SupervisorWrapper(env, env.tables)
    policy = RandomScores(jnp.float32(1.0))
    keys = jax.random.split(jax.random.PRNGKey(3), 2)
    whole, _ = rollout.run(w, policy, keys, 20, chunk=2)
    half = rollout.compiled(2, 10, chunk=2)
    c = rollout.start(w, policy, keys)
    c, _ = half(w, policy, c, jnp.int32(0))
    c, _ = half(w, policy, c, jnp.int32(10))
    for part in ("sums", "maxes", "firsts"):
        for k, v in getattr(whole.totals, part).items():
            assert np.allclose(np.asarray(v), np.asarray(getattr(c.totals, part)[k])), (part, k)


def test_padded_batch_and_refused_shapes():
    assert rollout.padded_batch(3, 2) == 4 and rollout.padded_batch(1024, 2) == 1024
    assert rollout.padded_batch(1, 16) == 16 and rollout.padded_batch(3000, 2) == 4096
    with pytest.raises(ValueError, match="not divisible by 2 devices"):
        rollout.compiled(3, 1, devices=jax.devices() * 2)
    with pytest.raises(ValueError, match="not divisible by chunk 4"):
        rollout.compiled(6, 1, chunk=4)


def _run_programs(progs, w, policy, keys, steps, segments):
    carry = progs.start(w, policy, keys)
    placed, placed_policy = progs.place(w, policy)
    for k in range(segments):
        carry, _ = progs.segment(placed, placed_policy, carry, jnp.int32(k * steps))
    return carry


def test_programs_are_kept_and_loaded_back(env, tmp_path):
    """rollout.programs compiles both programs once, keeps them, and a later call loads them back; the loaded
    programs give the totals of rollout.run, for either arm; other static content is another program."""
    policy = RandomScores(jnp.float32(1.0))
    keys = jax.random.split(jax.random.PRNGKey(5), 4)
    sup = SupervisorWrapper(env, env.tables, shielded=True)
    first = rollout.programs(sup, policy, keys, 10, chunk=2, cache=str(tmp_path))
    again = rollout.programs(sup, policy, keys, 10, chunk=2, cache=str(tmp_path))
    assert first.loaded == () and again.loaded == ("start", "segment")
    for shielded in (True, False):
        w = SupervisorWrapper(env, env.tables, shielded=shielded)
        whole, _ = rollout.run(w, policy, keys, 20, chunk=2)
        for progs in (first, again):
            c = _run_programs(progs, w, policy, keys, 10, 2)
            for k, v in whole.totals.sums.items():
                assert np.allclose(np.asarray(v), np.asarray(c.totals.sums[k])), (shielded, k)
    other = Env.from_supervisor(synthesize(small_factory()), reward={"b2": 2.0}, weights={"l1": 0.3, "l2": 0.3},
                                idle_weight=1.0)
    assert rollout.programs(SupervisorWrapper(other, other.tables), policy, keys, 10, chunk=2,
                            cache=str(tmp_path)).loaded == ()
    assert rollout.programs(sup, policy, keys, 5, chunk=2, cache=str(tmp_path)).loaded == ()   # other steps


_RELOAD = textwrap.dedent("""
    import dataclasses, json, sys
    import jax, jax.numpy as jnp
    jax.config.update("jax_compilation_cache_dir", sys.argv[1] + "/xla")      # XLA's own cache on, shared
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    from jaxsim import rollout
    from jaxsim.des.env import Env
    from jaxsim.shield import SupervisorWrapper
    from symsup.examples.textbook import small_factory
    from symsup.explicit import synthesize

    @jax.tree_util.register_dataclass
    @dataclasses.dataclass(frozen=True)
    class RandomScores:
        scale: jax.Array

        def __call__(self, env, key, state):
            return self.scale * jax.random.normal(key, (env.action_size,)), {}

    env = Env.from_supervisor(synthesize(small_factory()), reward={"b2": 1.0}, weights={"l1": 0.3, "l2": 0.3},
                              idle_weight=1.0)
    w, policy = SupervisorWrapper(env, env.tables, shielded=False), RandomScores(jnp.float32(1.0))
    keys = jax.random.split(jax.random.PRNGKey(0), 2)
    progs = rollout.programs(w, policy, keys, 15, chunk=2, cache=sys.argv[1] + "/" + sys.argv[2])
    carry, _ = progs.segment(w, policy, progs.start(w, policy, keys), jnp.int32(0))
    print(json.dumps({"loaded": list(progs.loaded), "violations": float(carry.totals.sums["violations"].sum())}))
""")


def test_programs_load_in_a_new_process_beside_xla_s_cache(tmp_path):
    """A later process loads the programs an earlier one kept and runs them to the same totals, with XLA's
    persistent cache on beside ours; what XLA's cache gave back is not kept (it does not serialise whole: it
    would fail when loaded)."""
    runs = []
    for ours in ("one", "two", "one"):          # compiled and kept; XLA's cache answers: not kept; ours loaded
        res = subprocess.run([sys.executable, "-c", _RELOAD, str(tmp_path), ours], capture_output=True, text=True,
                             cwd=ROOT, env=dict(os.environ, PYTHONPATH=ROOT), timeout=240)
        assert res.returncode == 0, res.stderr[-2000:]
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
    assert [r["loaded"] for r in runs] == [[], [], ["start", "segment"]]
    assert len(os.listdir(tmp_path / "one" / "programs")) == 2 and not (tmp_path / "two" / "programs").exists()
    assert runs[0]["violations"] > 0 and len({r["violations"] for r in runs}) == 1
