"""Contact decoding and detections with hand-placed fingers, and the controllers on one environment."""
import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.manipulation import contacts, control, detect, model


def _state_with_fingers(env, fingers, obj=(0.0, 0.0, 0.0)):
    q = jnp.concatenate([jnp.asarray(obj), jnp.asarray(fingers, jnp.float32).reshape(-1)])
    return jax.jit(lambda q: env.pipeline_init(q, jnp.zeros_like(q), ctrl=q[3:]))(q)


@pytest.mark.timeout(240)
def test_contact_forces_hand_placed(env):
    p = env.params
    a = p.half_size + p.finger_radius
    homes = model.homes(p)
    depth = 0.004
    fingers = homes.copy()
    fingers[0] = [a - depth, 0.0]          # finger 1 pressed into the +x face
    step = jax.jit(env.pipeline_step)
    ps = _state_with_fingers(env, fingers)
    target = fingers.copy()
    target[0] = [a - 0.01, 0.003]          # push in and drag along +y
    ps = step(ps, jnp.asarray(target.reshape(-1), jnp.float32))
    con = contacts.decode(ps)
    assert con.dist[0] < 0 and np.all(np.asarray(con.dist[1:]) > 0)
    np.testing.assert_allclose(np.asarray(con.normal[0]), [-1.0, 0.0], atol=1e-3)
    assert float(con.f_n[0]) > 0.1
    assert np.all(np.asarray(con.f_n[1:]) == 0) and np.all(np.asarray(con.f_t[1:]) == 0)
    # dragging the finger along +y pulls the object's surface along +y: f_t along ẑ × n = (0, -1) is negative
    assert float(con.f_t[0]) < 0
    assert float(con.f_t[0]) ** 2 <= (p.friction ** 2) * float(con.f_n[0]) ** 2 + 1e-6


@pytest.mark.timeout(240)
def test_scripted_grasp_rotation_and_detections(env):
    C = control.CMD
    schedule = {0: "approach_1", 1: "approach_2", 2: "approach_3", 3: "approach_4", 40: "rotate",
                160: "relocate_4"}
    cmds = jnp.asarray([C[schedule[t]] if t in schedule else 0 for t in range(300)], jnp.int32)

    @jax.jit
    def roll(s):
        return jax.lax.scan(lambda s, c: (lambda n: (n, n.detected))(env.step(s, c)), s, cmds)

    s, det = roll(env.reset(jax.random.PRNGKey(0)))
    det = np.asarray(det)
    seen = {c: int(np.flatnonzero(det[:, k])[0]) for k, c in enumerate(detect.CHANNELS) if det[:, k].any()}
    for i in range(1, 5):
        assert f"contact_made_{i}" in seen, seen
    assert seen["force_closure"] < 40, seen
    assert "workspace_4" in seen and "workspace_2" in seen, seen   # the turn carries agents 2 and 4 to r_max
    assert seen.get("relocated_4", -1) > 160, seen
    assert "contact_break_4" not in seen                      # contact edges of a relocation are its own
    assert float(s.pipeline_state.q[2]) > 0.1


@pytest.mark.timeout(60)
def test_workspace_clip():
    p = model.Params()
    b = model.bases(p)
    far = b + np.array([[-0.5, 0.0], [0.0, -0.5], [0.5, 0.0], [0.0, 0.5]])
    inside = b + 0.1 * (-b / np.linalg.norm(b, axis=1, keepdims=True))
    target = np.concatenate([far[:2], inside[2:]])
    clipped, flag = control.clip_ring(jnp.asarray(target), p)
    r = np.linalg.norm(np.asarray(clipped) - b, axis=1)
    np.testing.assert_allclose(r[:2], p.r_max, rtol=1e-5)
    np.testing.assert_allclose(np.asarray(clipped)[2:], inside[2:], atol=1e-7)
    assert list(np.asarray(flag)) == [True, True, False, False]


@pytest.mark.timeout(60)
def test_edges_and_relocation_mask():
    lv0 = detect.init_levels()
    lv1 = detect.Levels(touching=jnp.array([True, True, False, False]), closure=jnp.array(True),
                        unstable=jnp.array(True), slip_steps=jnp.array(3),
                        workspace=jnp.array([False, True, False, False]),
                        misaligned=jnp.zeros(4, bool), goal=jnp.array(False))
    ev = detect.edges(lv0, lv1, jnp.array([False, True, False, False]), jnp.zeros(4, bool))
    got = {detect.CHANNELS[k] for k in np.flatnonzero(np.asarray(ev))}
    assert got == {"contact_made_1", "workspace_2", "force_closure", "unstable_contact"}
    ev = detect.edges(lv1, lv0, jnp.zeros(4, bool), jnp.zeros(4, bool))
    got = {detect.CHANNELS[k] for k in np.flatnonzero(np.asarray(ev))}
    assert got == {"contact_break_1", "contact_break_2", "no_force_closure"}


@pytest.mark.timeout(240)
def test_step_has_no_lapack_call(env):
    """The XLA:CPU deadlock seen here was two LAPACK FFI kernels (Cholesky of MJX's Newton solver and dense mass
    matrix) blocking both intra-op threads in ParallelBatchMap; the CG solver with a sparse Jacobian has no
    custom call at all, so that cannot happen."""
    import re

    s = env.reset(jax.random.PRNGKey(0))
    batch = jax.tree_util.tree_map(lambda x: jnp.stack([x, x]), s)
    hlo = jax.jit(jax.vmap(env.step)).lower(batch, jnp.zeros(2, jnp.int32)).as_text()
    assert "stablehlo.add" in hlo
    assert re.findall(r"custom_call @(\w+)", hlo) == []


def _contacts(dist, f_n, pos=None, normal=None):
    n = np.asarray(model.face_normals())
    pos = (-(0.1 * n)) if pos is None else pos  # any points: only the closure test reads them
    return contacts.Contacts(dist=jnp.asarray(dist, jnp.float32), pos=jnp.asarray(pos, jnp.float32),
                             normal=jnp.asarray(-n if normal is None else normal, jnp.float32),
                             f_n=jnp.asarray(f_n, jnp.float32), f_t=jnp.zeros(4, jnp.float32))


def _ctrl(modes):
    c = control.init(jnp.float32(0))
    return dataclasses.replace(c, mode=jnp.asarray(modes, jnp.int32))


def _four_face_grasp(p):
    """All four fingers on their slots of the unrotated object (a force-closure grasp)."""
    pos, n = control.slot_world(jnp.zeros(3), jnp.asarray(control.INITIAL_SLOTS), p)
    return pos - n * p.finger_radius, -n


@pytest.mark.timeout(60)
def test_closure_counts_only_the_contacts_the_plant_model_counts():
    p = model.Params()
    pos, normal = _four_face_grasp(p)
    con = _contacts([-1e-3] * 4, [1.0] * 4, pos, normal)
    obj, clipped = jnp.zeros(3), jnp.zeros(4, bool)
    H, L, M, R = control.HOLD, control.LEAVE, control.MOVE, control.RETRACT
    prev = dataclasses.replace(detect.init_levels(), touching=jnp.ones(4, bool))
    assert bool(detect.levels(prev, con, obj, _ctrl([H, H, H, H]), clipped, p).closure)
    # two fingers relocating: the plant model's CONTACTS has 2 and closure needs 3 (they still touch here)
    lv = detect.levels(prev, con, obj, _ctrl([H, L, H, M]), clipped, p)
    assert bool(lv.touching.all()) and not bool(lv.closure)
    assert bool(detect.levels(prev, con, obj, _ctrl([H, H, H, R]), clipped, p).closure)  # retracting: still in


@pytest.mark.timeout(60)
def test_retracting_finger_cannot_make_contact_but_loses_it():
    p = model.Params()
    con = _contacts([-1e-3] * 4, [1.0] * 4)
    obj, clipped = jnp.zeros(3), jnp.zeros(4, bool)
    A, R = control.APPROACH, control.RETRACT
    lv = detect.levels(detect.init_levels(), con, obj, _ctrl([A, R, A, R]), clipped, p)
    assert np.asarray(lv.touching).tolist() == [True, False, True, False]
    prev = dataclasses.replace(detect.init_levels(), touching=jnp.ones(4, bool))
    lv = detect.levels(prev, _contacts([-1e-3, 0.01, -1e-3, -1e-3], [1.0, 0, 1, 1]), obj, _ctrl([A, R, A, R]),
                       clipped, p)
    assert np.asarray(lv.touching).tolist() == [True, False, True, True]


@pytest.mark.timeout(60)
def test_workspace_limit_is_latched_while_holding():
    p = model.Params()
    con = _contacts([-1e-3] * 4, [1.0] * 4)
    obj = jnp.zeros(3)
    H, A, L = control.HOLD, control.APPROACH, control.LEAVE
    on = jnp.array([True, False, False, False])
    lv0 = detect.init_levels()
    lv1 = detect.levels(lv0, con, obj, _ctrl([H] * 4), on, p)
    lv2 = detect.levels(lv1, con, obj, _ctrl([H] * 4), jnp.zeros(4, bool), p)  # the clip flickers off: latched
    lv3 = detect.levels(lv2, con, obj, _ctrl([H] * 4), on, p)
    fired = [bool(detect.edges(a, b, jnp.zeros(4, bool), jnp.zeros(4, bool))[detect.CHANNELS.index("workspace_1")])
             for a, b in ((lv0, lv1), (lv1, lv2), (lv2, lv3))]
    assert fired == [True, False, False]
    for mode in (A, L):                                                     # released by contact loss or relocation
        assert not bool(detect.levels(lv3, con, obj, _ctrl([mode, H, H, H]), jnp.zeros(4, bool), p).workspace[0])


@pytest.mark.timeout(60)
def test_misalignment_is_judged_before_contact():
    p = model.Params()
    obj = jnp.array([0.0, 0.0, 1.2])   # turned far: every slot's push direction is off its normal
    A = control.APPROACH
    assert bool(detect.levels(detect.init_levels(), _contacts([0.05] * 4, [0.0] * 4), obj, _ctrl([A] * 4),
                              jnp.zeros(4, bool), p).misaligned.all())
    lv = detect.levels(detect.init_levels(), _contacts([-1e-3] * 4, [1.0] * 4), obj, _ctrl([A] * 4),
                       jnp.zeros(4, bool), p)
    assert not bool(lv.misaligned.any())


@pytest.mark.timeout(60)
def test_rotation_stops_when_closure_is_lost():
    p = model.Params()
    c = dataclasses.replace(_ctrl([control.HOLD] * 4), rotating=jnp.array(True))
    args = (jnp.ones(4, bool), jnp.zeros(4, bool))
    rest = (jnp.zeros((4, 2)), jnp.zeros((4, 2)), jnp.zeros(4, bool), jnp.float32(0.1), p)
    kept, _ = control.advance(c, *args, jnp.array(True), *rest)
    lost, _ = control.advance(c, *args, jnp.array(False), *rest)
    assert bool(kept.rotating) and float(kept.theta_ref) > float(c.theta_ref)
    assert not bool(lost.rotating) and float(lost.theta_ref) == float(c.theta_ref)


@pytest.mark.timeout(60)
def test_homes_are_clear_of_the_turning_box():
    p = model.Params()
    reach = p.half_size * np.sqrt(2) + p.finger_radius      # the box corner's circle, plus the finger
    home = np.linalg.norm(model.homes(p), axis=1)
    assert np.all(home - reach > 0.03)                      # margin for the object's drift
    ring = np.linalg.norm(model.homes(p) - model.bases(p), axis=1)
    assert np.all((ring >= p.r_min) & (ring <= p.r_max))
