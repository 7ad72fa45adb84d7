"""The goal-directed policy and the runtime's handling of refused detections, on DES states alone (no physics):
where Ψ holds back the wanted event it follows the supervisor's shortest path; unsupervised it takes the event;
an echo of a refused detection is dropped as a resynchronisation, so each disagreement counts once."""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import des
from jaxsim.manipulation.detect import channels
from jaxsim.scenarios.base import apply_detections

CHANNELS = channels(4)


def _state(tables, names, events):
    d = des.init(tables)
    for n in events:
        d = des.apply(tables, d, jnp.int32(names.index(n)))
    assert int(d.mismatches) == 0 and int(d.violations) == 0
    return d


GRASPED = [f"approach_{i}" for i in range(1, 5)] + [f"contact_made_{i}" for i in range(1, 5)] + ["force_closure"]


def _choose(tables, policy, q, supervised: bool):
    plant = des.plant_enabled(tables, q)
    allowed = plant & (des.psi(tables, q) | (not supervised))
    ctrl = policy.commandable
    return jax.jit(type(policy).choose)(policy, jax.random.PRNGKey(0), allowed & ctrl, plant & ctrl, tables, q)


@pytest.mark.timeout(240)
def test_policy_follows_the_supervisor_when_the_wanted_event_is_held_back(loop):
    problem, fingers, policy = loop
    tables = fingers.tables
    names = [e.name for e in problem.events]
    # agent 4 retracted: (i) now wants agents 1-3 to approach again before approach_4 is allowed
    d = _state(tables, names, GRASPED + ["retract_4", "contact_break_4", "no_force_closure"])
    a4 = names.index("approach_4")
    assert bool(des.plant_enabled(tables, d.q)[a4]) and not bool(des.psi(tables, d.q)[a4])
    e, guided = _choose(tables, policy, d.q, supervised=True)
    assert names[int(e)] == "retract_1" and bool(guided)      # first step of a shortest path, by priority
    e, guided = _choose(tables, policy, d.q, supervised=False)
    assert names[int(e)] == "approach_4" and not bool(guided)  # no Ψ: the wanted event itself
    # following the path: after retract_1 and its contact break, the scripted part re-approaches agent 1
    d = _state(tables, names, GRASPED + ["retract_4", "contact_break_4", "no_force_closure", "retract_1",
                                         "contact_break_1"])
    e, guided = _choose(tables, policy, d.q, supervised=True)
    assert names[int(e)] == "approach_1" and not bool(guided)


@pytest.mark.timeout(240)
def test_policy_waits_for_the_physics_when_no_command_shortens_the_path(loop):
    problem, fingers, policy = loop
    tables = fingers.tables
    names = [e.name for e in problem.events]
    d = _state(tables, names, [f"approach_{i}" for i in range(1, 5)])   # every finger on its way
    e, guided = _choose(tables, policy, d.q, supervised=True)
    assert int(e) == -1 and not bool(guided)
    # approach_4 held back and agents 1-3 leaving: the path goes on with their contact breaks (detections)
    d = _state(tables, names, GRASPED + ["retract_4", "contact_break_4", "no_force_closure"]
               + [f"retract_{i}" for i in range(1, 4)])
    a4 = names.index("approach_4")
    assert bool(des.plant_enabled(tables, d.q)[a4]) and not bool(des.psi(tables, d.q)[a4])
    e, guided = _choose(tables, policy, d.q, supervised=True)
    assert int(e) == -1 and not bool(guided)


@pytest.mark.timeout(240)
def test_echo_of_a_refused_detection_is_resynchronised_not_counted(loop):
    problem, fingers, policy = loop
    tables = fingers.tables
    names = [e.name for e in problem.events]
    d = _state(tables, names, ["approach_1", "contact_made_1"])           # one contact: closure is impossible
    det = lambda *chs: jnp.asarray([c in chs for c in CHANNELS])  # noqa: E731
    pending = jnp.zeros(len(CHANNELS), bool)
    run = jax.jit(apply_detections)
    events = fingers.events
    d1, pending, resynced, _ = run(tables, events, d, det("force_closure"), pending)
    assert int(d1.mismatches) == 1 and int(resynced) == 0 and bool(pending[CHANNELS.index("force_closure")])
    d2, pending, resynced, hits = run(tables, events, d1, det("no_force_closure"), pending)
    assert int(d2.mismatches) == 1 and int(resynced) == 1 and not bool(np.asarray(pending).any())
    assert np.array_equal(np.asarray(d2.q), np.asarray(d.q)) and not np.asarray(hits).any()
    d3, _, resynced, _ = run(tables, events, d2, det("no_force_closure"), pending)   # no refusal pending now
    assert int(d3.mismatches) == 2 and int(resynced) == 0


@pytest.mark.timeout(240)
def test_detections_report_the_specification_they_violate(loop):
    """A third failed relocation of agent 4 (misaligned_4 detected) violates RELOC_4 and nothing else."""
    from symsup.examples.catalogue import RETRY

    problem, fingers, _ = loop
    tables = fingers.tables
    names = [e.name for e in problem.events]
    d = _state(tables, names, RETRY[:-1])
    det = jnp.asarray([c == "misaligned_4" for c in CHANNELS])
    d1, _, _, hits = jax.jit(apply_detections)(tables, fingers.events, d, det, jnp.zeros(len(CHANNELS), bool))
    assert int(d1.violations) == 1 and int(d1.mismatches) == 0
    assert [fingers.components.names[c] for c in np.flatnonzero(np.asarray(hits))] == ["RELOC_4"]


@pytest.mark.timeout(240)
def test_lift_hold_keeps_every_finger_on_the_lifted_object(loop):
    """Once rotate has lifted the object (LIFT_HOLD Up), Ψ forbids every retract and relocate the plant enables,
    until reoriented. The bottom finger at its work-space limit mid-turn (workspace_3, as in the physics): the
    unsupervised policy relocates it (its priority is above rotate's), which drops the object; supervised, it
    keeps turning."""
    problem, fingers, policy = loop
    tables = fingers.tables
    names = [e.name for e in problem.events]
    assert "LIFT_HOLD" in fingers.components.names
    leave = [names.index(f"{k}_{i}") for i in range(1, 5) for k in ("retract", "relocate")]
    down = _state(tables, names, GRASPED)
    assert np.asarray(des.psi(tables, down.q))[leave].all()         # on its pegs: each may leave
    up = _state(tables, names, GRASPED + ["rotate"])
    plant, psi = np.asarray(des.plant_enabled(tables, up.q)), np.asarray(des.psi(tables, up.q))
    assert plant[leave].all() and not psi[leave].any()
    assert psi[names.index("rotate")]
    limit = _state(tables, names, GRASPED + ["rotate", "workspace_3"])
    e, _ = _choose(tables, policy, limit.q, supervised=True)
    assert names[int(e)] == "rotate"
    e, _ = _choose(tables, policy, limit.q, supervised=False)
    assert names[int(e)] == "relocate_3"
    done = _state(tables, names, GRASPED + ["rotate", "reoriented"])
    assert np.asarray(des.psi(tables, done.q))[[names.index(f"retract_{i}") for i in range(1, 5)]].all()
