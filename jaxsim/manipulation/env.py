"""The manipulation environment: Brax ``PipelineEnv`` (MJX backend) with command-driven controllers.

``reset(rng)`` puts the object near the origin (small random pose) and the fingers at home; ``step(state, cmd)``
starts the controller of physics command ``cmd`` (:data:`jaxsim.manipulation.control.COMMANDS`, 0: none), steps
the physics ``n_frames`` times toward the set-points and returns the detected events of the step
(``state.detected``, bool over :data:`jaxsim.manipulation.detect.CHANNELS`). ``adjust_grasp`` re-arms the
unstable-contact detector, so a slip that persists after an adjustment is detected again.
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import PipelineEnv

from jaxsim.manipulation import contacts, control, detect, model
from jaxsim.manipulation.model import Params


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class State:
    """Physics state, controllers, detection levels and this step's detected events."""

    pipeline_state: object
    ctrl: control.Controller
    levels: detect.Levels
    detected: jax.Array     # bool[len(CHANNELS)]
    contact: contacts.Contacts


class ManipulationEnv(PipelineEnv):
    """Four point fingers re-orienting a planar square object."""

    def __init__(self, params: Params = Params(), n_frames: int = 1):
        super().__init__(model.load_system(params), backend="mjx", n_frames=n_frames)
        self.params = params

    def reset(self, rng: jax.Array) -> State:
        noise = jax.random.uniform(rng, (3,), minval=-1.0, maxval=1.0) * jnp.array([0.005, 0.005, 0.05])
        q = jnp.concatenate([noise, jnp.asarray(model.homes(self.params)).reshape(-1)])
        ps = self.pipeline_init(q, jnp.zeros_like(q), ctrl=q[3:])
        lv = detect.init_levels(noise[2])
        return State(pipeline_state=ps, ctrl=control.init(noise[2]), levels=lv,
                     detected=jnp.zeros(len(detect.CHANNELS), bool), contact=contacts.decode(ps, self.params))

    def step(self, state: State, cmd: jax.Array) -> State:
        p = self.params
        q = state.pipeline_state.q
        ctrl = control.command(state.ctrl, cmd, q[:3], p)
        keep = cmd != control.CMD["adjust_grasp"]
        prev = dataclasses.replace(state.levels, unstable=state.levels.unstable & keep,
                                   slip_steps=state.levels.slip_steps * keep)
        target, clipped = control.setpoints(ctrl, q[:3], p)
        ps = self.pipeline_step(state.pipeline_state, target.reshape(-1))
        con = contacts.decode(ps, p)
        obj, fingers = ps.q[:3], ps.q[3:].reshape(-1, 2)
        lv = detect.levels(prev, con, obj, ctrl, clipped, p)
        relocating = (ctrl.mode == control.LEAVE) | (ctrl.mode == control.MOVE) | (ctrl.mode == control.RETURN)
        new_ctrl, relocated = control.advance(ctrl, lv.touching, lv.misaligned, lv.closure, fingers, target, clipped,
                                              obj[2], p)
        return State(pipeline_state=ps, ctrl=new_ctrl, levels=lv, contact=con,
                     detected=detect.edges(prev, lv, relocating, relocated))
