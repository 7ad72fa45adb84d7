"""The manipulation task as a Brax-conventional environment, driven by the supervisor's events.

``Env(comps, tables)``: ``reset(rng)`` and ``step(state, action)`` return ``brax.envs.base.State`` with the MJX
pipeline state in ``pipeline_state``, so Brax's wrappers (``EpisodeWrapper``, ``AutoResetWrapper``,
``VmapWrapper``, domain randomisation) and trainers apply unchanged. The action is one score per controllable
event with a physics command (:func:`jaxsim.manipulation.control.commands`) and one idle score
(:func:`jaxsim.scenarios.base.select_event`); :class:`jaxsim.shield.SupervisorWrapper` shields it with Ψ.

One env-step with event e (σ_e ∈ Σc or −1): the DES fires e, the physics runs e's controller one step, the
detected events (:func:`jaxsim.manipulation.detect.channels`, all in Σu) are applied in channel order, a detection
the plant forbids being a model mismatch counted once (:func:`jaxsim.scenarios.base.apply_detections`).

- **Observation** (float32): object pose (x, y, θ − θ*) and velocity, finger positions and velocities (N × 2
  each), contact normal and tangential forces f_n, f_t (N each), one-hot q_c per DES component, then the
  n_c-entry mask of the allowed action events (plant-enabled; the wrapper writes plant ∧ Ψ).
- **Reward**: r = ``progress_scale`` · (|θ_t − θ*| − |θ_{t+1} − θ*|) + ``bonus`` · [reoriented detected],
  θ* the goal angle; the episode ends (``done`` = 1) when ``reoriented`` is detected.
- **Metrics** (this step): ``violations``, ``mismatches``, ``reoriented``, ``fired`` (events applied: the
  command and the accepted detections), ``commanded`` (a controllable event was fired), ``detections`` (of model
  events), ``resynchronised`` (echoes of refused detections dropped), ``reached`` (the orientation goal level),
  ``completed`` (reached and the DES marked), ``penetration`` (the deepest finger-object penetration, m),
  ``violations:NAME`` for each specification component NAME (its violations this step); the physical failures
  (:mod:`jaxsim.manipulation.failures`) ``dropped``, ``force_over_limit``, ``collision`` (each 1 when one began
  this step, before the episode's end: once reoriented is detected the episode is done, and the rollout's later
  steps — the fingers releasing the object in the air — count no failure) and ``failed`` (their sum);
  ``failed_after:NAME``: the failures of this step that follow a violation of NAME within ``failure_window``
  steps (this one included).

The controller, detection levels, pending refusals and DES state are kept in ``state.info``; they are
re-initialised at the start of every episode, recognised by the pipeline's clock being 0
(:func:`jaxsim.scenarios.base.is_fresh`: Brax's ``AutoResetWrapper`` restores only the pipeline state and observation).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import jaxsim._quiet  # noqa: F401  (mujoco.mjx's warp notice kept off stdout)
from brax.envs.base import State

from jaxsim import des
from jaxsim.des import Components, DESTables
from jaxsim.manipulation import contacts, control, detect, failures
from jaxsim.manipulation.env import ManipulationEnv, State as SimState
from jaxsim.manipulation.model import Params
from jaxsim.scenarios import base
from jaxsim.scenarios.base import EventMap, PhysicsEventEnv, apply_detections, is_fresh


def channel_partners(n: int) -> np.ndarray:
    """partner[k]: the detection channel that undoes channel k (contact made ↔ broken, closure ↔ its loss), −1
    for none; ``n`` agents."""
    channels = detect.channels(n)
    pairs = [(f"contact_made_{i}", f"contact_break_{i}") for i in range(1, n + 1)]
    pairs.append(("force_closure", "no_force_closure"))
    out = np.full(len(channels), -1, np.int32)
    for a, b in pairs:
        out[channels.index(a)], out[channels.index(b)] = channels.index(b), channels.index(a)
    return out


def event_map(comps: Components, n: int) -> EventMap:
    """Match the model's events to the ``n``-agent physics' commands and detection channels by name."""
    names = list(comps.events)
    command = np.array([control.command_id(n, e) for e in names], np.int32)
    event = np.array([names.index(c) if c in names else -1 for c in detect.channels(n)], np.int32)
    return EventMap(command=jnp.asarray(command), event=jnp.asarray(event),
                    partner=jnp.asarray(channel_partners(n)))


METRICS = ("violations", "mismatches", "reoriented", "fired", "commanded", "detections", "resynchronised",
           "reached", "completed", "penetration") + failures.KINDS + ("failed",)
"""Per-step metrics (module docstring)."""


class Env(PhysicsEventEnv):
    """N fingers lifting and turning a square under DES events (module docstring)."""

    def __init__(self, comps: Components, tables: DESTables, params: Params = Params(), n_frames: int = 1,
                 progress_scale: float = 10.0, bonus: float = 10.0, failure_window: int = 200):
        self.sim = ManipulationEnv(params, n_frames)
        self.params = params
        self.channels = self.sim.channels
        self.tables = tables
        self.events = event_map(comps, params.agents)
        self.failure_window = int(failure_window)
        self.index_model(comps)
        self.progress_scale = float(progress_scale)
        self.bonus = float(bonus)
        self._reoriented = self.channels.index("reoriented")

    @property
    def observation_size(self) -> int:
        return 3 + 3 + 6 * self.params.agents + int(self.sizes.sum()) + self.num_action_events

    def observe(self, tables: DESTables, ps, con: contacts.Contacts, q: jax.Array) -> jax.Array:
        obj = ps.q[:3] - jnp.array([0.0, 0.0, self.params.goal_angle])
        hot = self.one_hot(q)
        end = 3 + 2 * self.params.agents
        return jnp.concatenate([obj, ps.qd[:3], ps.q[3:end], ps.qd[3:end], con.f_n, con.f_t, hot,
                                self.plant_mask(tables, q).astype(jnp.float32)]).astype(jnp.float32)

    def _episode_info(self, ps, tables: DESTables) -> dict:
        s = self.sim.initial(ps)
        return {"ctrl": s.ctrl, "levels": s.levels, "contact": s.contact, "failing": s.failing, "aloft": s.aloft,
                "pending": jnp.zeros(len(self.channels), bool), "des": des.init(tables), "detected": s.detected,
                "since": self.never_since()}

    def reset(self, rng: jax.Array) -> State:
        s = self.sim.reset(rng)
        info = self._episode_info(s.pipeline_state, self.tables)
        z = jnp.zeros(())
        return State(pipeline_state=s.pipeline_state,
                     obs=self.observe(self.tables, s.pipeline_state, info["contact"], info["des"].q), reward=z,
                     done=z, metrics={**{k: z for k in METRICS}, **self.spec_metric_zeros()}, info=info)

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
        d1, accepted, cmd = self.fire(t, d0, event)
        sim = SimState(pipeline_state=state.pipeline_state, ctrl=info["ctrl"], levels=info["levels"],
                       failing=info["failing"], aloft=info["aloft"], detected=info["detected"],
                       failed=jnp.zeros(len(failures.KINDS), bool), contact=info["contact"])
        s = self.sim.step(sim, cmd)
        det = s.detected & (self.events.event >= 0)
        d, pending, resynced, detected_hits = apply_detections(t, self.events, d1, det, info["pending"])
        goal = self.params.goal_angle
        before, after = state.pipeline_state.q[2], s.pipeline_state.q[2]
        reoriented = s.detected[self._reoriented].astype(jnp.float32)
        reward = self.progress_scale * (jnp.abs(before - goal) - jnp.abs(after - goal)) + self.bonus * reoriented
        fired = accepted.astype(jnp.int32) + jnp.sum(det) - (d.mismatches - d1.mismatches) - resynced
        metrics = {"violations": d.violations - d0.violations, "mismatches": d.mismatches - d0.mismatches,
                   "reoriented": reoriented, "fired": fired, "commanded": event >= 0, "detections": jnp.sum(det),
                   "resynchronised": resynced, "reached": s.levels.goal,
                   "completed": s.levels.goal & des.is_marked(t, d),
                   "penetration": jnp.maximum(-jnp.min(s.contact.dist), 0.0)}
        live = ~info["levels"].goal      # the episode ends at reoriented (done): later steps count no failure
        failed_now = s.failed & live
        metrics.update({k: failed_now[j] for j, k in enumerate(failures.KINDS)})
        failed = jnp.sum(failed_now)
        metrics["failed"] = failed
        spec_metrics, since = self.spec_metrics(des.violated(t, d0, event) + detected_hits, info["since"], failed)
        metrics.update(spec_metrics)
        metrics = {k: jnp.asarray(v, jnp.float32) for k, v in metrics.items()}
        info = dict(info, ctrl=s.ctrl, levels=s.levels, contact=s.contact, failing=s.failing, aloft=s.aloft,
                    pending=pending, des=d, detected=s.detected, since=since)
        return state.replace(pipeline_state=s.pipeline_state, obs=self.observe(t, s.pipeline_state, s.contact, d.q),
                             reward=reward.astype(jnp.float32), done=reoriented,
                             metrics=dict(state.metrics, **metrics), info=info)


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Trace:
    """One step of a rollout: orientation θ, the DES event fired (−1: none), the detected channels (packed bits),
    the joint positions (object x, y, θ, then the fingers' x, y) and the fingers' normal contact forces."""

    theta: jax.Array
    event: jax.Array
    detected: jax.Array
    q: jax.Array
    f_n: jax.Array


def trace(state: State) -> Trace:
    """The :class:`Trace` of a wrapped state (``info["event"]`` is the shield's)."""
    ps = state.pipeline_state
    return Trace(theta=ps.q[2], event=state.info["event"], detected=jnp.packbits(state.info["detected"],
                                                                                 bitorder="little"),
                 q=ps.q, f_n=state.info["contact"].f_n)


@dataclasses.dataclass(frozen=True)
class Outcome(base.Outcome):
    """:class:`jaxsim.scenarios.base.Outcome` of the fingers (orientation reached; failures
    :data:`jaxsim.manipulation.failures.KINDS`) with the deepest finger-object penetration (m)."""

    penetration: np.ndarray
    KINDS = failures.KINDS

    @classmethod
    def of(cls, totals, n: int | None = None) -> Outcome:
        """The outcome of the first ``n`` environments (all: None) of a rollout's totals."""
        fields, t = cls.common(totals, n)
        return cls(**fields, penetration=t.maxes["penetration"])
