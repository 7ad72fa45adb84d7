"""The three-finger scene under a supervisor that sees only the sensors the selection keeps
(``benchmarks/sensors.py``): relocated_3, force_closure, no_force_closure, unstable_contact and reoriented. The
other fourteen detectors are hidden from the supervisor's state y (compiled by ``jaxsim.des.observed``) but not
from the plant and specification components, which count violations against the full specification."""
from __future__ import annotations

import jax
import numpy as np
import pytest

from jaxsim import des as D

AGENTS = 3
SENSORS = ("relocated_3", "force_closure", "no_force_closure", "unstable_contact", "reoriented")
"""The minimal sensor set found for three fingers (benchmarks/results/sensors.json)."""


@pytest.fixture(scope="module")
def chosen():
    from jaxsim.des.observed import naive_supervisor, observed_tables
    from jaxsim.manipulation.scenario import fingers_problem

    problem = fingers_problem(AGENTS)
    hidden = [e.name for e in problem.events if not e.controllable and e.name not in SENSORS]
    sup = naive_supervisor(problem, hidden)
    comps, tables = observed_tables(sup, "dense")
    return problem, hidden, sup, comps, tables


def test_hidden_detections_move_the_plant_not_the_supervisor(chosen):
    problem, hidden, sup, comps, tables = chosen
    assert len(hidden) == 14 and set(sup.unobservable_events) == set(hidden)
    s = D.init(tables)
    for name in ("approach_1", "contact_made_1"):       # approach is observed (controllable), contact is hidden
        before = np.asarray(s.q)
        s = D.apply(tables, s, np.int32(comps.events.index(name)))
        after = np.asarray(s.q)
        assert (after[:-1] != before[:-1]).any(), name                 # the plant moved
        assert (after[-1] != before[-1]) == (name not in hidden), name  # y only on what it observes
    assert int(s.violations) == 0 and int(s.mismatches) == 0


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_rollout_with_the_chosen_sensors_has_no_violation(chosen):
    """8 environments × 300 steps, exploration ε = 0.3: no violation, no physical failure, the observer never
    contradicted (LOST)."""
    from jaxsim import rollout
    from jaxsim.des.observed import LOST
    from jaxsim.manipulation.brax_env import Outcome
    from jaxsim.manipulation.model import Params
    from jaxsim.manipulation.scenario import Fingers
    from jaxsim.shield import SupervisorWrapper

    problem, hidden, sup, comps, tables = chosen
    env = Fingers(problem, comps, jax.tree_util.tree_map(np.asarray, tables), sup.summary(),
                  params=Params(agents=AGENTS))
    policy = env.policy(epsilon=0.3, guide_max_states=0)
    keys = jax.random.split(jax.random.PRNGKey(0), 8)
    carry, _ = rollout.run(SupervisorWrapper(env, env.tables), policy, keys, 300, chunk=8)
    m = Outcome.of(carry.totals)
    assert int(m.violations.sum()) == 0
    assert int(m.detections.sum()) > 0 and int(m.commands.min()) > 0
    assert not m.failed.any()
    y = np.asarray(carry.state.info["des"].q)[:, -1]
    assert (y != comps.locations[-1].index(LOST)).all()
