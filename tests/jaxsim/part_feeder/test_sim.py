"""The part feeder's physics: the part–paddle gap against hand-computed situations, the command and channel
layout, and the detectors, controllers and failure levels in scripted runs from hand-placed parts (one compiled
scan over every situation): a part stopped by an extended fence comes flush oriented or misoriented, a retract
lets it pass as it is, a sweep with the next fence out turns it into the target orientation, a fence swung
onto a part that has reached it knocks it off the belt, and a part held too long is a jam."""
from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.part_feeder import sim as fsim
from jaxsim.part_feeder.model import Params

pytestmark = pytest.mark.timeout(600)

P = Params(fences=2)
A, B, R = P.half_length, P.half_width, P.fence_radius
X1, X2 = (float(x) for x in P.fence_x)
UP = math.pi / 2


def _gap(x, y, theta, phi1, phi2=0.0):
    return np.asarray(fsim.paddle_distance(jnp.array([x, y, theta]), jnp.array([phi1, phi2]), P))


def test_gap_by_hand():
    # fence 1 across the belt (its axis the line x = x_1), the part's front face 5 mm upstream of its surface
    assert _gap(X1 - R - A - 0.005, 0.0, 0.0, UP)[0] == pytest.approx(0.005, abs=1e-6)
    assert _gap(X1 - R - B - 0.005, 0.0, UP, UP)[0] == pytest.approx(0.005, abs=1e-6)       # turned: half-width b
    # turned by 45°: its leading corner is (a + b)/√2 ahead of its centre
    assert _gap(X1 - R - 0.003 - (A + B) / math.sqrt(2), 0.0, math.pi / 4, UP)[0] == pytest.approx(0.003,
                                                                                                   abs=1e-6)
    # touching or overlapping: 0
    assert _gap(X1 - R - A, 0.0, 0.0, UP)[0] == pytest.approx(0.0, abs=1e-6)
    assert _gap(X1 - R - A + 0.002, 0.0, 0.0, UP)[0] == 0.0
    # retracted (along the belt's edge, y = hinge_y): the part's lower face is b below its centre
    assert _gap(X1 + 0.04, 0.0, 0.0, 0.0)[0] == pytest.approx(0.0 - B - P.hinge_y - R, abs=1e-6)
    # fence 2, extended too, is a spacing further: the perpendicular from the part's front face
    assert _gap(X1 - R - A - 0.005, 0.0, 0.0, UP, UP)[1] == pytest.approx(X2 - (X1 - R - 0.005) - R, abs=1e-6)
    # ... retracted, its nearest point is its hinge end, from the part's lower front corner
    corner = np.array([X1 - R - 0.005, -B])
    assert _gap(X1 - R - A - 0.005, 0.0, 0.0, UP, 0.0)[1] == pytest.approx(
        np.linalg.norm(corner - [X2, P.hinge_y]) - R, abs=1e-6)


def test_commands_and_channels():
    assert [fsim.command_id(P, e) for e in ("extend_1", "retract_1", "sweep_1", "extend_2", "sweep_2")] == \
        [1, 2, 3, 4, 6]
    assert fsim.command_id(P, "extend_3") == 0 and fsim.command_id(P, "contact_1") == 0
    ch = fsim.channels(P)
    assert ch == ("arrive", "reach_1", "reach_2", "contact_1", "contact_2", "oriented_1", "oriented_2",
                  "misoriented_1", "misoriented_2", "lost_1", "lost_2", "passed_1", "passed_2")
    part = fsim.partners(P)
    assert ch[part[ch.index("contact_2")]] == "lost_2" and ch[part[ch.index("lost_1")]] == "contact_1"
    assert part[ch.index("arrive")] == -1
    assert fsim.wrap_pi(jnp.array(math.pi - 0.05)) == pytest.approx(-0.05, abs=1e-6)


T = 330
"""Steps of every scripted situation (3.3 s)."""


def _script(events: dict[int, str]) -> np.ndarray:
    cmds = np.zeros(T, np.int32)
    for t, e in events.items():
        cmds[t] = fsim.command_id(P, e)
    return cmds


# (name, (x, y, θ), fences' φ at the start, commands by step)
SITUATIONS = [
    ("oriented", (X1 - R - A - 0.02, 0.005, 0.15), (UP, 0.0), {0: "extend_1", 150: "retract_1"}),
    ("misoriented", (X1 - R - A - 0.02, -0.005, UP - 0.3), (UP, 0.0), {0: "extend_1"}),
    ("swept", (X1 - R - A - 0.02, 0.0, UP + 0.2), (UP, UP), {0: "extend_1", 1: "extend_2", 80: "sweep_1"}),
    ("knocked", (X1 + 0.04, 0.01, 0.0), (0.0, 0.0), {0: "extend_1"}),
    ("free", (-0.02, 0.0, 0.05), (0.0, 0.0), {}),
]


@pytest.fixture(scope="module")
def runs():
    """Per situation: detected channels, failures that began and the joint positions, per step."""
    sim = fsim.FeederSim(P)

    def run(q0, cmds):
        ps = sim.pipeline_init(q0, jnp.zeros_like(q0), ctrl=sim.controls(q0[3:]))
        s = sim.initial(ps)

        def body(s, c):
            s = sim.step(s, c)
            return s, (s.detected, s.failed, s.pipeline_state.q)

        return jax.lax.scan(body, s, cmds)[1]

    q0 = jnp.array([[*pose, *phi] for _, pose, phi, _ in SITUATIONS])
    cmds = jnp.array([_script(ev) for *_, ev in SITUATIONS])
    det, failed, q = jax.jit(jax.vmap(run))(q0, cmds)
    ch = fsim.channels(P)
    out = {}
    for k, (name, *_) in enumerate(SITUATIONS):
        d = np.asarray(det[k])
        events = [(int(t), ch[j]) for t, j in zip(*np.nonzero(d))]
        out[name] = (events, np.asarray(failed[k]), np.asarray(q[k]))
    return out


def _first(events, name):
    return next((t for t, e in events if e == name), None)


def test_an_extended_fence_turns_the_part_flush_oriented_and_a_retract_lets_it_pass(runs):
    events, failed, q = runs["oriented"]
    names = [e for _, e in events]
    assert names[:4] == ["arrive", "reach_1", "contact_1", "oriented_1"], names
    assert "misoriented_1" not in names
    t = _first(events, "oriented_1")
    assert t < 150 and abs(float(fsim.wrap_pi(q[t, 2]))) < P.orient_tol
    assert _first(events, "lost_1") >= 150                      # the retract at step 150 lets it go
    assert _first(events, "passed_2") is not None                # it passed fence 2 (retracted) too
    exit_step = _first(events, "passed_2")
    assert abs(float(fsim.wrap_pi(q[exit_step, 2]))) < P.exit_tol   # as it was: oriented
    assert not failed.any()


def test_a_part_across_the_belt_comes_flush_misoriented_and_held_too_long_jams(runs):
    events, failed, q = runs["misoriented"]
    names = [e for _, e in events]
    assert names[:4] == ["arrive", "reach_1", "contact_1", "misoriented_1"], names
    assert "oriented_1" not in names and "lost_1" not in names      # held: the belt presses it on the fence
    t = _first(events, "misoriented_1")
    assert abs(abs(float(fsim.wrap_pi(q[t, 2]))) - UP) < P.orient_tol
    jam = np.flatnonzero(failed[:, fsim.KINDS.index("jam")])
    assert len(jam) == 1 and jam[0] > t + P.jam_steps - 50          # the failure's edge, once, after 150 still steps
    assert not failed[:, fsim.KINDS.index("ejected")].any()


def test_a_sweep_with_the_next_fence_out_turns_the_part_into_the_target_orientation(runs):
    events, failed, q = runs["swept"]
    names = [e for _, e in events]
    assert names[:4] == ["arrive", "reach_1", "contact_1", "misoriented_1"], names
    assert _first(events, "lost_1") > 80                          # it went round with the paddle
    assert _first(events, "passed_1") < _first(events, "reach_2") < _first(events, "contact_2")
    t = _first(events, "oriented_2")
    assert t is not None and "misoriented_2" not in names[4:]
    assert abs(float(fsim.wrap_pi(q[t, 2]))) < P.orient_tol
    assert not failed.any()


def test_a_fence_swung_onto_a_part_that_reached_it_knocks_it_off_the_belt(runs):
    events, failed, q = runs["knocked"]
    ejected = np.flatnonzero(failed[:, fsim.KINDS.index("ejected")])
    assert len(ejected) == 1 and ejected[0] < 60
    assert abs(q[ejected[0], 1]) > P.belt_width / 2 >= abs(q[ejected[0] - 1, 1])


def test_a_free_part_rides_the_belt_past_every_fence_once(runs):
    events, failed, q = runs["free"]
    names = [e for _, e in events]
    assert names == ["arrive", "reach_1", "passed_1", "reach_2", "passed_2"]
    times = [t for t, _ in events]
    assert times == sorted(times)
    # at the belt's speed: passed_2 when x = x_2 + length + margin
    v = (q[times[-1], 0] - q[times[0], 0]) / ((times[-1] - times[0]) * P.timestep)
    assert v == pytest.approx(P.belt_speed, rel=0.02)
    assert abs(float(fsim.wrap_pi(q[-1, 2]) - 0.05)) < 0.01       # nothing touched it: it kept its angle
    assert not failed.any()
