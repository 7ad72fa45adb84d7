"""The detectors that turn the physics into the DES model's uncontrollable events (physics review fixes):
the true finger-box distance for the contact-break hysteresis, workspace_i only from a finger still holding,
unstable_contact only for a holding contact that actually slides at the physical friction cone's edge,
reoriented only with the object lifted off its pegs and held at rest (the penetration of a stiff contact:
test_physics)."""
import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.manipulation import contacts, control, detect, model

H, A, R, L = control.HOLD, control.APPROACH, control.RETRACT, control.LEAVE
P = model.Params()
N = P.agents                      # agents 1-4 on the right, left, bottom and top faces
NO_CLIP = jnp.zeros(N, bool)


def _place(obj, gaps, p=P):
    """Finger i on the centre of its face of the object at pose ``obj``, its surface ``gaps[i]`` (m) off the face
    (negative: pressed in); returns float[N, 2] finger centres."""
    c, s = np.cos(obj[2]), np.sin(obj[2])
    rot = np.array([[c, -s], [s, c]])
    n = model.face_normals(p) @ rot.T
    return np.asarray(obj[:2]) + (p.half_size + p.finger_radius + np.asarray(gaps)[:, None]) * n


def _mjx_dist(env, ps):
    """MJX's own ``dist`` of each finger's contact slot (found by the finger's geom): float[N]."""
    data = ps._impl if hasattr(ps, "_impl") else ps
    geom, dist = np.asarray(data.contact.geom), np.asarray(data.contact.dist)
    return np.array([dist[np.flatnonzero((geom == g).any(axis=1))[0]] for g in env.finger_geoms])


def _q(obj, fingers):
    return jnp.concatenate([jnp.asarray(obj, jnp.float32), jnp.asarray(fingers, jnp.float32).reshape(-1)])


def _ctrl(modes):
    return dataclasses.replace(control.init(jnp.zeros(3), N), mode=jnp.asarray(modes, jnp.int32))


def _contacts(dist=(-1e-3,) * 4, f_n=(1.0,) * 4, f_t=(0.0,) * 4, v_t=(0.0,) * 4, pos=None, normal=None):
    n = np.asarray(model.face_normals(P))
    return contacts.Contacts(dist=jnp.asarray(dist, jnp.float32),
                             pos=jnp.asarray(-0.1 * n if pos is None else pos, jnp.float32),
                             normal=jnp.asarray(-n if normal is None else normal, jnp.float32),
                             f_n=jnp.asarray(f_n, jnp.float32), f_t=jnp.asarray(f_t, jnp.float32),
                             v_t=jnp.asarray(v_t, jnp.float32))


def _events(prev, new, relocating=NO_CLIP):
    ev = np.asarray(detect.edges(prev, new, relocating, jnp.zeros(N, bool)))
    return {CHANNELS[k] for k in np.flatnonzero(ev)}


CHANNELS = detect.channels(N)
_levels = jax.jit(detect.levels, static_argnums=5)
HELD = dataclasses.replace(detect.init_levels(N), touching=jnp.ones(N, bool))


# 1. contact distance -------------------------------------------------------------------------------------------

@pytest.mark.timeout(240)
def test_geometric_distance_is_the_true_gap_and_matches_mjx_in_contact(env, init_state):
    """MJX's sphere-box dist is a 1.0 sentinel off the surface; the decoded dist is the real signed gap, corners
    included, and equals MJX's wherever MJX reports contact."""
    obj = np.array([0.01, 0.03, 0.3])          # lifted clear of the pegs (its lowest corner 5 mm above them)
    gaps = np.array([0.001, -0.002, 0.003, -0.0005])
    fingers = _place(obj, gaps)
    # finger 4 instead off the box's corner (+a, −a), 2 mm from it along the diagonal
    c, s = np.cos(obj[2]), np.sin(obj[2])
    rot = np.array([[c, -s], [s, c]])
    corner = np.array([P.half_size, -P.half_size])
    fingers[3] = obj[:2] + rot @ (corner + (P.finger_radius + 0.002) * np.array([1, -1]) / np.sqrt(2))
    gaps[3] = 0.002
    ps = init_state(_q(obj, fingers), jnp.zeros(11))
    mjx_dist = _mjx_dist(env, ps)
    assert mjx_dist[0] == pytest.approx(1.0)                  # the sentinel this fixes
    con = contacts.decode(ps, P, env.finger_geoms)
    np.testing.assert_allclose(np.asarray(con.dist), gaps, atol=2e-6)
    inside = mjx_dist <= 0
    assert inside.tolist() == [False, True, False, False]
    np.testing.assert_allclose(np.asarray(con.dist)[inside], mjx_dist[inside], atol=2e-6)


@pytest.mark.timeout(240)
def test_contact_inside_the_break_band_is_kept_and_beyond_it_breaks(env, init_state):
    """After touching, a finger 1 mm off the surface (inside the 2 mm hysteresis) still touches; one 3 mm off
    has broken contact. With MJX's sentinel both broke at once, so contacts chattered."""
    assert 0.001 < P.break_dist < 0.003
    obj = np.array([0.0, 0.02, 0.1])           # clear of the pegs
    ps = init_state(_q(obj, _place(obj, [0.001, 0.003, -0.001, -0.001])), jnp.zeros(11))
    con = contacts.decode(ps, P, env.finger_geoms)
    lv = _levels(HELD, con, jnp.asarray(obj, jnp.float32), _ctrl([H] * 4), NO_CLIP, P)
    assert np.asarray(lv.touching).tolist() == [True, False, True, True]
    assert _events(HELD, lv) >= {"contact_break_2"} and "contact_break_1" not in _events(HELD, lv)
    # and from scratch a finger 1 mm off does not make contact (on at dist ≤ 0 with force); the pressed ones do
    # where MJX's solve gave them force (the free object's weight rests on the bottom finger, agent 3)
    lv0 = _levels(detect.init_levels(N), con, jnp.asarray(obj, jnp.float32), _ctrl([A] * 4), NO_CLIP, P)
    pressed = np.asarray(con.f_n) > P.touch_force
    assert pressed[2] and not pressed[:2].any()
    assert np.asarray(lv0.touching).tolist() == [False, False, True, bool(pressed[3])]


@pytest.mark.timeout(240)
def test_sliding_velocity_is_the_fingers_motion_over_the_surface(env, init_state):
    """v_t: the finger's velocity less that of the surface point under it, along ẑ × n (n inward)."""
    obj = np.array([0.0, 0.0, 0.0])
    fingers = _place(obj, [-0.001] * 4)
    qd = np.zeros(11)
    qd[2] = 0.5                       # the object turns at 0.5 rad/s: surface points at face centres move at 0.05 m/s
    qd[3:5] = [0.0, 0.05]             # finger 1 (+x face) moves with its surface point: no sliding
    qd[9:11] = [0.03, 0.0]            # finger 4 (+y face): surface moves along −x at 0.05, the finger along +x
    # fingers 2 (−x face) and 3 (−y face) stand still while their surface points move on at 0.05 m/s
    con = contacts.decode(init_state(_q(obj, fingers), jnp.asarray(qd, jnp.float32)), P, env.finger_geoms)
    # tangents ẑ × n with n inward: finger 1 (0, −1), finger 2 (0, 1), finger 3 (−1, 0), finger 4 (1, 0)
    np.testing.assert_allclose(np.asarray(con.v_t), [0.0, 0.05, 0.05, 0.08], atol=1e-5)


@pytest.mark.timeout(60)
def test_blocked_finger_hitting_the_surface_does_not_make_contact():
    """A finger found misaligned just before it touches (BLOCKED: backing off to its stand-off) may still hit the
    surface; the plant model has no contact_made_i in Misaligned, so that touch is not a contact (as for a
    retracting finger). Seen once in 41,055 detections of the demo's 1,024 environments."""
    from symsup.examples.bundled import load_manipulation4

    lv = _levels(detect.init_levels(N), _contacts(), jnp.zeros(3), _ctrl([control.BLOCKED, A, A, A]), NO_CLIP, P)
    assert np.asarray(lv.touching).tolist() == [False, True, True, True]
    assert "contact_made_1" not in _events(detect.init_levels(N), lv)
    agent = next(a for a in load_manipulation4().plants if a.name == "AGENT_1")
    assert agent.delta("contact_made_1", "Misaligned") is None


@pytest.mark.timeout(60)
def test_finger_at_home_touched_by_the_object_does_not_make_contact():
    """contact_made_i is an approach reaching the surface; a finger at rest at home (the plant model's Free has no
    contact_made_i) that the object falls onto, released after the goal, makes none."""
    lv = _levels(detect.init_levels(N), _contacts(), jnp.zeros(3), _ctrl([control.HOME, A, control.HOME, A]),
                 NO_CLIP, P)
    assert np.asarray(lv.touching).tolist() == [False, True, False, True]
    assert not {"contact_made_1", "contact_made_3"} & _events(detect.init_levels(N), lv)


# 2. workspace_i in the step of contact_break_i -----------------------------------------------------------------

@pytest.mark.timeout(60)
def test_workspace_not_reported_by_a_finger_losing_contact_in_the_same_step():
    """Fingers 1 and 2 hold with their set-points clipped; finger 1 loses contact in this step. Only finger 2
    reports its limit: the plant model has workspace_i only from Contact, and contact_break_1 (applied first)
    has put agent 1 back to Approaching."""
    con = _contacts(dist=(0.01, -1e-3, -1e-3, -1e-3), f_n=(0.0, 1.0, 1.0, 1.0))
    lv = _levels(HELD, con, jnp.zeros(3), _ctrl([H] * 4), jnp.array([True, True, False, False]), P)
    got = _events(HELD, lv)
    assert "contact_break_1" in got and "workspace_2" in got
    assert "workspace_1" not in got
    assert np.asarray(lv.workspace).tolist() == [False, True, False, False]


@pytest.mark.timeout(60)
def test_contact_break_with_workspace_limit_is_accepted_by_the_plant_model():
    """The same step through the bundled plant model's AGENT_1 (holding: Contact), its detections in the order the
    rollout applies them (channels(N)): every one is defined, none refused as a mismatch."""
    from symsup.examples.bundled import load_manipulation4

    agent = next(a for a in load_manipulation4().plants if a.name == "AGENT_1")
    con = _contacts(dist=(0.01, -1e-3, -1e-3, -1e-3), f_n=(0.0, 1.0, 1.0, 1.0))
    lv = _levels(HELD, con, jnp.zeros(3), _ctrl([H] * 4), jnp.array([True, False, False, False]), P)
    det = [c for c in CHANNELS if c in _events(HELD, lv) and c in agent.event_names]
    assert det == ["contact_break_1"]
    state = "Contact"
    for e in det:
        state = agent.delta(e, state)
        assert state is not None, e
    assert agent.delta("workspace_1", "Approaching") is None        # what the old detector ran into


# 3. unstable_contact -------------------------------------------------------------------------------------------

def _run_levels(con, modes, steps=P.slip_steps + 3, prev=HELD):
    """Levels over ``steps`` steps with the same contacts; the unstable level at each step."""
    out = []
    for _ in range(steps):
        prev = _levels(prev, con, jnp.zeros(3), _ctrl(modes), NO_CLIP, P)
        out.append(bool(prev.unstable))
    return out


@pytest.mark.timeout(60)
def test_retracting_or_relocating_finger_sliding_is_not_unstable():
    edge = P.friction * 1.0
    con = _contacts(f_t=(edge, 0.0, 0.0, 0.0), v_t=(0.05, 0.0, 0.0, 0.0))
    assert not any(_run_levels(con, [R, H, H, H]))
    assert not any(_run_levels(con, [L, H, H, H]))


@pytest.mark.timeout(60)
def test_holding_contact_inside_the_physical_cone_that_does_not_move_is_stable():
    ratio = 0.65                                            # outside the model's cone, inside the physical one
    assert P.mu_model < ratio < 0.95 * P.friction
    assert not any(_run_levels(_contacts(f_t=(ratio, 0.0, 0.0, 0.0)), [H] * 4))
    # at the cone's edge but stuck (no motion over the surface): not (yet) slipping
    assert not any(_run_levels(_contacts(f_t=(P.friction, 0.0, 0.0, 0.0)), [H] * 4))


@pytest.mark.timeout(60)
def test_holding_contact_sliding_at_the_cone_edge_is_unstable():
    con = _contacts(f_t=(0.0, 0.0, -P.friction * 2.0, 0.0), f_n=(1.0, 1.0, 2.0, 1.0), v_t=(0.0, 0.0, -0.05, 0.0))
    got = _run_levels(con, [H] * 4)
    assert got == [False] * (P.slip_steps - 1) + [True] * (len(got) - P.slip_steps + 1)   # after slip_steps


@pytest.mark.timeout(60)
def test_slipping_interrupted_for_one_step_counts_again_from_zero():
    """The count is of consecutive steps: slip_steps − 1 sliding steps, one step stuck, slip_steps − 1 sliding
    again: never unstable; one more sliding step: unstable."""
    sliding = _contacts(f_t=(0.0, 0.0, -P.friction * 2.0, 0.0), f_n=(1.0, 1.0, 2.0, 1.0), v_t=(0.0, 0.0, -0.05, 0.0))
    stuck = _contacts(f_t=(0.0, 0.0, -P.friction * 2.0, 0.0), f_n=(1.0, 1.0, 2.0, 1.0))
    lv, got = HELD, []
    for con in [sliding] * (P.slip_steps - 1) + [stuck] + [sliding] * P.slip_steps:
        lv = _levels(lv, con, jnp.zeros(3), _ctrl([H] * 4), NO_CLIP, P)
        got.append(bool(lv.unstable))
    assert got == [False] * (2 * P.slip_steps - 1) + [True]


# 4. reoriented -------------------------------------------------------------------------------------------------

LIFTED = P.lift_height           # the object's height above its rest position (control.init's rest: y = 0)


def _grasp(theta, y=LIFTED):
    """The contacts of four fingers on their slots of the object at (0, y) turned to θ (force closure), and its
    pose."""
    obj = jnp.array([0.0, y, theta], jnp.float32)
    pos, n = control.slot_world(obj, control.initial_slots(N), P)
    return _contacts(pos=pos - n * P.finger_radius, normal=-n), obj


@pytest.mark.timeout(60)
def test_reoriented_only_when_held_at_rest_within_tolerance():
    """The object, lifted, turning at 1 rad/s through the tolerance band is not reoriented; once it has stopped
    inside it, in force closure, for rest_steps steps, it is (once)."""
    lv = HELD
    turning = [0.40 + P.timestep * (k + 1) for k in range(int(0.1 / P.timestep))]        # 0.405 … 0.5 at 1 rad/s
    for th in turning:
        con, obj = _grasp(th)
        lv = _levels(lv, con, obj, _ctrl([H] * 4), NO_CLIP, P)
        assert bool(lv.closure)
        assert not bool(lv.goal), th
    fired = []
    for _ in range(P.rest_steps + 3):
        new = _levels(lv, *_grasp(turning[-1]), _ctrl([H] * 4), NO_CLIP, P)
        fired.append("reoriented" in _events(lv, new))
        lv = new
    assert fired == [False] * (P.rest_steps - 1) + [True] + [False] * 3


@pytest.mark.timeout(60)
def test_reoriented_needs_closure_the_tolerance_and_the_lift():
    for theta, y, modes in ((P.goal_angle, LIFTED, [H, L, H, L]),              # at rest, lifted, not in closure
                            (P.goal_angle + 2 * P.goal_tol, LIFTED, [H] * 4),  # at rest, held, off the goal
                            (P.goal_angle, 0.45 * P.lift_height, [H] * 4),      # held at the goal, not lifted
                            (P.goal_angle, 0.0, [H] * 4)):                      # ... on its pegs
        lv = HELD
        for _ in range(P.rest_steps + 3):
            lv = _levels(lv, *_grasp(theta, y), _ctrl(modes), NO_CLIP, P)
            assert bool(lv.closure) == (modes == [H] * 4)
        assert not bool(lv.goal), (theta, y, modes)
    # lifted half the lift height above the controllers' rest position: reoriented
    rest = dataclasses.replace(_ctrl([H] * 4), rest=jnp.array([0.0, -0.01]))
    for y, goal in ((-0.01 + 0.55 * P.lift_height, True), (-0.01 + 0.45 * P.lift_height, False)):
        lv = HELD
        for _ in range(P.rest_steps + 3):
            lv = _levels(lv, *_grasp(P.goal_angle, y), rest, NO_CLIP, P)
        assert bool(lv.goal) == goal, y


@pytest.mark.timeout(60)
def test_goal_is_latched():
    """Once reached, the goal level stays up (reoriented is reported once), whatever the object does after."""
    lv = HELD
    for _ in range(P.rest_steps + 1):
        lv = _levels(lv, *_grasp(P.goal_angle), _ctrl([H] * 4), NO_CLIP, P)
    assert bool(lv.goal)
    new = _levels(lv, *_grasp(0.0, 0.0), _ctrl([control.RETRACT] * 4), NO_CLIP, P)
    assert bool(new.goal) and "reoriented" not in _events(lv, new)
