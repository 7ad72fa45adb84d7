"""The manipulation environment: Brax ``PipelineEnv`` (MJX backend) with command-driven controllers.

``reset(rng)`` puts the object at rest on its pegs (a small random offset along x) and the fingers at home;
``step(state, cmd)`` starts the controller of physics command ``cmd`` (:func:`jaxsim.manipulation.control.commands`,
0: none), steps the physics ``n_frames`` times toward the set-points and returns the detected events of the step
(``state.detected``, bool over :func:`jaxsim.manipulation.detect.channels`) and its physical failures
(``state.failed``, bool over :data:`jaxsim.manipulation.failures.KINDS`). ``adjust_grasp`` re-arms the
unstable-contact detector, so a slip that persists after an adjustment is detected again.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import PipelineEnv

from jaxsim.manipulation import contacts, control, detect, failures, model
from jaxsim.manipulation.model import Params


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class State:
    """Physics state, controllers, detection and failure levels, and this step's detected events and failures."""

    pipeline_state: object
    ctrl: control.Controller
    levels: detect.Levels
    failing: jax.Array      # bool[len(KINDS)]: the failure levels
    aloft: jax.Array        # bool: the object has been lifted off its pegs (failures.aloft)
    detected: jax.Array     # bool[len(channels(N))]
    failed: jax.Array       # bool[len(KINDS)]: rising edges of the failure levels
    contact: contacts.Contacts


class ManipulationEnv(PipelineEnv):
    """N point fingers lifting and turning a square object in a vertical plane (:mod:`jaxsim.manipulation.model`)."""

    def __init__(self, params: Params = Params(), n_frames: int = 1):
        super().__init__(model.load_system(params), backend="mjx", n_frames=n_frames)
        self.params = params
        self.channels = detect.channels(params.agents)
        self.finger_geoms = contacts.finger_geoms(self.sys.mj_model, params)

    def initial(self, ps) -> State:
        """The episode's first state at pipeline state ``ps`` (the object at rest, the fingers at home)."""
        p, obj = self.params, ps.q[:3]
        none = jnp.zeros(len(failures.KINDS), bool)
        return State(pipeline_state=ps, ctrl=control.init(obj, p.agents), levels=detect.init_levels(p.agents, obj[2]),
                     failing=none, aloft=jnp.array(False), detected=jnp.zeros(len(self.channels), bool), failed=none,
                     contact=contacts.decode(ps, p, self.finger_geoms))

    def reset(self, rng: jax.Array) -> State:
        x = jax.random.uniform(rng, (), minval=-0.005, maxval=0.005)
        q = jnp.concatenate([jnp.stack([x, 0.0, 0.0]), jnp.asarray(model.homes(self.params)).reshape(-1)])
        return self.initial(self.pipeline_init(q, jnp.zeros_like(q), ctrl=q[3:]))

    def step(self, state: State, cmd: jax.Array) -> State:
        p = self.params
        q = state.pipeline_state.q
        ctrl = control.command(state.ctrl, cmd, q[:3], p)
        keep = cmd != control.command_id(p.agents, "adjust_grasp")
        prev = dataclasses.replace(state.levels, unstable=state.levels.unstable & keep,
                                   slip_steps=state.levels.slip_steps * keep)
        target, clipped = control.setpoints(ctrl, q[:3], p)
        ps = self.pipeline_step(state.pipeline_state, target.reshape(-1))
        con = contacts.decode(ps, p, self.finger_geoms)
        obj, fingers = ps.q[:3], ps.q[3:].reshape(-1, 2)
        lv = detect.levels(prev, con, obj, ctrl, clipped, p, velocity=ps.qd[:2])
        relocating = (ctrl.mode == control.LEAVE) | (ctrl.mode == control.MOVE) | (ctrl.mode == control.RETURN)
        new_ctrl, relocated = control.advance(ctrl, lv.touching, lv.misaligned, fingers, target)
        aloft = failures.aloft(state.aloft, ps.q, new_ctrl.rest[1], p)
        failing = failures.levels(ps.q, ps.qd, con, control.reference(new_ctrl)[1], aloft, p)
        return State(pipeline_state=ps, ctrl=new_ctrl, levels=lv, failing=failing, aloft=aloft, contact=con,
                     detected=detect.edges(prev, lv, relocating, relocated), failed=failing & ~state.failing)
