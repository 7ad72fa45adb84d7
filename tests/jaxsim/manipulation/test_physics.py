"""Contact decoding and detections with hand-placed fingers, and the controllers on one environment."""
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
