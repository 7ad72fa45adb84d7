"""Contact decoding with hand-placed fingers (each finger's contact slot found by its geom), the controllers'
reference (rotate advances it one step per command: the lift, then the turn, up to the goal angle), and the
physics under scripted command sequences on one environment: a full grasp lifts and turns the object to the goal
without a failure; retracting the bottom finger in the air drops it."""
import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.manipulation import contacts, control, detect, failures, model

P = model.Params()
N = P.agents
H = control.HOLD


def _q(obj, fingers):
    return jnp.concatenate([jnp.asarray(obj, jnp.float32), jnp.asarray(fingers, jnp.float32).reshape(-1)])


# 1. contact slots by geom --------------------------------------------------------------------------------------

def _peg_force(env, ps):
    """The normal force of the peg-object contacts (MJX's pyramid rows summed), N."""
    import mujoco

    pegs = {mujoco.mj_name2id(env.sys.mj_model, mujoco.mjtObj.mjOBJ_GEOM, f"peg{k}") for k in range(2)}
    data = ps._impl if hasattr(ps, "_impl") else ps
    geom, dist = np.asarray(data.contact.geom), np.asarray(data.contact.dist)
    addr, force = np.asarray(data.contact.efc_address), np.asarray(data.efc_force)
    return sum(float(force[addr[k]:addr[k] + 4].sum()) for k in range(len(geom))
               if set(geom[k].tolist()) & pegs and dist[k] <= 0)

@pytest.mark.timeout(240)
@pytest.mark.parametrize("agent", range(N))
def test_only_the_pressed_finger_reports_force(env, init_state, pipeline_step, agent):
    """The object rests on its pegs (their contacts carry its weight) and one finger is pressed 4 mm into the
    middle of its face and dragged along it. MJX orders contacts by geom id, the pegs' (world geoms) first:
    only the pressed finger reports f_n > 0 (taking the first N contact slots gave the peg forces to fingers 1
    and 2), its normal points into the object, and its tangential force lies inside the friction cone."""
    p = env.params
    n = model.face_normals(p)[agent]
    t = np.array([-n[1], n[0]])
    fingers = model.homes(p).copy()
    surface = p.half_size + p.finger_radius
    fingers[agent] = (surface - 0.004) * n
    target = fingers.copy()
    target[agent] = (surface - 0.01) * n + 0.003 * t           # push in and drag along t (= ẑ × outward n)
    ps = init_state(_q([0.0, 0.0, 0.0], fingers), jnp.zeros(3 + 2 * N))
    for _ in range(3):
        ps = pipeline_step(ps, jnp.asarray(target.reshape(-1), jnp.float32))
    con = contacts.decode(ps, p, env.finger_geoms)
    others = np.arange(N) != agent
    assert _peg_force(env, ps) > 0.1                                    # the pegs do carry the object
    assert float(con.f_n[agent]) > 0.1 and float(con.dist[agent]) < 0
    assert np.all(np.asarray(con.f_n)[others] == 0) and np.all(np.asarray(con.f_t)[others] == 0)
    assert np.all(np.asarray(con.dist)[others] > 0)
    np.testing.assert_allclose(np.asarray(con.normal[agent]), -n, atol=5e-3)   # into the object (it tilts a little)
    np.testing.assert_allclose(np.asarray(con.pos[agent]), p.half_size * n, atol=4e-3)   # within the penetration
    # the finger dragged along +t pulls the surface along +t: f_t along ẑ × (inward n) = −t is negative
    assert float(con.f_t[agent]) < 0
    assert float(con.f_t[agent]) ** 2 <= (p.friction ** 2) * float(con.f_n[agent]) ** 2 + 1e-6


@pytest.mark.timeout(240)
def test_contact_frame_is_turned_into_the_object_whichever_geom_is_first(env, init_state):
    """decode reads each finger's slot by geom and turns its frame so that the normal points into the object
    whether MuJoCo made the finger geom1 or geom2: swapping the pair's geoms in the contact data flips MJX's
    frame, not the decoded normal or forces."""
    p = env.params
    fingers = model.homes(p).copy()
    fingers[0] = [p.half_size + p.finger_radius - 0.002, 0.0]
    ps = init_state(_q([0.0, 0.0, 0.0], fingers), jnp.zeros(3 + 2 * N))
    con = contacts.decode(ps, p, env.finger_geoms)
    data = ps._impl if hasattr(ps, "_impl") else ps
    c = data.contact
    flipped_contact = c.replace(geom=c.geom[:, ::-1], frame=-c.frame)
    flipped = data.replace(contact=flipped_contact)
    if hasattr(ps, "_impl"):
        flipped = ps.replace(_impl=flipped)
    con2 = contacts.decode(flipped, p, env.finger_geoms)
    np.testing.assert_allclose(np.asarray(con.normal[0]), [-1.0, 0.0], atol=1e-3)
    np.testing.assert_allclose(np.asarray(con2.normal), np.asarray(con.normal), atol=1e-6)
    np.testing.assert_allclose(np.asarray(con2.f_n), np.asarray(con.f_n), atol=1e-6)
    np.testing.assert_allclose(np.asarray(con2.f_t), np.asarray(con.f_t), atol=1e-6)


# 2. the grasp reference ----------------------------------------------------------------------------------------

_command = jax.jit(control.command, static_argnums=3)
ROTATE = control.command_id(N, "rotate")
ADJUST = control.command_id(N, "adjust_grasp")
LIFT_STEPS = int(np.ceil(P.lift_height / (P.lift_rate * P.timestep)))   # rotates to the full lift (80)


def _rotate(c, obj, times, cmd=ROTATE):
    out = []
    for _ in range(times):
        c = _command(c, jnp.int32(cmd), jnp.asarray(obj, jnp.float32), P)
        out.append((float(c.lift), float(c.theta_ref)))
    return c, np.array(out, np.float32)


@pytest.mark.timeout(120)
def test_init_and_reference():
    obj = jnp.array([0.003, -0.001, 0.02])
    c = control.init(obj, N)
    assert c.mode.tolist() == [control.HOME] * N and c.slot.tolist() == control.initial_slots(N).tolist()
    np.testing.assert_allclose(np.asarray(control.reference(c)), np.asarray(obj), atol=1e-7)
    c = dataclasses.replace(c, lift=jnp.float32(0.03), theta_ref=jnp.float32(0.2))
    np.testing.assert_allclose(np.asarray(control.reference(c)), [0.003, 0.029, 0.2], atol=1e-7)


@pytest.mark.timeout(120)
def test_rotate_lifts_first_then_turns():
    """Each rotate advances the reference one step: the lift at lift_rate up to lift_height with θ_ref held, and
    only then the turn at rotate_rate."""
    c = control.init(jnp.zeros(3), N)
    c, ref = _rotate(c, [0.0, 0.0, 0.0], LIFT_STEPS + 1)
    step = P.lift_rate * P.timestep
    np.testing.assert_allclose(ref[:LIFT_STEPS, 0], step * np.arange(1, LIFT_STEPS + 1), rtol=1e-4)
    assert ref[-1, 0] == pytest.approx(P.lift_height) and ref[:, 0].max() <= P.lift_height + 1e-9
    lifted = np.flatnonzero(ref[:, 0] >= P.lift_height)[0]
    assert (ref[:lifted + 1, 1] == 0).all()                       # no turn before (or in) the step that ends the lift
    before = float(c.theta_ref)
    c, ref = _rotate(c, [0.0, 0.0, 0.0], 5)
    np.testing.assert_allclose(ref[:, 1], before + P.rotate_rate * P.timestep * np.arange(1, 6), atol=1e-6)
    np.testing.assert_allclose(ref[:, 0], P.lift_height)


@pytest.mark.timeout(120)
def test_reference_advances_only_while_rotate_is_issued():
    """No controller moves the reference by itself: other commands and no command leave lift and θ_ref where
    they are, whatever the object does (no latch)."""
    c = control.init(jnp.zeros(3), N)
    c, _ = _rotate(c, [0.0, 0.0, 0.0], 10)
    for cmd in [0] + [control.command_id(N, f"{k}_{i}") for k in ("approach", "retract", "relocate", "realign")
                      for i in range(1, N + 1)]:
        c2, ref = _rotate(c, [0.0, 0.01, 0.0], 3, cmd=cmd)
        assert (ref[:, 0] == float(c.lift)).all() and (ref[:, 1] == float(c.theta_ref)).all(), cmd
    lifted = dataclasses.replace(c, lift=jnp.float32(P.lift_height), theta_ref=jnp.float32(0.1))
    _, ref = _rotate(lifted, [0.0, 0.04, 0.1], 3, cmd=0)
    np.testing.assert_allclose(ref[:, 1], 0.1)


@pytest.mark.timeout(120)
def test_turn_is_integral_action_towards_the_goal_within_max_lead():
    """Once lifted, each rotate moves θ_ref by turn_gain · (θ* − θ) · dt, at most rotate_rate · dt, and keeps it
    within max_lead of the object θ: it stops where the object is at the goal and turns back past it."""
    lifted = dataclasses.replace(control.init(jnp.zeros(3), N), lift=jnp.float32(P.lift_height))
    rate = P.rotate_rate * P.timestep
    _, ref = _rotate(lifted, [0.0, 0.04, 0.0], 60)                 # the object does not follow
    expect = np.minimum(rate * np.arange(1, 61), P.max_lead)      # full rate (the error is large), then the lead
    np.testing.assert_allclose(ref[:, 1], expect, atol=1e-5)
    for theta in (P.goal_angle - 0.02, P.goal_angle, P.goal_angle + 0.02):   # near the goal: proportional
        start = dataclasses.replace(lifted, theta_ref=jnp.float32(theta))
        _, ref = _rotate(start, [0.0, 0.04, theta], 3)
        step = np.clip(P.turn_gain * (P.goal_angle - theta), -P.rotate_rate, P.rotate_rate) * P.timestep
        np.testing.assert_allclose(ref[:, 1], theta + step * np.arange(1, 4), atol=1e-6)
    # a reference more than max_lead from the object is brought back within it
    ahead = dataclasses.replace(lifted, theta_ref=jnp.float32(0.3))
    _, ref = _rotate(ahead, [0.0, 0.04, 0.0], 1)
    assert ref[0, 1] == pytest.approx(P.max_lead, abs=1e-6)


@pytest.mark.timeout(120)
def test_adjust_grasp_resets_the_turn_to_the_object_and_squeezes():
    lifted = dataclasses.replace(control.init(jnp.zeros(3), N), lift=jnp.float32(P.lift_height),
                                 theta_ref=jnp.float32(0.3))
    c = _command(lifted, jnp.int32(ADJUST), jnp.array([0.0, 0.04, 0.25]), P)
    assert float(c.theta_ref) == pytest.approx(0.25) and int(c.adjust) == P.adjust_steps
    assert float(c.lift) == pytest.approx(P.lift_height)


# 3. the physics under scripted commands ------------------------------------------------------------------------

def _rotate_from(run):
    return int(np.flatnonzero(run["cmds"] == ROTATE)[0])


def _first(run, channel):
    k = detect.channels(N).index(channel)
    hits = np.flatnonzero(run["detected"][:, k])
    return int(hits[0]) if hits.size else None


@pytest.mark.timeout(600)
def test_full_grasp_lifts_and_turns_to_the_goal_without_failure(scripted):
    run = scripted["grasp"]
    start = _rotate_from(run)
    for i in range(1, N + 1):
        assert _first(run, f"contact_made_{i}") is not None, i
    assert _first(run, "force_closure") < start
    assert (run["mode"][30:start] == H).all()
    goal = _first(run, "reoriented")
    assert goal is not None, "the grasp never reached the goal"
    assert not run["failed"].any() and not run["failing"].any()
    assert abs(run["q"][goal, 2] - P.goal_angle) < P.goal_tol
    assert run["q"][goal, 1] - run["q"][start - 1, 1] > 0.5 * P.lift_height
    assert run["aloft"][goal]
    # the lift came first: θ_ref held until the reference had its full height
    lifted = int(np.flatnonzero(run["lift"] >= P.lift_height)[0])
    assert (run["theta_ref"][:lifted + 1] == run["theta_ref"][0]).all()
    assert abs(run["q"][lifted, 2]) < 0.05                         # the object did not turn while lifted
    # no contact lost, no slip while lifting and turning to the goal
    for c in [f"contact_break_{i}" for i in range(1, N + 1)] + ["no_force_closure"]:
        assert _first(run, c) is None, c


@pytest.mark.timeout(600)
def test_penetration_stays_at_millimetre_level_while_gripping_lifting_and_turning(scripted):
    """At the grip force (≈ kp · grip_depth = 2.4 N, less where the pegs and gravity share the load; settled
    before the lift) the fingers sink 0.5-2 mm into the box (docs: the stiff contact), and the deepest penetration
    of the whole run, the fingers' impacts on arrival and the turn included, stays under 3 mm (measured: 1.5 mm
    settled, 2.7 mm overall); no contact force comes near the fingertip's rated load."""
    run = scripted["grasp"]
    settled = slice(30, _rotate_from(run))
    f_n, dist = run["f_n"], run["dist"]
    assert f_n[settled].min() > 1.5, f_n[settled]
    assert -dist[settled].min() <= 2e-3, -dist[settled].min()
    assert -dist[settled].max() >= 2e-4, -dist[settled].max()        # every finger does grip
    assert -dist.min() <= 3e-3, -dist.min()
    assert f_n.max() < 0.5 * P.contact_force_limit


def _issued(run, name):
    return np.flatnonzero(run["cmds"] == control.command_id(N, name)).tolist()


@pytest.mark.timeout(600)
def test_retracting_the_bottom_finger_in_the_air_drops_the_object(scripted):
    """The object lifted (rotate issued for the lift only), agent 3 (bottom face) leaves the grasp: the side
    fingers cannot hold it, it slides out (a dropped failure, once), as LIFT_HOLD is there to prevent; the top
    finger leaving instead, or no finger, drops nothing (the grasp run)."""
    run = scripted["drop"]
    [t] = _issued(run, "retract_3")
    assert run["aloft"][t - 1] and run["q"][t - 1, 1] > 0.5 * P.lift_height
    assert _first(run, "contact_break_3") == t + 1
    dropped = np.flatnonzero(run["failed"][:, failures.KINDS.index("dropped")])
    assert len(dropped) == 1 and dropped[0] > t, dropped
    assert not run["failed"][:t].any()
    assert _first(run, "reoriented") is None
    assert run["q"][-1, 1] < run["q"][t - 1, 1] - P.drop_depth
    assert not scripted["grasp"]["failed"].any()


@pytest.mark.timeout(600)
def test_object_sliding_out_of_the_grasp_is_not_reoriented(scripted):
    """Agent 3 retracting in the turn (step 200): the object sinks out of the grasp (dropped at step 300); it is
    never held at rest at the goal, so reoriented must not be detected."""
    run = scripted["drop_turning"]
    [t] = _issued(run, "retract_3")
    assert run["failed"][t:, failures.KINDS.index("dropped")].any()
    assert _first(run, "reoriented") is None


@pytest.mark.timeout(600)
def test_rotation_stops_where_rotate_stops_being_issued(scripted):
    """Rotate issued for 60 steps only: the lift stops at 60 of its 80 steps and the object stays where the
    reference holds it (no turn, no drop, no goal)."""
    run = scripted["pause"]
    start = _rotate_from(run)
    end = start + 60
    assert (run["cmds"][start:end] == ROTATE).all() and not (run["cmds"][end:] == ROTATE).any()
    assert run["lift"][end - 1] == pytest.approx(60 * P.lift_rate * P.timestep, rel=1e-4)
    assert (run["lift"][end:] == run["lift"][end - 1]).all() and (run["theta_ref"] == run["theta_ref"][0]).all()
    assert abs(run["q"][-1, 2]) < 0.05 and _first(run, "reoriented") is None
    assert not run["failed"].any()
    assert abs(run["q"][-1, 1] - run["q"][start - 1, 1] - run["lift"][-1]) < 0.01   # held up there


@pytest.mark.timeout(600)
def test_relocation_before_the_lift(scripted):
    """relocate_4 (top face) in the resting grasp: the relocation's contact edges are its own (no contact_break_4,
    relocated_4 at its end), then the grasp lifts and turns to the goal."""
    run = scripted["relocate"]
    assert _first(run, "relocated_4") is not None and 30 < _first(run, "relocated_4") < 120
    assert _first(run, "contact_break_4") is None
    assert _first(run, "reoriented") is not None and not run["failed"].any()


# 4. pure functions ---------------------------------------------------------------------------------------------

@pytest.mark.timeout(60)
def test_workspace_clip():
    p = model.Params()
    b = model.bases(p)
    out = b / np.linalg.norm(b, axis=1, keepdims=True)
    far = b + 0.5 * np.array([[0.0, 1.0], [0.0, -1.0], [1.0, 0.0], [-1.0, 0.0]])
    inside = b - 0.1 * out
    target = np.concatenate([far[:2], inside[2:]])
    clipped, flag = control.clip_ring(jnp.asarray(target), p)
    r = np.linalg.norm(np.asarray(clipped) - b, axis=1)
    np.testing.assert_allclose(r[:2], p.r_max, rtol=1e-5)
    np.testing.assert_allclose(np.asarray(clipped)[2:], inside[2:], atol=1e-7)
    assert list(np.asarray(flag)) == [True, True, False, False]
    near, flag = control.clip_ring(jnp.asarray(b + 0.01 * out), p)          # too close to the base: r_min
    np.testing.assert_allclose(np.linalg.norm(np.asarray(near) - b, axis=1), p.r_min, rtol=1e-5)
    assert np.asarray(flag).all()


@pytest.mark.timeout(60)
def test_edges_and_relocation_mask():
    lv0 = detect.init_levels(N)
    lv1 = dataclasses.replace(lv0, touching=jnp.array([True, True, False, False]), closure=jnp.array(True),
                              unstable=jnp.array(True), slip_steps=jnp.array(3, jnp.int32),
                              workspace=jnp.array([False, True, False, False]))
    channels = detect.channels(N)
    ev = detect.edges(lv0, lv1, jnp.array([False, True, False, False]), jnp.zeros(N, bool))
    got = {channels[k] for k in np.flatnonzero(np.asarray(ev))}
    assert got == {"contact_made_1", "workspace_2", "force_closure", "unstable_contact"}
    ev = detect.edges(lv1, lv0, jnp.zeros(N, bool), jnp.zeros(N, bool))
    got = {channels[k] for k in np.flatnonzero(np.asarray(ev))}
    assert got == {"contact_break_1", "contact_break_2", "no_force_closure"}
    ev = detect.edges(lv0, dataclasses.replace(lv0, goal=jnp.array(True)), jnp.zeros(N, bool),
                      jnp.array([False, False, True, False]))
    assert {channels[k] for k in np.flatnonzero(np.asarray(ev))} == {"reoriented", "relocated_3"}


@pytest.mark.timeout(240)
def test_step_has_no_lapack_call(env):
    """The XLA:CPU deadlock seen here was two LAPACK FFI kernels (Cholesky of MJX's Newton solver and dense mass
    matrix) blocking both intra-op threads in ParallelBatchMap; the CG solver with a sparse Jacobian has no
    custom call at all, so that cannot happen."""
    import re

    s = jax.eval_shape(env.reset, jax.random.PRNGKey(0))           # shapes only: nothing runs eagerly
    batch = jax.tree_util.tree_map(lambda x: jax.ShapeDtypeStruct((2,) + x.shape, x.dtype), s)
    hlo = jax.jit(jax.vmap(env.step)).lower(batch, jax.ShapeDtypeStruct((2,), jnp.int32)).as_text()
    assert "stablehlo.add" in hlo
    assert re.findall(r"custom_call @(\w+)", hlo) == []


def _contacts(dist, f_n, pos=None, normal=None):
    n = np.asarray(model.face_normals(P))
    pos = (-(0.1 * n)) if pos is None else pos  # any points: only the closure test reads them
    return contacts.Contacts(dist=jnp.asarray(dist, jnp.float32), pos=jnp.asarray(pos, jnp.float32),
                             normal=jnp.asarray(-n if normal is None else normal, jnp.float32),
                             f_n=jnp.asarray(f_n, jnp.float32), f_t=jnp.zeros(N, jnp.float32),
                             v_t=jnp.zeros(N, jnp.float32))


def _ctrl(modes):
    return dataclasses.replace(control.init(jnp.zeros(3), N), mode=jnp.asarray(modes, jnp.int32))


def _four_face_grasp(p):
    """All four fingers on their slots of the unrotated object (a force-closure grasp)."""
    pos, n = control.slot_world(jnp.zeros(3), control.initial_slots(p.agents), p)
    return pos - n * p.finger_radius, -n


@pytest.mark.timeout(60)
def test_closure_counts_only_the_contacts_the_plant_model_counts():
    p = P
    pos, normal = _four_face_grasp(p)
    con = _contacts([-1e-3] * 4, [1.0] * 4, pos, normal)
    obj, clipped = jnp.zeros(3), jnp.zeros(4, bool)
    L, M, R = control.LEAVE, control.MOVE, control.RETRACT
    prev = dataclasses.replace(detect.init_levels(N), touching=jnp.ones(4, bool))
    assert bool(detect.levels(prev, con, obj, _ctrl([H, H, H, H]), clipped, p).closure)
    # two fingers relocating: the plant model's CONTACTS has 2 and closure needs 3 (they still touch here)
    lv = detect.levels(prev, con, obj, _ctrl([H, L, H, M]), clipped, p)
    assert bool(lv.touching.all()) and not bool(lv.closure)
    assert bool(detect.levels(prev, con, obj, _ctrl([H, H, H, R]), clipped, p).closure)  # retracting: still in


@pytest.mark.timeout(60)
def test_retracting_finger_cannot_make_contact_but_loses_it():
    p = P
    con = _contacts([-1e-3] * 4, [1.0] * 4)
    obj, clipped = jnp.zeros(3), jnp.zeros(4, bool)
    A, R = control.APPROACH, control.RETRACT
    lv = detect.levels(detect.init_levels(N), con, obj, _ctrl([A, R, A, R]), clipped, p)
    assert np.asarray(lv.touching).tolist() == [True, False, True, False]
    prev = dataclasses.replace(detect.init_levels(N), touching=jnp.ones(4, bool))
    lv = detect.levels(prev, _contacts([-1e-3, 0.01, -1e-3, -1e-3], [1.0, 0, 1, 1]), obj, _ctrl([A, R, A, R]),
                       clipped, p)
    assert np.asarray(lv.touching).tolist() == [True, False, True, True]


@pytest.mark.timeout(60)
def test_workspace_limit_is_latched_while_holding():
    p = P
    con = _contacts([-1e-3] * 4, [1.0] * 4)
    obj = jnp.zeros(3)
    A, L = control.APPROACH, control.LEAVE
    on = jnp.array([True, False, False, False])
    lv0 = detect.init_levels(N)
    lv1 = detect.levels(lv0, con, obj, _ctrl([H] * 4), on, p)
    lv2 = detect.levels(lv1, con, obj, _ctrl([H] * 4), jnp.zeros(4, bool), p)  # the clip flickers off: latched
    lv3 = detect.levels(lv2, con, obj, _ctrl([H] * 4), on, p)
    k = detect.channels(N).index("workspace_1")
    fired = [bool(detect.edges(a, b, jnp.zeros(4, bool), jnp.zeros(4, bool))[k])
             for a, b in ((lv0, lv1), (lv1, lv2), (lv2, lv3))]
    assert fired == [True, False, False]
    for mode in (A, L):                                                     # released by contact loss or relocation
        assert not bool(detect.levels(lv3, con, obj, _ctrl([mode, H, H, H]), jnp.zeros(4, bool), p).workspace[0])


@pytest.mark.timeout(60)
def test_misalignment_is_judged_before_contact():
    p = P
    obj = jnp.array([0.0, 0.0, 1.2])   # turned far: every slot's push direction is off its normal
    A = control.APPROACH
    assert bool(detect.levels(detect.init_levels(N), _contacts([0.05] * 4, [0.0] * 4), obj, _ctrl([A] * 4),
                              jnp.zeros(4, bool), p).misaligned.all())
    lv = detect.levels(detect.init_levels(N), _contacts([-1e-3] * 4, [1.0] * 4), obj, _ctrl([A] * 4),
                       jnp.zeros(4, bool), p)
    assert not bool(lv.misaligned.any())
