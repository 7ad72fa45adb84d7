"""The transport task as a Brax environment driven by its supervisor's events (as the fixture's ``Env``).

One env-step with event e (σ_e ∈ Σc or −1): the DES fires e; if it accepts e, the physics runs e's controller
(:mod:`jaxsim.transport.sim`) for one step; the detected events (all in Σu) are applied in channel order, a
detection the plant forbids being a model mismatch counted once (:func:`jaxsim.scenarios.base.apply_detections`).

- **Observation** (float32): the object's pose error from the goal and its velocity, the robots' centres and
  velocities, the smallest gap between two robots, one-hot q_c per DES component, then the n_c-entry mask of
  the allowed action events (plant-enabled; the shield writes plant ∧ Ψ).
- **Reward**: ``bonus`` when the object first reaches its goal with no physical failure, −``bonus`` per physical
  failure; ``done`` once the task is complete (the goal reached and the DES marked: every robot back and idle).
- **Metrics** (this step): ``violations``, ``mismatches``, ``fired``, ``commanded``, ``detections``,
  ``resynchronised``, ``reached`` (the object at its goal, no physical failure so far), ``completed`` (reached
  and the DES marked), ``turn`` (rad: the object's heading error |θ|), ``violations:NAME`` per specification,
  the failures :data:`jaxsim.transport.sim.KINDS` (1 when one began this step) and ``failed`` (their sum),
  ``failed_after:NAME`` (failures within ``failure_window`` steps of a violation of NAME).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import State

from jaxsim import des
from jaxsim.des import Components, DESTables
from jaxsim.scenarios import base
from jaxsim.scenarios.base import PhysicsEventEnv, apply_detections, is_fresh
from jaxsim.transport import sim as tsim
from jaxsim.transport.model import Params

METRICS = ("violations", "mismatches", "fired", "commanded", "detections", "resynchronised", "reached",
           "completed", "turn") + tsim.KINDS + ("failed",)


class Env(PhysicsEventEnv):
    """N robots docking on a box and pushing it to a goal, under DES events (module docstring)."""

    def __init__(self, comps: Components, tables: DESTables, params: Params = Params(), n_frames: int = 1,
                 bonus: float = 10.0, failure_window: int = 50):
        self.bind(tsim.TransportSim(params, n_frames), params, comps, tables, failure_window,
                  lambda name: tsim.command_id(params, name), tsim.partners(params))
        self.bonus = float(bonus)

    @property
    def observation_size(self) -> int:
        return 6 + 4 * self.params.robots + 1 + int(self.sizes.sum()) + self.num_action_events

    def observe(self, tables: DESTables, s: tsim.State, q: jax.Array) -> jax.Array:
        ps = s.pipeline_state
        error = ps.q[:3] - jnp.array([self.params.goal_distance, 0.0, 0.0])
        return jnp.concatenate([error, ps.qd[:3], ps.q[3:], ps.qd[3:], s.gap[None], self.one_hot(q),
                                self.plant_mask(tables, q).astype(jnp.float32)]).astype(jnp.float32)

    def _episode_info(self, s: tsim.State, tables: DESTables) -> dict:
        return {"sim": dataclasses.replace(s, pipeline_state=None),       # the pipeline state is the env's
                "pending": jnp.zeros(len(self.channels), bool), "des": des.init(tables),
                "held": jnp.array(True), "arrived": jnp.array(False),
                "since": self.never_since()}

    def reset(self, rng: jax.Array) -> State:
        s = self.sim.reset(rng)
        info = self._episode_info(s, self.tables)
        z = jnp.zeros(())
        return State(pipeline_state=s.pipeline_state, obs=self.observe(self.tables, s, info["des"].q), reward=z,
                     done=z, metrics={**{k: z for k in METRICS}, **self.spec_metric_zeros()}, info=info)

    def begin(self, state: State, tables: DESTables) -> State:
        fresh = is_fresh(state.pipeline_state.time)
        keys = ("sim", "pending", "des", "held", "arrived", "since")
        old = {k: state.info[k] for k in keys}
        new = self._episode_info(self.sim.initial(state.pipeline_state, old["sim"].depot, old["sim"].centre), tables)
        info = jax.tree_util.tree_map(lambda a, b: jnp.where(fresh, a, b), new, old)
        return state.replace(info=dict(state.info, **info))

    def step_event(self, state: State, event: jax.Array, tables: DESTables | None = None) -> State:
        t = self.tables if tables is None else tables
        state = self.begin(state, t)
        info = state.info
        d0 = info["des"]
        d1, accepted, cmd = self.fire(t, d0, event)
        s = self.sim.step(dataclasses.replace(info["sim"], pipeline_state=state.pipeline_state), cmd)
        det = s.detected & (self.events.event >= 0)
        d, pending, resynced, detected_hits = apply_detections(t, self.events, d1, det, info["pending"])
        failed = jnp.sum(s.failed)
        held = info["held"] & ~jnp.any(s.failing)
        reached = held & s.at_goal
        first = reached & ~info["arrived"]
        completed = reached & des.is_marked(t, d)
        fired = accepted.astype(jnp.int32) + jnp.sum(det) - (d.mismatches - d1.mismatches) - resynced
        metrics = {"violations": d.violations - d0.violations, "mismatches": d.mismatches - d0.mismatches,
                   "fired": fired, "commanded": event >= 0, "detections": jnp.sum(det),
                   "resynchronised": resynced, "reached": reached, "completed": completed,
                   "turn": jnp.abs(s.pipeline_state.q[2]), "failed": failed}
        metrics.update({k: s.failed[j] for j, k in enumerate(tsim.KINDS)})
        spec_metrics, since = self.spec_metrics(des.violated(t, d0, event) + detected_hits, info["since"], failed)
        metrics.update(spec_metrics)
        metrics = {k: jnp.asarray(v, jnp.float32) for k, v in metrics.items()}
        reward = self.bonus * (first.astype(jnp.float32) - failed)
        info = dict(info, sim=dataclasses.replace(s, pipeline_state=None), pending=pending, des=d, held=held,
                    arrived=info["arrived"] | reached, since=since)
        return state.replace(pipeline_state=s.pipeline_state, obs=self.observe(t, s, d.q),
                             reward=reward.astype(jnp.float32), done=completed.astype(jnp.float32),
                             metrics=dict(state.metrics, **metrics), info=info)


@dataclasses.dataclass(frozen=True)
class Outcome(base.Outcome):
    """:class:`jaxsim.scenarios.base.Outcome` of the transport (reached: the object at its goal with no failure
    before; failures :data:`jaxsim.transport.sim.KINDS`) with the object's largest heading error (rad)."""

    turn: np.ndarray
    KINDS = tsim.KINDS

    @classmethod
    def of(cls, totals, n: int | None = None) -> Outcome:
        """The outcome of the first ``n`` environments (all: None) of a rollout's totals."""
        fields, t = cls.common(totals, n)
        return cls(**fields, turn=t.maxes["turn"])


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Frame:
    """What a drawing of a rollout needs per step: the joint positions (object x, y, θ, then the robots' x, y),
    the robots' modes, the event fired (−1: none), the detected channels (packed bits) and the failures that
    began."""

    q: jax.Array
    mode: jax.Array
    event: jax.Array
    detected: jax.Array
    failed: jax.Array


def frame(state: State) -> Frame:
    """The :class:`Frame` of a wrapped transport state (the rollout's ``trace_fn``)."""
    s = state.info["sim"]
    return Frame(q=state.pipeline_state.q, mode=s.mode.astype(jnp.int8), event=state.info["event"],
                 detected=jnp.packbits(s.detected, bitorder="little"),
                 failed=jnp.stack([state.metrics[k] > 0 for k in tsim.KINDS]))
