"""Physical failures (jaxsim.manipulation.failures) on constructed states: each kind fires where it should and
none on a held object, at rest on its pegs or lifted; a drop by sinking needs the object to have been aloft.
Then, through the Brax environment driven by a scripted DES event sequence: a retract in the air (a LIFT_HOLD
violation) drops the object and the failure is attributed to LIFT_HOLD; a release after the goal counts none."""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.manipulation import contacts, control, failures, model

P = model.Params()                 # four agents: right, left, bottom, top
N = P.agents
DROPPED = failures.KINDS.index("dropped")
_levels = jax.jit(failures.levels, static_argnums=5)


def _held(y: float = 0.0, theta: float = 0.0):
    """qpos and contacts of the object at (0, y, θ) gripped by every finger on its initial slot (centres a finger
    radius out of the surface, less 1 mm of penetration), each pressing with 2 N."""
    obj = jnp.array([0.0, y, theta], jnp.float32)
    pos, n = control.slot_world(obj, control.initial_slots(N), P)
    fingers = np.asarray(pos - 0.001 * n)
    con = contacts.Contacts(dist=jnp.full(N, -1e-3), pos=pos - n * P.finger_radius, normal=-n,
                            f_n=jnp.full(N, 2.0), f_t=jnp.zeros(N), v_t=jnp.zeros(N))
    return np.concatenate([np.asarray(obj), fingers.reshape(-1)]), con


def _fails(qpos, con, held_y=0.0, lifted=False, qvel=None):
    qvel = np.zeros_like(qpos) if qvel is None else qvel
    lv = _levels(jnp.asarray(qpos, jnp.float32), jnp.asarray(qvel, jnp.float32), con, jnp.float32(held_y),
                 jnp.asarray(lifted), P)
    return {k for k, on in zip(failures.KINDS, np.asarray(lv).tolist()) if on}


@pytest.mark.timeout(120)
def test_no_failure_in_a_held_state_resting_or_lifted():
    qpos, con = _held()
    assert _fails(qpos, con) == set()
    qpos, con = _held(y=P.lift_height, theta=0.3)
    assert _fails(qpos, con, held_y=P.lift_height, lifted=True) == set()
    qvel = np.zeros_like(qpos)
    qvel[1] = P.lift_rate                        # lifted at the lift rate
    assert _fails(qpos, con, held_y=P.lift_height, lifted=True, qvel=qvel) == set()
    # at the rated load exactly: no overload
    at_limit = dataclasses.replace(con, f_n=jnp.full(N, P.contact_force_limit))
    assert _fails(qpos, at_limit, held_y=P.lift_height, lifted=True) == set()


@pytest.mark.timeout(120)
def test_falling_object_is_dropped():
    qpos, con = _held(y=P.lift_height)
    for vy, fails in ((-1.2 * P.drop_speed, {"dropped"}), (-0.8 * P.drop_speed, set())):
        qvel = np.zeros_like(qpos)
        qvel[1] = vy
        for lifted in (False, True):             # falling is a drop whether or not it had been lifted
            assert _fails(qpos, con, held_y=P.lift_height, lifted=lifted, qvel=qvel) == fails, (vy, lifted)


@pytest.mark.timeout(120)
def test_sinking_out_of_the_grasp_is_a_drop_only_once_aloft():
    """The object's centre more than drop_depth below the grasp's reference height: dropped if it had been lifted
    off its pegs (aloft), not while the reference rises above an object still on its pegs."""
    held_y = P.lift_height
    low, _ = _held(y=held_y - 1.2 * P.drop_depth)
    high, con = _held(y=held_y - 0.8 * P.drop_depth)
    assert _fails(low, con, held_y=held_y, lifted=True) == {"dropped"}
    assert _fails(low, con, held_y=held_y, lifted=False) == set()
    assert _fails(high, con, held_y=held_y, lifted=True) == set()


@pytest.mark.timeout(120)
def test_aloft_latches_once_lifted_half_the_drop_depth():
    aloft = jax.jit(failures.aloft, static_argnums=3)
    q = lambda y: jnp.array([0.0, y, 0.0] + [0.0] * 2 * N, jnp.float32)  # noqa: E731
    rest = jnp.float32(0.002)
    f, t = jnp.array(False), jnp.array(True)
    assert not bool(aloft(f, q(0.002 + 0.4 * P.drop_depth), rest, P))
    assert bool(aloft(f, q(0.002 + 0.6 * P.drop_depth), rest, P))
    assert bool(aloft(t, q(0.002), rest, P))                     # latched for the episode


@pytest.mark.timeout(120)
def test_normal_force_over_the_rated_load():
    qpos, con = _held()
    for k in range(N):
        over = dataclasses.replace(con, f_n=con.f_n.at[k].set(1.05 * P.contact_force_limit))
        assert _fails(qpos, over) == {"force_over_limit"}, k


@pytest.mark.timeout(120)
def test_overlapping_fingertips_collide():
    qpos, con = _held()
    fingers = qpos[3:].reshape(-1, 2).copy()
    for i, j in ((0, 2), (1, 3), (2, 3)):
        for gap, fails in ((-1e-3, {"collision"}), (1e-3, set())):
            f = fingers.copy()
            f[j] = f[i] + np.array([2 * P.finger_radius + gap, 0.0])
            q = np.concatenate([qpos[:3], f.reshape(-1)])
            assert _fails(q, con) == fails, (i, j, gap)


@pytest.mark.timeout(120)
def test_fingertip_on_a_peg_collides():
    qpos, con = _held()
    pegs = model.pegs(P)
    touch = P.finger_radius + P.peg_radius
    for k in range(N):
        for peg in pegs:
            for gap, fails in ((-1e-3, {"collision"}), (1e-3, set())):
                f = qpos[3:].reshape(-1, 2).copy()
                f[k] = peg + np.array([0.0, -(touch + gap)])            # under the peg
                q = np.concatenate([qpos[:3], f.reshape(-1)])
                assert _fails(q, con) == fails, (k, peg, gap)


# Through the Brax environment, with the DES ---------------------------------------------------------------------

T = 400
WINDOW = 150
"""The attribution window of these runs: a drop by sinking out of the grasp takes about 100 steps (the default
``failure_window``), so the runs use a wider one; the test checks the window's rule, not its default."""


def _schedule(names, extra, rotate):
    ev = np.full(T, -1, np.int32)
    for i in range(1, N + 1):
        ev[i - 1] = names.index(f"approach_{i}")
    ev[list(rotate)] = names.index("rotate")
    for t, e in extra.items():
        ev[t] = names.index(e)
    return ev


@pytest.fixture(scope="module")
def event_runs(loop):
    """Two scripted event sequences through the fingers env (no shield), approaching with all fingers first:
    rotate for the lift (steps 40-125) then retract_3 (the bottom finger) at step 130, in the air; or rotate from
    step 40 to 229 (the reference at the goal: no rotate after reoriented, which TASK refuses) and every finger
    retracting from step 300, after the goal. Per step: metrics, the physics' failure levels, the object's pose
    and the steps since each specification's last violation."""
    from jaxsim.manipulation.scenario import Fingers

    problem, fingers, _ = loop
    env = Fingers(problem, fingers.components, fingers.tables, fingers.synthesis, failure_window=WINDOW)
    names = list(env.event_names)
    seqs = np.stack([_schedule(names, {130: "retract_3"}, range(40, 126)),
                     _schedule(names, {300 + k: f"retract_{k + 1}" for k in range(N)}, range(40, 230))])

    def run(ev):
        def body(s, e):
            s = env.step_event(s, e)
            return s, (s.metrics, s.info["failing"], s.pipeline_state.q[:3], s.info["since"])
        return jax.lax.scan(body, env.reset(jax.random.PRNGKey(0)), ev)[1]

    out = jax.jit(jax.vmap(run))(jnp.asarray(seqs))
    specs = [fingers.components.names[c] for c in np.flatnonzero(~np.asarray(fingers.tables.plant))]
    return jax.tree_util.tree_map(np.asarray, out), specs


@pytest.mark.timeout(600)
def test_retract_in_the_air_drops_and_is_attributed_to_lift_hold(event_runs):
    (metrics, failing, q, since), specs = jax.tree_util.tree_map(lambda a: a[0], event_runs[0]), event_runs[1]
    assert np.flatnonzero(metrics["violations:LIFT_HOLD"]).tolist() == [130]
    assert metrics["violations"].sum() == 1 and metrics["mismatches"].sum() == 0
    assert q[129, 1] > 0.5 * P.lift_height                       # it was lifted when the finger left
    dropped = np.flatnonzero(metrics["dropped"])
    assert len(dropped) == 1 and 130 < dropped[0] <= 130 + WINDOW, dropped   # once, within the window
    assert failing[dropped[0], DROPPED] and not failing[:dropped[0], DROPPED].any()   # the level's rising edge
    assert metrics["failed"].sum() == 1 and metrics["force_over_limit"].sum() == metrics["collision"].sum() == 0
    assert metrics["failed_after:LIFT_HOLD"].sum() == 1 and metrics["failed_after:LIFT_HOLD"][dropped[0]] == 1
    assert metrics["reached"].max() == 0
    # the rule: a failure is attributed to each specification violated within the window before it
    lift_hold = specs.index("LIFT_HOLD")
    assert since[dropped[0], lift_hold] == dropped[0] - 130
    for j, spec in enumerate(specs):
        expect = metrics["failed"] * (since[:, j] <= WINDOW)
        np.testing.assert_array_equal(metrics[f"failed_after:{spec}"], expect, err_msg=spec)
        if metrics[f"violations:{spec}"].sum() == 0:
            assert metrics[f"failed_after:{spec}"].sum() == 0, spec


@pytest.mark.timeout(600)
def test_release_after_the_goal_counts_no_failure(event_runs):
    """After reoriented the episode is done: the object falls when every finger lets go (the physics' dropped
    level rises) but the environment counts no failure."""
    metrics, failing, q, _ = jax.tree_util.tree_map(lambda a: a[1], event_runs[0])
    goal = int(np.flatnonzero(metrics["reoriented"])[0])
    assert goal < 300 and metrics["violations"].sum() == 0 and metrics["mismatches"].sum() == 0
    assert failing[300:, DROPPED].any()                           # the object does fall ...
    assert q[-1, 1] < 0.25 * P.lift_height
    assert metrics["failed"].sum() == 0 and metrics["dropped"].sum() == 0     # ... but the episode was over
    assert not failing[:300].any()                                # and nothing failed before the release
