"""The shield (jaxsim.shield.SupervisorWrapper) over the DES environment of Wonham's Small Factory: masking,
no-op, DES state advance, violation counting, automatic resets, jit/vmap purity, no recompilation, and the
exact optimum of the closed loop (against a brute force over every deterministic stationary policy)."""
from __future__ import annotations

import dataclasses
import itertools

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from brax.envs.base import State
from brax.envs.wrappers import training

from jaxsim import des
from jaxsim.des.env import Env, closed_loop_mdp, optimal_return
from jaxsim.shield import CountingWrapper, SupervisorWrapper, Tally, select_event
from symsup.explicit import synthesize as explicit_synthesize
from symsup.examples.textbook import small_factory
from symsup.synthesis import synthesize

pytestmark = pytest.mark.timeout(300)


@pytest.fixture(scope="module")
def sup():
    return explicit_synthesize(small_factory())


def make(sup, weights=None, idle_weight=1.0, **kw) -> Env:
    w = {"l1": 0.1, "l2": 0.1} if weights is None else weights
    return Env.from_supervisor(sup, reward={"b2": 1.0}, weights=w, idle_weight=idle_weight, **kw)


def frozen(sup) -> Env:
    """No uncontrollable event ever fires: a step is exactly the controllable event chosen."""
    return make(sup, weights={e: 0.0 for e in ("b1", "l1", "b2", "l2")}, idle_weight=1.0)


def scores(env: Env, favour: list[str]) -> jnp.ndarray:
    """A score vector ranking ``favour`` first (in order), the rest below, the idle score last of all."""
    names = [env.event_names[e] for e in np.asarray(env.action_events)]
    a = np.full(env.action_size, -1.0, np.float32)
    for rank, n in enumerate(favour):
        a[names.index(n)] = 1.0 - 0.1 * rank
    a[-1] = -2.0
    return jnp.asarray(a)


def ev(env: Env, name: str) -> int:
    return env.event_names.index(name)


# -- selection -----------------------------------------------------------------------------------------------------
def test_select_event_masks_and_idles():
    events = jnp.array([4, 7, 9], jnp.int32)
    a = jnp.array([3.0, 2.0, 1.0, 0.0])
    assert int(select_event(a, jnp.array([True, True, True]), events, idle=True)) == 4
    assert int(select_event(a, jnp.array([False, True, True]), events, idle=True)) == 7   # masked
    assert int(select_event(a, jnp.array([False, False, False]), events, idle=True)) == -1  # nothing enabled
    assert int(select_event(a, jnp.array([False, False, False]), events, idle=False)) == -1
    assert int(select_event(jnp.array([2.0, 2.0, 1.0, 0.0]), jnp.array([True, True, True]), events,
                            idle=True)) == 4                                     # a tie: the first event
    tie = jnp.array([3.0, 2.0, 1.0, 3.0])                                        # the idle score ties the best
    assert int(select_event(tie, jnp.array([True, True, True]), events, idle=True)) == -1
    assert int(select_event(tie, jnp.array([False, True, True]), events, idle=True)) == -1   # beats the allowed
    idle_wins = jnp.array([3.0, 2.0, 1.0, 5.0])
    assert int(select_event(idle_wins, jnp.array([True, True, True]), events, idle=True)) == -1
    assert int(select_event(idle_wins[:3], jnp.array([True, True, True]), events, idle=False)) == 4


# -- masking, violations, no-op, DES state -------------------------------------------------------------------------
def test_shield_masks_the_disabled_event_and_baseline_violates(sup):
    env = frozen(sup)
    q0 = des.init(env.tables).q
    psi = np.asarray(des.psi(env.tables, q0))
    plant = np.asarray(des.plant_enabled(env.tables, q0))
    a2 = ev(env, "a2")
    assert plant[a2] and not psi[a2], "at q0 the buffer is empty: the plant can start M2, Ψ forbids it"
    a = scores(env, ["a2", "a1"])
    shielded = SupervisorWrapper(env, env.tables, shielded=True)
    s = shielded.step(shielded.reset(jax.random.PRNGKey(0)), a)
    assert int(s.info["event"]) == ev(env, "a1")
    assert float(s.metrics["interventions"]) == 1.0 and float(s.metrics["violations"]) == 0.0
    assert np.array_equal(np.asarray(s.info["des"].q), np.asarray(env.tables.next)[np.arange(4), q0, ev(env, "a1")])
    unshielded = SupervisorWrapper(env, env.tables, shielded=False, violation_penalty=2.5)
    u = unshielded.step(unshielded.reset(jax.random.PRNGKey(0)), a)
    assert int(u.info["event"]) == a2
    assert float(u.metrics["violations"]) == 1.0 and int(u.info["violations_total"]) == 1
    assert float(u.metrics["violated"]) == 1.0 and float(u.metrics["interventions"]) == 0.0
    assert float(u.reward) == -2.5
    legal = unshielded.step(unshielded.reset(jax.random.PRNGKey(0)), scores(env, ["a1"]))
    assert float(legal.metrics["violations"]) == 0.0 and float(legal.reward) == 0.0   # no violation: no penalty
    plain = SupervisorWrapper(env, env.tables, shielded=False)                   # no penalty unless asked for
    assert float(plain.step(plain.reset(jax.random.PRNGKey(0)), a).reward) == 0.0
    for flag, event in ((np.int32(1), "a1"), (np.int32(0), "a2")):              # a 0/1 flag, as from a batch
        w = SupervisorWrapper(env, env.tables, shielded=flag)
        assert int(w.step(w.reset(jax.random.PRNGKey(0)), a).info["event"]) == ev(env, event), flag
    # the observation ends with the mask the wrapper used
    n = env.num_action_events
    names = [env.event_names[e] for e in np.asarray(env.action_events)]
    r = shielded.reset(jax.random.PRNGKey(0))
    assert np.asarray(r.obs[-n:]).tolist() == [float(psi[ev(env, k)] and plant[ev(env, k)]) for k in names]
    assert np.asarray(unshielded.reset(jax.random.PRNGKey(0)).obs[-n:]).tolist() == \
        [float(plant[ev(env, k)]) for k in names]
    # after a step too, at the new state, and along a random walk
    walk = make(sup)
    for arm in (SupervisorWrapper(walk, walk.tables), SupervisorWrapper(walk, walk.tables, shielded=False)):
        st = arm.reset(jax.random.PRNGKey(1))
        for t in range(30):
            st = arm.step(st, jax.random.normal(jax.random.PRNGKey(t), (arm.action_size,)))
            q = st.info["des"].q
            ok = np.asarray(des.plant_enabled(walk.tables, q)) & (np.asarray(des.psi(walk.tables, q))
                                                                  | (not arm.shielded))
            assert np.asarray(st.obs[-n:]).tolist() == [float(ok[ev(walk, k)]) for k in names]


def test_no_op_when_nothing_is_enabled(sup):
    env = frozen(sup)
    words = jnp.zeros_like(env.tables.psi.words)      # Ψ disables every controllable event everywhere
    tables = dataclasses.replace(env.tables, psi=dataclasses.replace(env.tables.psi, words=words))
    w = SupervisorWrapper(env, tables)
    s = w.reset(jax.random.PRNGKey(0))
    assert not np.asarray(s.obs[-env.num_action_events:]).any()
    for _ in range(3):
        s = w.step(s, jnp.ones(env.action_size))   # every score high, the idle score too
        assert int(s.info["event"]) == -1
        assert float(s.metrics["fired"]) == 0.0
        assert np.array_equal(np.asarray(s.info["des"].q), np.asarray(env.tables.initial))


def test_des_state_advances_by_the_fired_event_then_the_drawn_one(sup):
    env = make(sup, weights={"b1": 1.0, "l1": 1.0, "b2": 1.0, "l2": 1.0}, idle_weight=0.0)
    w = SupervisorWrapper(env, env.tables)
    nxt = np.asarray(env.tables.next)
    s = w.reset(jax.random.PRNGKey(1))
    s1 = w.step(s, scores(env, ["a1"]))
    q1 = nxt[np.arange(4), np.asarray(s.info["des"].q), ev(env, "a1")]
    # with no idle weight, M1 working must finish or break in the same step: b1 or l1 from q1
    after = [nxt[np.arange(4), q1, ev(env, u)].tolist() for u in ("b1", "l1")]
    assert np.asarray(s1.info["des"].q).tolist() in after
    assert float(s1.metrics["fired"]) == 2.0


def test_the_idle_score_idles_and_is_no_intervention(sup):
    """The idle score above every allowed one: no event fires, and Ψ changed nothing (the plant's own choice
    idles too), so it is no intervention."""
    env = frozen(sup)
    a = scores(env, ["a2", "a1"]).at[-1].set(5.0)
    for shielded in (True, False):
        w = SupervisorWrapper(env, env.tables, shielded=shielded)
        s = w.step(w.reset(jax.random.PRNGKey(0)), a)
        assert int(s.info["event"]) == -1 and float(s.metrics["interventions"]) == 0.0, shielded


def test_blocked_is_nothing_allowed_in_a_state_that_is_not_marked(sup):
    """``blocked``: the loop allows no event (Ψ ≡ 0 here, and no uncontrollable one is possible) where the DES
    is not marked. At q0 (marked) nothing allowed is not blocked; after a1 and b1 (a part in the buffer, both
    machines idle: not marked) it is, and with the synthesized Ψ (a2 allowed there) it is not."""
    env = make(sup, weights={"b1": 1.0, "l1": 0.0, "b2": 0.0, "l2": 0.0}, idle_weight=0.0)
    none = dataclasses.replace(env.tables, psi=dataclasses.replace(env.tables.psi,
                                                                   words=jnp.zeros_like(env.tables.psi.words)))
    off = SupervisorWrapper(env, none, shielded=True)
    s0 = off.reset(jax.random.PRNGKey(0))
    assert float(off.step(s0, scores(env, ["a1"])).metrics["blocked"]) == 0.0          # q0 is marked
    s1 = SupervisorWrapper(env, none, shielded=False).step(s0, scores(env, ["a1"]))    # a1, then b1
    assert np.asarray(s1.info["des"].q).tolist() == [0, 0, 1, 0]
    assert float(off.step(s1, scores(env, ["a1"])).metrics["blocked"]) == 1.0
    on = SupervisorWrapper(env, env.tables, shielded=True)
    assert float(on.step(s1, scores(env, ["a1"])).metrics["blocked"]) == 0.0


def test_the_wrapper_s_tables_drive_the_des(sup):
    """The wrapper's tables replace the env's, the DES's own transitions included: with the buffer starting full
    (the wrapper's initial state), a2 takes the part, no violation; by the env's tables it would underflow."""
    env = frozen(sup)
    buf = 2                                                    # components M1, M2, BUF, BR
    full = dataclasses.replace(env.tables, initial=jnp.asarray(env.tables.initial).at[buf].set(1))
    w = SupervisorWrapper(env, full, shielded=False)
    s0 = w.reset(jax.random.PRNGKey(0))
    assert int(s0.info["des"].q[buf]) == 1
    s1 = w.step(s0, scores(env, ["a2"]))
    assert int(s1.info["event"]) == ev(env, "a2")
    assert int(s1.info["des"].q[buf]) == 0 and float(s1.metrics["violations"]) == 0.0


def test_an_event_the_plant_refuses_earns_nothing(sup):
    """R(q, e, q') is paid only for a fired event: m1 (repair M1) at q0, where M1 has not broken, is refused by
    the plant (a model mismatch, the DES state unchanged) and earns no reward; a1 there earns its own."""
    env = Env.from_supervisor(sup, reward={"m1": 5.0, "a1": 0.5}, weights={e: 0.0 for e in ("b1", "l1", "b2", "l2")},
                              idle_weight=1.0)
    s0 = env.reset(jax.random.PRNGKey(0))
    q0 = np.asarray(s0.info["des"].q)
    refused = env.step_event(s0, jnp.int32(ev(env, "m1")))
    assert float(refused.metrics["mismatches"]) == 1.0 and float(refused.metrics["fired"]) == 0.0
    assert np.array_equal(np.asarray(refused.info["des"].q), q0)
    assert float(refused.reward) == 0.0
    assert float(env.step_event(s0, jnp.int32(ev(env, "a1"))).reward) == 0.5


def test_violations_are_counted_every_step(sup):
    """Unshielded, uncontrollable events off: each step's violation is exactly 'the plant enables the fired event
    and some specification does not' (a numpy reference on the trace); shielded: none over many steps."""
    env = frozen(sup)
    nxt, plant = np.asarray(env.tables.next), np.asarray(env.tables.plant)

    def roll(w, key, steps):
        def body(s, k):
            q = s.info["des"].q
            s = w.step(s, jax.random.normal(k, (w.action_size,)))
            return s, (q, s.info["event"], s.metrics["violations"], s.metrics["violated"])

        s, trace = jax.lax.scan(body, w.reset(key), jax.random.split(key, steps))
        return s.info["violations_total"], trace

    f = jax.jit(jax.vmap(roll, in_axes=(None, 0, None)), static_argnums=2)
    keys = jax.random.split(jax.random.PRNGKey(7), 16)
    total, (q, e, v, first) = f(SupervisorWrapper(env, env.tables, shielded=False), keys, 200)
    q, e, v, first = np.asarray(q), np.asarray(e), np.asarray(v), np.asarray(first)
    tgt = nxt[np.arange(4)[None, None, :], q, np.maximum(e, 0)[..., None]]
    ref = (e >= 0) & np.all((tgt >= 0) | ~plant, axis=-1) & np.any((tgt < 0) & ~plant, axis=-1)
    assert ref.sum() > 0
    assert np.array_equal(v, ref.astype(np.float32))
    assert np.array_equal(np.asarray(total), ref.sum(axis=1))
    # ``violated``: 1 at the episode's first violation only (one episode each; with the plant's own events on,
    # environments violate again later)
    _, (_, _, v, first) = f(SupervisorWrapper(make(sup), make(sup).tables, shielded=False), keys, 200)
    hit = np.asarray(v) > 0
    assert (hit.sum(axis=1) > 1).any()
    assert np.array_equal(np.asarray(first), (hit & (np.cumsum(hit, axis=1) == 1)).astype(np.float32))
    shielded_total, _ = f(SupervisorWrapper(make(sup), make(sup).tables, shielded=True), keys, 500)
    assert int(np.asarray(shielded_total).sum()) == 0


def test_auto_reset_restarts_the_des(sup):
    env = frozen(sup)
    w = training.wrap(SupervisorWrapper(env, env.tables, shielded=False), episode_length=3)
    step = jax.jit(w.step)
    s = w.reset(jax.random.split(jax.random.PRNGKey(0), 2))
    a = jnp.stack([scores(env, ["a2"])] * 2)     # a2 at q0 underflows the buffer: one violation per episode
    q_first = None
    for t in range(7):
        s = step(s, a)
        if t == 0:
            q_first = np.asarray(s.info["des"].q)
        if t in (3, 6):                            # first step of the 2nd and 3rd episodes: from q0 again
            assert np.array_equal(np.asarray(s.info["des"].q), q_first)
            assert np.asarray(s.metrics["violated"]).tolist() == [1.0, 1.0]
    assert np.asarray(s.info["violations_total"]).tolist() == [3, 3]   # lifetime count survives the resets
    assert s.info["violations_total"].dtype == jnp.int32                 # a count, exact past 2^24
    assert w.reset(jax.random.split(jax.random.PRNGKey(0), 2)).info["violations_total"].dtype == jnp.int32
    assert isinstance(s, State)


# -- jit, vmap, recompilation --------------------------------------------------------------------------------------
def test_jit_vmap_agree_with_plain_calls(sup):
    env = make(sup)
    w = SupervisorWrapper(env, env.tables, shielded=False, violation_penalty=1.0)
    keys = jax.random.split(jax.random.PRNGKey(3), 3)
    actions = jax.random.normal(jax.random.PRNGKey(4), (5, 3, w.action_size))

    def run(key, acts):
        s = w.reset(key)
        out = []
        for a in acts:
            s = w.step(s, a)
            out.append((s.obs, s.reward, s.info["des"].q))
        return out

    batched = jax.jit(jax.vmap(lambda k, a: jax.lax.scan(
        lambda s, x: (w.step(s, x), (w.step(s, x).obs, w.step(s, x).reward, w.step(s, x).info["des"].q)),
        w.reset(k), a)[1], in_axes=(0, 1)))
    got = batched(keys, actions)
    again = batched(keys, actions)
    for i in range(3):
        ref = run(keys[i], actions[:, i])
        for t in range(5):
            for j in range(3):
                assert np.array_equal(np.asarray(got[j][i, t]), np.asarray(ref[t][j]))
    for x, y in zip(got, again):
        assert np.array_equal(np.asarray(x), np.asarray(y))


def test_new_supervisor_of_the_same_shapes_does_not_recompile(sup):
    env = frozen(sup)
    step = jax.jit(lambda w, s, a: w.step(s, a))
    reset = jax.jit(lambda w, k: w.reset(k))
    a = scores(env, ["a2", "a1"])
    w1 = SupervisorWrapper(env, env.tables)
    s1 = step(w1, reset(w1, jax.random.PRNGKey(0)), a)
    everything = dataclasses.replace(env.tables, psi=dataclasses.replace(
        env.tables.psi, words=jnp.full_like(env.tables.psi.words, 0xFFFFFFFF)))
    w2 = SupervisorWrapper(env, everything)
    s2 = step(w2, reset(w2, jax.random.PRNGKey(0)), a)
    assert step._cache_size() == 1 and reset._cache_size() == 1
    assert int(s1.info["event"]) == ev(env, "a1") and int(s2.info["event"]) == ev(env, "a2")   # the new Ψ is used
    assert int(s2.info["violations_total"]) == 1


# -- the environment over any supervisor, and its optimum ----------------------------------------------------------
def test_env_over_either_engine_is_the_same(sup):
    sym = make(synthesize(small_factory()))
    exp = make(sup)
    assert sym.event_names == exp.event_names
    assert optimal_return(sym, 50).value == pytest.approx(optimal_return(exp, 50).value, rel=1e-12)
    with pytest.raises(ValueError, match="unknown events"):
        Env.from_supervisor(sup, reward={"nope": 1.0})


def _policy_gains(actions, policies: np.ndarray) -> np.ndarray:
    """Long-run reward per step from state 0 of every stationary policy (row: action index per state): the
    distribution after 2^16 steps of the lazy chain (I + P) / 2, by repeated squaring, times the rewards."""
    n = len(actions)
    p, r = np.zeros((len(policies), n, n)), np.zeros((len(policies), n))
    for s, acts in enumerate(actions):
        for c, (_, outs) in enumerate(acts):
            rows = policies[:, s] == c
            for prob, rew, nx in outs:
                p[rows, s, nx] += prob
                r[rows, s] += prob * rew
    m = 0.5 * (np.eye(n)[None] + p)
    for _ in range(16):
        m = m @ m
    return np.einsum("kj,kj->k", m[:, 0, :], r)


def test_optimum_equals_brute_force_over_every_policy(sup):
    env = make(sup)
    states, actions = closed_loop_mdp(env)
    assert len(states) == sup.controlled_states          # the closed loop reaches all of X
    policies = np.array(list(itertools.product(*[range(len(a)) for a in actions])))
    assert len(policies) > 100
    gains = _policy_gains(actions, policies)
    opt = optimal_return(env, 300)
    assert opt.gain == pytest.approx(max(gains), abs=1e-8)
    assert min(gains) < opt.gain - 0.05                    # the choice matters
    # the horizon value: one step is the best expected immediate reward, and grows like gain · T
    one = optimal_return(env, 1)
    assert one.value == pytest.approx(max(sum(p * r for p, r, _ in o) for _, o in actions[0]))
    assert abs(opt.value - 300 * opt.gain) < 5.0


def test_counting_wrapper_counts_every_step(sup):
    env = make(sup)
    tally = Tally(("violations", "fired"))
    w = CountingWrapper(training.wrap(SupervisorWrapper(env, env.tables, shielded=False), episode_length=20), tally)
    s = w.reset(jax.random.split(jax.random.PRNGKey(0), 8))

    def body(s, k):
        s = w.step(s, jax.random.normal(k, (8, w.action_size)))
        return s, (s.metrics["violations"], s.metrics["fired"])

    s, (v, fired) = jax.jit(lambda s: jax.lax.scan(body, s, jax.random.split(jax.random.PRNGKey(1), 50)))(s)
    total = tally.read()
    assert total["env_steps"] == 8 * 50
    assert total["violations"] == float(np.asarray(v).sum()) > 0
    assert total["fired"] == float(np.asarray(fired).sum())
