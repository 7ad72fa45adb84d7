"""The transport's physics, controllers and detectors (jaxsim.transport.sim) on one environment against
hand-computed situations: the command and channel names, the scene's layout and the robot–box distance, the
floor's drag, a robot docking and undocking, two crossing routes (near, then a collision without a stop; clear
after a stop and a retreat), the team pushing with one robot (the object turns away and stalls) and with all
(it reaches its goal square), and the failure levels of hand-placed states. One jitted step; no run is longer
than 200 steps."""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.transport import model, sim as tsim
from jaxsim.transport.model import Params

pytestmark = pytest.mark.timeout(300)

P = Params(robots=4)
LOST, COLLISION = tsim.KINDS.index("lost"), tsim.KINDS.index("collision")
CH = tsim.channels(P)


@pytest.fixture(scope="module")
def sim():
    return tsim.TransportSim(P)


@pytest.fixture(scope="module")
def step(sim):
    return jax.jit(sim.step)


@pytest.fixture(scope="module")
def reset(sim):
    return jax.jit(sim.reset)


def _cmd(name: str) -> jnp.ndarray:
    return jnp.int32(tsim.command_id(P, name))


def _run(step, s, plan: dict[int, str], steps: int):
    """Run ``steps`` steps issuing ``plan[t]`` at step t; returns the final state and per step the detected
    channel names and the failures that began."""
    events, failed = [], []
    for t in range(steps):
        s = step(s, _cmd(plan[t]) if t in plan else jnp.int32(0))
        events.append({CH[k] for k in np.flatnonzero(np.asarray(s.detected))})
        failed.append(np.asarray(s.failed))
    return s, events, np.array(failed)


def _first(events, name: str) -> int:
    return next(t for t, e in enumerate(events) if name in e)


def _placed(s, q, depot=None, centre=0.0):
    """``s`` with the physics at joint positions ``q`` (object x, y, θ, then the robots' x, y) at rest, its depots
    ``depot`` (None: unchanged) and friction centre ``centre``."""
    q = jnp.asarray(q, jnp.float32)
    zero = jnp.zeros_like(q)
    ps = s.pipeline_state.replace(qpos=q, qvel=zero, q=q, qd=zero)
    return dataclasses.replace(s, pipeline_state=ps, depot=s.depot if depot is None else jnp.asarray(depot),
                               centre=jnp.float32(centre), gap=tsim.smallest_gap(ps.q[3:].reshape(-1, 2), P))


def _lanes_in_order(sim, reset, centre=0.0):
    """An episode's first state with every robot at the depot of its own lane, the object at the origin."""
    s = reset(jax.random.PRNGKey(0))
    depot = np.stack([np.full(P.robots, P.depot_x), P.lanes], -1)
    return _placed(s, np.concatenate([[0.0, 0.0, 0.0], depot.reshape(-1)]), depot, centre)


def test_names_and_layout():
    assert tsim.command_id(P, "dock_1") == 1 and tsim.command_id(P, "undock_1") == 2
    assert tsim.command_id(P, "undock_4") == 8 and tsim.command_id(P, "push") == 9
    assert tsim.command_id(P, "stop") == 10 and tsim.command_id(P, "contact_1") == 0
    assert CH[:4] == ("contact_1", "contact_2", "contact_3", "contact_4") and CH[8:13] == (
        "home_1", "home_2", "home_3", "home_4", "halted")
    partner = tsim.partners(P)
    assert CH[partner[CH.index("near")]] == "clear" and CH[partner[CH.index("lost_2")]] == "contact_2"
    assert partner[CH.index("home_1")] == -1 and partner[CH.index("halted")] == -1
    # slots 0.14 m apart, centred; a_y = N · 0.14 / 2; the route's rows: depot 0.56 m behind the face
    np.testing.assert_allclose(P.lanes, [-0.21, -0.07, 0.07, 0.21])
    assert P.half_width == pytest.approx(0.28)
    assert P.depot_x == pytest.approx(-(0.06 + 0.02 + 0.10 + 0.08 + 0.16 + 0.12))
    assert P.max_offset == pytest.approx(0.7 * 0.21)
    with pytest.raises(ValueError):
        Params(robots=2)


def test_face_distance_and_gap_by_hand():
    pose = jnp.array([0.0, 0.0, 0.0])
    centres = jnp.array([[-0.06 - 0.02 - 0.005, 0.1],     # 5 mm behind the rear face
                         [0.0, 0.28 + 0.02 + 0.01],        # 1 cm beside the side face
                         [0.06 + 0.03, 0.28 + 0.04],       # off the corner (0.06, 0.28): 5 cm, less r
                         [-0.06 - 0.01, 0.0]])             # 1 cm into the face
    np.testing.assert_allclose(tsim.face_distance(pose, centres, P), [0.005, 0.01, 0.05 - 0.02, -0.01], atol=1e-6)
    # the box turned a quarter: the rear face (local −x) faces −y
    turned = tsim.face_distance(jnp.array([0.0, 0.0, np.pi / 2]), jnp.array([[0.0, -0.06 - 0.02 - 0.003]]), P)
    np.testing.assert_allclose(turned, [0.003], atol=1e-6)
    gap = tsim.smallest_gap(jnp.array([[0.0, 0.0], [0.3, 0.0], [0.3, 0.05], [1.0, 1.0]]), P)
    assert float(gap) == pytest.approx(0.05 - 0.04)


def test_reset_depots_swap_pairs(reset):
    lanes = set()
    for k in range(12):
        s = reset(jax.random.PRNGKey(k))
        y = np.asarray(s.depot[:, 1])
        assert np.allclose(np.asarray(s.depot[:, 0]), P.depot_x)
        # robots 1, 2 share lanes 0, 1 and robots 3, 4 lanes 2, 3, each pair in order or swapped
        np.testing.assert_allclose(np.sort(y[:2]), [-0.21, -0.07], atol=1e-6)
        np.testing.assert_allclose(np.sort(y[2:]), [0.07, 0.21], atol=1e-6)
        lanes.add(tuple(np.round(y, 3)))
        np.testing.assert_allclose(np.asarray(s.pipeline_state.q[3:]).reshape(-1, 2), np.asarray(s.depot))
        assert abs(float(s.centre)) <= P.max_offset
    assert len(lanes) > 1


def test_drag_slows_a_coasting_object_and_turns_it_about_its_friction_centre(sim):
    """−c v_P at the friction centre P = (0, e) and −c_r ω: a forward-moving object's drag at e > 0 holds its
    +y side back, a counter-clockwise torque (θ grows)."""
    w = np.asarray(sim.drag(jnp.array([0.0, 0.0, 0.0]), jnp.array([0.2, 0.0, 0.0]), jnp.float32(0.1)))
    # force −c v = −8 N along x at (0, 0.1): torque r × f = 0 · 0 − 0.1 · (−8) = +0.8 N·m
    np.testing.assert_allclose(w, [-P.drag * 0.2, 0.0, 0.0, 0.0, 0.0, 0.1 * P.drag * 0.2], atol=1e-5)
    spin = np.asarray(sim.drag(jnp.array([0.0, 0.0, 0.0]), jnp.array([0.0, 0.0, 1.0]), jnp.float32(0.0)))
    np.testing.assert_allclose(spin, [0.0, 0.0, 0.0, 0.0, 0.0, -P.rot_drag], atol=1e-5)


def test_a_robot_docks_and_undocks(sim, step, reset):
    s = _lanes_in_order(sim, reset)
    s, events, failed = _run(step, s, {0: "dock_2"}, 90)
    t = _first(events, "contact_2")
    assert 20 < t < 80 and int(s.wp[1]) == model.SLOT and bool(s.touching[1])
    assert not any("contact_1" in e or "near" in e for e in events) and not failed.any()
    assert abs(float(s.pipeline_state.q[0])) < 0.005                  # docking does not shove the object
    s, events, _ = _run(step, s, {0: "undock_2"}, 60)
    assert _first(events, "lost_2") < _first(events, "home_2")
    # its safe stop: the staging point, 0.10 m behind the slot
    np.testing.assert_allclose(np.asarray(s.pipeline_state.q[5:7]), [-0.06 - 0.02 - 0.10, -0.07], atol=0.012)
    assert int(s.mode[1]) == tsim.IDLE


def _crossing(sim, reset):
    """Robots 1 and 2 at each other's depots (lanes 1 and 0), 3 and 4 in their own."""
    s = reset(jax.random.PRNGKey(0))
    depot = np.stack([np.full(P.robots, P.depot_x), P.lanes[[1, 0, 2, 3]]], -1)
    return _placed(s, np.concatenate([[0.0, 0.0, 0.0], depot.reshape(-1)]), depot)


def test_crossing_routes_come_near_and_collide_without_a_stop(sim, step, reset):
    s, events, failed = _run(step, _crossing(sim, reset), {0: "dock_1", 1: "dock_2"}, 40)
    near = _first(events, "near")
    hit = int(np.argmax(failed[:, COLLISION]))
    assert failed[:, COLLISION].any() and near < hit, (near, hit)
    assert not failed[:, LOST].any()


def test_a_stop_on_near_keeps_them_apart_and_a_retreat_clears(sim, step, reset):
    s, events, failed = _run(step, _crossing(sim, reset), {0: "dock_1", 1: "dock_2"}, 40)
    near = _first(events, "near")
    s, events, failed = _run(step, _crossing(sim, reset), {0: "dock_1", 1: "dock_2", near + 1: "stop"}, near + 10)
    assert not failed.any() and bool(s.near) and float(s.gap) > 0
    assert (np.asarray(s.mode) == tsim.IDLE).all()
    s, events, failed = _run(step, s, {0: "undock_1", 1: "undock_2"}, 60)
    assert not failed.any() and any("clear" in e for e in events)
    assert "home_1" in set().union(*events) and "home_2" in set().union(*events)


def _docked(sim, step, reset, centre):
    s = _lanes_in_order(sim, reset, centre)
    s, events, _ = _run(step, s, {0: "dock_1", 1: "dock_2", 2: "dock_3", 3: "dock_4"}, 80)
    assert bool(s.touching.all()), np.asarray(s.touching)
    return s


def test_one_pusher_turns_the_object_away(sim, step, reset):
    """Measured: turned by 0.13 rad and 2.4 cm on after 150 steps."""
    s = _lanes_in_order(sim, reset, centre=0.1)
    s, events, _ = _run(step, s, {0: "dock_1"}, 70)
    assert bool(s.touching[0])
    s, events, failed = _run(step, s, {0: "push"}, 150)
    # the drag at e = 0.1 turns the face away from the pusher at −0.21: it slips and stalls short of the goal
    assert any("slip" in e for e in events) and not any("at_goal" in e for e in events)
    assert float(s.pipeline_state.q[2]) > P.slip_angle and float(s.pipeline_state.q[0]) < 0.1


@pytest.mark.parametrize("centre", [-P.max_offset, 0.0, P.max_offset])
def test_the_whole_team_pushes_the_object_to_its_goal_square(sim, step, reset, centre):
    s = _docked(sim, step, reset, centre)
    s, events, failed = _run(step, s, {0: "push"}, 150)
    assert not failed.any()
    t = _first(events, "at_goal")                   # within 2 cm, 5 cm and 0.1 rad of the goal pose
    assert 40 < t < 150
    s, events, failed = _run(step, s, {0: "stop"}, 40)
    assert "halted" in set().union(*events) and not failed.any()


def test_failure_levels_of_placed_states(sim, reset, step):
    s = _lanes_in_order(sim, reset)
    q = np.asarray(s.pipeline_state.q).copy()
    q[2] = P.lost_angle + 0.05                               # turned past the bound
    s1 = step(_placed(s, q), jnp.int32(0))
    assert bool(s1.failed[LOST]) and not bool(s1.failed[COLLISION])
    s2 = step(s1, jnp.int32(0))
    assert bool(s2.failing[LOST]) and not bool(s2.failed[LOST])   # an edge once
    q = np.asarray(s.pipeline_state.q).copy()
    q[1] = P.lost_offset + 0.01                              # off the path
    assert bool(step(_placed(s, q), jnp.int32(0)).failed[LOST])
    q = np.asarray(s.pipeline_state.q).copy()
    q[5:7] = q[3:5] + [0.0, 0.03]                            # two disks 3 cm apart: r = 2 cm each, overlapping
    s3 = step(_placed(s, q), jnp.int32(0))
    assert bool(s3.failed[COLLISION]) and float(s3.gap) < 0 and bool(s3.near)
