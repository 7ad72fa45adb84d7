"""The manipulation task as a Brax-conventional environment, driven by the supervisor's events.

``Env(comps, tables)``: ``reset(rng)`` and ``step(state, action)`` return ``brax.envs.base.State`` with the MJX
pipeline state in ``pipeline_state``, so Brax's wrappers (``EpisodeWrapper``, ``AutoResetWrapper``,
``VmapWrapper``, domain randomisation) and trainers apply unchanged. The action is one score per controllable
event with a physics command (:data:`jaxsim.manipulation.control.COMMANDS`) and one idle score
(:func:`jaxsim.shield.select_event`); :class:`jaxsim.shield.SupervisorWrapper` shields it with Ψ.

One env-step with event e (σ_e ∈ Σc or −1): the DES fires e, the physics runs e's controller one step, the
detected events (:data:`jaxsim.manipulation.detect.CHANNELS`, all in Σu) are applied in channel order, a detection
the plant forbids being a model mismatch counted once (as in :mod:`jaxsim.manipulation.rollout`).

- **Observation** (float32): object pose (x, y, θ − θ*) and velocity, finger positions and velocities (4 × 2
  each), contact normal and tangential forces f_n, f_t (4 each), one-hot q_c per DES component, then the
  n_c-entry mask of the allowed action events (plant-enabled; the wrapper writes plant ∧ Ψ).
- **Reward**: r = ``progress_scale`` · (|θ_t − θ*| − |θ_{t+1} − θ*|) + ``bonus`` · [reoriented detected],
  θ* the goal angle; the episode ends (``done`` = 1) when ``reoriented`` is detected.
- **Metrics** (this step): ``violations``, ``mismatches``, ``reoriented``, ``fired`` (events applied: the
  command and the accepted detections).

The controller, detection levels, pending refusals and DES state are kept in ``state.info``; they are
re-initialised at the start of every episode, recognised by the pipeline's clock being 0
(:func:`jaxsim.shield.is_fresh`: Brax's ``AutoResetWrapper`` restores only the pipeline state and observation).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import State

from jaxsim import des
from jaxsim.des import Components, DESTables
from jaxsim.manipulation import contacts, control, detect
from jaxsim.manipulation.detect import CHANNELS
from jaxsim.manipulation.env import ManipulationEnv, State as SimState
from jaxsim.manipulation.model import Params
from jaxsim.manipulation.rollout import _detect, _partners
from jaxsim.shield import EventEnv, is_fresh


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class EventMap:
    """DES event ↔ physics: ``command[e]`` (0: none), ``event[k]`` for channel k (−1: not a model event),
    ``partner[k]``: the channel that undoes channel k (−1: none)."""

    command: jax.Array
    event: jax.Array
    partner: jax.Array


def event_map(comps: Components) -> EventMap:
    """Match the model's events to the physics' commands and detection channels by name."""
    names = list(comps.events)
    command = np.array([control.CMD.get(n, 0) for n in names], np.int32)
    event = np.array([names.index(c) if c in names else -1 for c in CHANNELS], np.int32)
    return EventMap(command=jnp.asarray(command), event=jnp.asarray(event), partner=jnp.asarray(_partners()))


class Env(EventEnv):
    """Four fingers re-orienting a planar square under DES events (module docstring)."""

    def __init__(self, comps: Components, tables: DESTables, params: Params = Params(), n_frames: int = 1,
                 progress_scale: float = 10.0, bonus: float = 10.0):
        self.sim = ManipulationEnv(params, n_frames)
        self.params = params
        self.tables = tables
        self.events = event_map(comps)
        ctrl = np.asarray(comps.controllable) & (np.asarray(self.events.command) > 0)
        self.action_events = jnp.asarray(np.flatnonzero(ctrl), jnp.int32)
        self.idle = True
        self.event_names = tuple(comps.events)
        self.sizes = np.asarray(comps.sizes, np.int64)
        self._offsets = jnp.asarray(np.concatenate([[0], np.cumsum(self.sizes)[:-1]]), jnp.int32)
        self.progress_scale = float(progress_scale)
        self.bonus = float(bonus)
        self._reoriented = CHANNELS.index("reoriented")

    @property
    def sys(self):
        """The MJX ``System`` (settable: Brax's domain randomisation swaps it in and out)."""
        return self.sim.sys

    @sys.setter
    def sys(self, value) -> None:
        self.sim.sys = value

    @property
    def observation_size(self) -> int:
        return 3 + 3 + 8 + 8 + 4 + 4 + int(self.sizes.sum()) + self.num_action_events

    @property
    def backend(self) -> str:
        return self.sim.backend

    @property
    def dt(self):
        return self.sim.dt

    def observe(self, tables: DESTables, ps, con: contacts.Contacts, q: jax.Array) -> jax.Array:
        obj = ps.q[:3] - jnp.array([0.0, 0.0, self.params.goal_angle])
        hot = jnp.zeros(int(self.sizes.sum()), jnp.float32).at[self._offsets + q].set(1.0)
        return jnp.concatenate([obj, ps.qd[:3], ps.q[3:11], ps.qd[3:11], con.f_n, con.f_t, hot,
                                self.plant_mask(tables, q).astype(jnp.float32)]).astype(jnp.float32)

    def _episode_info(self, ps, tables: DESTables) -> dict:
        return {"ctrl": control.init(ps.q[2]), "levels": detect.init_levels(), "contact": contacts.decode(ps),
                "pending": jnp.zeros(len(CHANNELS), bool), "des": des.init(tables)}

    def reset(self, rng: jax.Array) -> State:
        s = self.sim.reset(rng)
        info = self._episode_info(s.pipeline_state, self.tables)
        z = jnp.zeros(())
        return State(pipeline_state=s.pipeline_state,
                     obs=self.observe(self.tables, s.pipeline_state, info["contact"], info["des"].q), reward=z,
                     done=z, metrics={"violations": z, "mismatches": z, "reoriented": z, "fired": z}, info=info)

    def begin(self, state: State, tables: DESTables) -> State:
        fresh = is_fresh(state.pipeline_state.time)
        new = self._episode_info(state.pipeline_state, tables)
        old = {k: state.info[k] for k in new}
        info = jax.tree_util.tree_map(lambda a, b: jnp.where(fresh, a, b), new, old)
        return state.replace(info=dict(state.info, **info))

    def step_event(self, state: State, event: jax.Array, tables: DESTables | None = None) -> State:
        t = self.tables if tables is None else tables
        state = self.begin(state, t)
        info = state.info
        d0 = info["des"]
        d1 = des.apply(t, d0, event)
        accepted = (event >= 0) & (d1.mismatches == d0.mismatches)
        cmd = self.events.command[jnp.maximum(event, 0)] * accepted
        sim = SimState(pipeline_state=state.pipeline_state, ctrl=info["ctrl"], levels=info["levels"],
                       detected=jnp.zeros(len(CHANNELS), bool), contact=info["contact"])
        s = self.sim.step(sim, cmd)
        det = s.detected & (self.events.event >= 0)
        d, pending, resynced = _detect(t, self.events, d1, det, info["pending"])
        goal = self.params.goal_angle
        before, after = state.pipeline_state.q[2], s.pipeline_state.q[2]
        reoriented = s.detected[self._reoriented].astype(jnp.float32)
        reward = self.progress_scale * (jnp.abs(before - goal) - jnp.abs(after - goal)) + self.bonus * reoriented
        fired = accepted.astype(jnp.int32) + jnp.sum(det) - (d.mismatches - d1.mismatches) - resynced
        metrics = {"violations": (d.violations - d0.violations).astype(jnp.float32),
                   "mismatches": (d.mismatches - d0.mismatches).astype(jnp.float32), "reoriented": reoriented,
                   "fired": fired.astype(jnp.float32)}
        info = dict(info, ctrl=s.ctrl, levels=s.levels, contact=s.contact, pending=pending, des=d)
        return state.replace(pipeline_state=s.pipeline_state, obs=self.observe(t, s.pipeline_state, s.contact, d.q),
                             reward=reward.astype(jnp.float32), done=reoriented, metrics=dict(state.metrics, **metrics), info=info)


def make_env(**kwargs) -> tuple[Env, DESTables]:
    """The environment of the bundled four-agent problem under its symbolic supervisor (and the tables)."""
    from symsup import synthesize
    from symsup.examples.manipulation import manipulation_problem

    sup = synthesize(manipulation_problem(4))
    comps = des.des_components(sup.model, sup)
    tables = des.compile_supervisor(sup, components=comps)
    return Env(comps, tables, **kwargs), tables
