"""Shared fixtures of the fingers tests. JAX compiles are the cost here (a one-environment 400-step scan of the
physics compiles in about 30 s on two cores), so the compiled functions and the scripted physics runs are
session fixtures, each compiled once."""
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim.manipulation import control
from jaxsim.manipulation.env import ManipulationEnv
from jaxsim.manipulation.model import Params


@pytest.fixture(scope="session")
def env():
    """The four-agent physics environment (agents 1-4 on the right, left, bottom and top faces)."""
    return ManipulationEnv(Params(agents=4))


@pytest.fixture(scope="session")
def init_state(env):
    """q (object x, y, θ, then the fingers' x, y), qd → the MJX pipeline state (collision and constraint forces
    computed, no step)."""
    return jax.jit(lambda q, qd: env.pipeline_init(q, qd, ctrl=q[3:]))


@pytest.fixture(scope="session")
def pipeline_step(env):
    """One physics step (pipeline state, finger set-points float[2N]) → pipeline state."""
    return jax.jit(env.pipeline_step)


@pytest.fixture(scope="session")
def loop():
    """The scenario's four-agent problem (the seed's and LIFT_HOLD), the fingers scenario under its supervisor
    (tables compiled afresh, not from the user cache) and the scripted policy (with the closed-loop guide)."""
    from jaxsim.manipulation.scenario import Fingers, compile_tables, fingers_problem
    from symsup import synthesize

    problem = fingers_problem(4)
    fingers = Fingers(problem, *compile_tables(synthesize(problem)))
    return problem, fingers, fingers.policy()


STEPS = 400
GRASP = {f"approach_{i}": i - 1 for i in range(1, 5)}
"""Approach 1-4 in the first four steps."""
SCHEDULES = {
    # name: (commands at steps, the steps rotate is issued)
    # approach all, then rotate every step from step 40: lift (80 steps), then turn to the goal
    "grasp": ({}, range(40, STEPS)),
    # ... rotate only for the lift, then retract the bottom finger (agent 3) in the air: the reason for LIFT_HOLD
    "drop": ({"retract_3": 130}, range(40, 126)),
    # ... the bottom finger retracting at step 200, in the turn, which goes on
    "drop_turning": ({"retract_3": 200}, range(40, STEPS)),
    # relocate the top finger (agent 4) before the lift, rotate only from step 120
    "relocate": ({"relocate_4": 30}, range(120, STEPS)),
    # rotate for 60 steps only (the lift stops three quarters up)
    "pause": ({}, range(40, 100)),
}


def schedule(name: str, n: int = 4) -> np.ndarray:
    """The physics command of every step of schedule ``name`` (:data:`SCHEDULES`)."""
    extra, rotate = SCHEDULES[name]
    cmds = np.zeros(STEPS, np.int32)
    for e, t in GRASP.items():
        cmds[t] = control.command_id(n, e)
    cmds[list(rotate)] = control.command_id(n, "rotate")
    for e, t in extra.items():
        cmds[t] = control.command_id(n, e)
    return cmds


@pytest.fixture(scope="session")
def scripted(env):
    """The physics under each schedule of :data:`SCHEDULES` from ``env.reset(PRNGKey(0))`` (one compiled scan,
    vmapped over the schedules): per schedule, per step (after it), numpy arrays ``detected`` bool[T, channels],
    ``failed`` and ``failing`` bool[T, KINDS], ``q`` (object x, y, θ) float[T, 3], ``lift``, ``theta_ref``
    float[T], ``mode`` int[T, N], ``f_n``, ``dist`` float[T, N], ``goal``, ``aloft`` bool[T]; and ``cmds``, the
    schedule's commands int[T]."""
    names = list(SCHEDULES)
    cmds = jnp.asarray(np.stack([schedule(k) for k in names]))

    def run(c):
        def body(s, cmd):
            s = env.step(s, cmd)
            return s, {"detected": s.detected, "failed": s.failed, "failing": s.failing,
                       "q": s.pipeline_state.q[:3], "lift": s.ctrl.lift, "theta_ref": s.ctrl.theta_ref,
                       "mode": s.ctrl.mode, "f_n": s.contact.f_n, "dist": s.contact.dist, "goal": s.levels.goal,
                       "aloft": s.aloft}
        return jax.lax.scan(body, env.reset(jax.random.PRNGKey(0)), c)[1]

    out = jax.tree_util.tree_map(np.asarray, jax.jit(jax.vmap(run))(cmds))
    return {k: {"cmds": np.asarray(cmds[j]), **{m: v[j] for m, v in out.items()}} for j, k in enumerate(names)}
