"""The N-agent scene's geometry for N = 3 … 8 (numpy and MuJoCo's model, no JAX compile): faces and lanes, slots
that do not overlap on a shared face, pegs clear of every slot and home, slots and homes inside their agents'
rings, the MJCF model's bodies and geoms, and the command and channel names against the DES model's events."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from jaxsim.manipulation import control, detect, model

pytestmark = pytest.mark.timeout(120)

AGENTS = range(3, 9)


def _params(n: int) -> model.Params:
    return model.Params(agents=n)


def _cross(a, b):
    """The z component of a × b for planar vectors (numpy 2 deprecates np.cross on 2-vectors)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@pytest.mark.parametrize("n", [0, 1, 2, 9, 10])
def test_agent_count_outside_three_to_eight_is_refused(n):
    with pytest.raises(ValueError, match="3 to 8 agents"):
        model.Params(agents=n)


@pytest.mark.parametrize("n", AGENTS)
def test_faces_in_order_right_left_bottom_top_then_round_again(n):
    p = _params(n)
    faces, lanes = model.layout(p)
    right, left, bottom, top = 0, 2, 3, 1             # face k's outward normal is at k·π/2
    assert faces.tolist() == [(right, left, bottom, top)[i % 4] for i in range(n)]
    for f in set(faces.tolist()):
        share = np.flatnonzero(faces == f)
        assert len(share) <= 2
        expect = [-p.lane_offset, p.lane_offset] if len(share) == 2 else [0.0]
        np.testing.assert_allclose(lanes[share], expect)
    normals = model.face_normals(p)
    np.testing.assert_allclose(normals, np.stack([np.cos(faces * np.pi / 2), np.sin(faces * np.pi / 2)], 1),
                               atol=1e-12)
    # the bases sit base_radius out along the face normal, offset along the face to the lane
    b = model.bases(p)
    np.testing.assert_allclose(np.sum(b * normals, axis=1), p.base_radius, atol=1e-12)
    np.testing.assert_allclose(_cross(normals, b), lanes, atol=1e-12)
    assert model.slots(p).shape == (n, model.N_SLOTS, 2) and model.homes(p).shape == (n, 2)


@pytest.mark.parametrize("n", AGENTS)
def test_slots_do_not_overlap(n):
    """No two agents' slots (fingertip discs, finger centres on the surface) overlap, whichever slot each holds:
    agents sharing a face work in their own lanes."""
    p = _params(n)
    slots = model.slots(p)
    for i, j in itertools.combinations(range(n), 2):
        gap = np.linalg.norm(slots[i][:, None, :] - slots[j][None, :, :], axis=2)
        assert gap.min() > 2 * p.finger_radius, (i + 1, j + 1, gap.min())
    # and every slot is on its face: the finger centre one radius out of the surface, within the face
    normals = model.face_normals(p)
    depth = np.einsum("isk,ik->is", slots, normals)
    np.testing.assert_allclose(depth, p.half_size + p.finger_radius, atol=1e-12)
    along = np.abs(_cross(normals[:, None, :], slots))
    assert along.max() <= p.half_size - p.finger_radius


@pytest.mark.parametrize("n", AGENTS)
def test_pegs_are_clear_of_every_slot_and_home(n):
    p = _params(n)
    pegs = model.pegs(p)
    np.testing.assert_allclose(pegs[:, 1] + p.peg_radius, -p.half_size)   # the bottom face rests on them
    clear = p.finger_radius + p.peg_radius
    slots = model.slots(p).reshape(-1, 2)
    for where in (slots, model.homes(p), model.bases(p)):
        gap = np.linalg.norm(where[:, None, :] - pegs[None], axis=2)
        assert gap.min() > clear, gap.min()
    # the grip set-points too (grip_depth inside the surface, 1.5 times while adjusting)
    normals = np.repeat(model.face_normals(p), model.N_SLOTS, axis=0)
    for depth in (p.grip_depth, 1.5 * p.grip_depth, p.approach_depth):
        gap = np.linalg.norm((slots - depth * normals)[:, None, :] - pegs[None], axis=2)
        assert gap.min() > clear, (depth, gap.min())


@pytest.mark.parametrize("n", AGENTS)
def test_slots_and_homes_are_inside_their_agents_rings(n):
    p = _params(n)
    b = model.bases(p)
    inside = lambda r: (r >= p.r_min) & (r <= p.r_max)  # noqa: E731
    assert inside(np.linalg.norm(model.homes(p) - b, axis=1)).all()
    for depth in (0.0, p.grip_depth, 1.5 * p.grip_depth, -p.clearance):     # on, gripping, squeezing, stand-off
        pts = model.slots(p) - depth * model.face_normals(p)[:, None, :]
        r = np.linalg.norm(pts - b[:, None, :], axis=2)
        assert inside(r).all(), (depth, r)
    # so the ring clip leaves them alone
    home, flag = control.clip_ring(model.homes(p), p)
    np.testing.assert_allclose(np.asarray(home), model.homes(p), atol=1e-6)
    assert not np.asarray(flag).any()


@pytest.mark.parametrize("n", AGENTS)
def test_homes_are_clear_of_the_turning_box(n):
    """A free finger at home is clear of the box turned any way (its corners' circle plus a finger), with a
    margin for the object's drift."""
    p = _params(n)
    reach = p.half_size * np.sqrt(2) + p.finger_radius
    assert np.all(np.linalg.norm(model.homes(p), axis=1) - reach > 0.03)


@pytest.mark.parametrize("n", AGENTS)
def test_mjcf_has_one_finger_body_servo_pair_and_contact_pair_per_agent(n):
    import mujoco

    from jaxsim.manipulation import contacts

    p = _params(n)
    m = mujoco.MjModel.from_xml_string(model.mjcf_xml(p))
    assert m.nu == 2 * n and m.nq == 3 + 2 * n and m.npair == n + 2
    geoms = contacts.finger_geoms(m, p)
    assert len(set(geoms.tolist())) == n and (geoms >= 0).all()
    for i in range(n):
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"finger{i}")
        assert m.body_gravcomp[body] == 1.0                     # the finger's own weight compensated
    np.testing.assert_allclose(m.opt.gravity, [0.0, -p.gravity, 0.0])
    # collisions only through the pairs: finger-object and peg-object
    obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "object")
    pairs = {tuple(sorted(x)) for x in zip(m.pair_geom1.tolist(), m.pair_geom2.tolist())}
    pegs = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"peg{k}") for k in range(2)}
    assert pairs == {tuple(sorted((g, obj))) for g in geoms.tolist() + sorted(pegs)}
    assert (m.geom_contype == 0).all() and (m.geom_conaffinity == 0).all()


@pytest.mark.parametrize("n", AGENTS)
def test_commands_and_channels_are_the_models_events(n):
    from jaxsim.manipulation.scenario import fingers_problem

    problem = fingers_problem(n)
    names = control.commands(n)
    assert names[0] == "none" and len(names) == len(set(names)) == 4 * n + 3
    assert set(names[1:]) == {e.name for e in problem.events if e.controllable}
    assert set(detect.channels(n)) == {e.name for e in problem.events if not e.controllable}
    assert len(detect.channels(n)) == 5 * n + 4
    for k, name in enumerate(names):
        assert control.command_id(n, name) == k
    assert control.command_id(n, "contact_made_1") == 0 and control.command_id(n, f"approach_{n + 1}") == 0
    # commands decode to their agent and kind as control.command reads them (1 … N per kind)
    for i in range(1, n + 1):
        for kind_no, kind in enumerate(("approach", "retract", "relocate", "realign")):
            cmd = control.command_id(n, f"{kind}_{i}")
            assert ((cmd - 1) % n, (cmd - 1) // n) == (i - 1, kind_no)
    assert control.initial_slots(n).tolist() == [i % 2 for i in range(n)]
