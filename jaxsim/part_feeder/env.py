"""The part-feeder task as a Brax environment driven by its supervisor's events (as the fixture's ``Env``).

One env-step with event e (σ_e ∈ Σc or −1): the DES fires e; if it accepts e, the physics runs e's controller
(:mod:`jaxsim.part_feeder.sim`) for one step; the detected events (all in Σu) are applied in channel order, a
detection the plant forbids being a model mismatch counted once (:func:`jaxsim.scenarios.base.apply_detections`).

- **Observation** (float32): the part's position (x, y), its orientation as (cos 2θ, sin 2θ) (θ mod π), its
  velocity (v_x, v_y, ω), the fences' angles, rates and part–paddle gaps, one-hot q_c per DES component, then the
  n_c-entry mask of the allowed action events (plant-enabled; the shield writes plant ∧ Ψ).
- **Reward**: ``bonus`` when the part leaves (passed_N) in the target orientation, −``bonus`` per physical
  failure; ``done`` when it leaves.
- **Metrics** (this step): ``violations``, ``mismatches``, ``fired``, ``commanded``, ``detections``,
  ``resynchronised``, ``left`` (the part has passed the last fence), ``reached`` (it left within ``exit_tol`` of
  the target orientation, with no physical failure before), ``completed`` (reached and the DES marked: every
  fence retracted and free), ``exit_error`` (rad: |θ mod π| as it left, 0 on other steps), ``violations:NAME``
  per specification, the failures :data:`jaxsim.part_feeder.sim.KINDS` (1 when one began this step) and
  ``failed`` (their sum), ``failed_after:NAME`` (failures within ``failure_window`` steps of a violation of
  NAME).
"""
from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import State

from jaxsim import des
from jaxsim.des import Components, DESTables
from jaxsim.part_feeder import sim as fsim
from jaxsim.part_feeder.model import Params
from jaxsim.scenarios import base
from jaxsim.scenarios.base import PhysicsEventEnv, apply_detections, is_fresh

METRICS = ("violations", "mismatches", "fired", "commanded", "detections", "resynchronised", "left", "reached",
           "completed", "exit_error") + fsim.KINDS + ("failed",)
EPISODE = ("sim", "pending", "des", "intact", "left", "since")
"""The episode-local entries of ``state.info``."""


class Env(PhysicsEventEnv):
    """A belt carrying a part past N fences under DES events (module docstring)."""

    def __init__(self, comps: Components, tables: DESTables, params: Params = Params(), n_frames: int = 1,
                 bonus: float = 10.0, failure_window: int = 50):
        self.bind(fsim.FeederSim(params, n_frames), params, comps, tables, failure_window,
                  lambda name: fsim.command_id(params, name), fsim.partners(params))
        self.bonus = float(bonus)
        self._exit = self.channels.index(f"passed_{params.fences}")

    @property
    def observation_size(self) -> int:
        return 7 + 3 * self.params.fences + int(self.sizes.sum()) + self.num_action_events

    def observe(self, tables: DESTables, s: fsim.State, q: jax.Array) -> jax.Array:
        ps = s.pipeline_state
        th = ps.q[2]
        return jnp.concatenate([ps.q[:2], jnp.stack([jnp.cos(2 * th), jnp.sin(2 * th)]), ps.qd[:3], ps.q[3:],
                                ps.qd[3:], s.gap, self.one_hot(q),
                                self.plant_mask(tables, q).astype(jnp.float32)]).astype(jnp.float32)

    def _episode_info(self, s: fsim.State, tables: DESTables) -> dict:
        return {"sim": dataclasses.replace(s, pipeline_state=None),       # the pipeline state is the env's
                "pending": jnp.zeros(len(self.channels), bool), "des": des.init(tables),
                "intact": jnp.array(True), "left": jnp.array(False),
                "since": self.never_since()}

    def reset(self, rng: jax.Array) -> State:
        s = self.sim.reset(rng)
        info = self._episode_info(s, self.tables)
        z = jnp.zeros(())
        return State(pipeline_state=s.pipeline_state, obs=self.observe(self.tables, s, info["des"].q), reward=z,
                     done=z, metrics={**{k: z for k in METRICS}, **self.spec_metric_zeros()}, info=info)

    def begin(self, state: State, tables: DESTables) -> State:
        fresh = is_fresh(state.pipeline_state.time)
        old = {k: state.info[k] for k in EPISODE}
        new = self._episode_info(self.sim.initial(state.pipeline_state), tables)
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
        failed_now = s.failed
        failed = jnp.sum(failed_now)
        intact = info["intact"] & ~jnp.any(failed_now)
        exiting = s.detected[self._exit]
        error = jnp.abs(fsim.wrap_pi(s.pipeline_state.q[2]))
        good = exiting & intact & (error < self.params.exit_tol)
        left = info["left"] | good
        reached = left & intact
        fired = accepted.astype(jnp.int32) + jnp.sum(det) - (d.mismatches - d1.mismatches) - resynced
        metrics = {"violations": d.violations - d0.violations, "mismatches": d.mismatches - d0.mismatches,
                   "fired": fired, "commanded": event >= 0, "detections": jnp.sum(det),
                   "resynchronised": resynced, "left": s.passed[-1], "reached": reached,
                   "completed": reached & des.is_marked(t, d), "exit_error": jnp.where(exiting, error, 0.0),
                   "failed": failed}
        metrics.update({k: failed_now[j] for j, k in enumerate(fsim.KINDS)})
        spec_metrics, since = self.spec_metrics(des.violated(t, d0, event) + detected_hits, info["since"], failed)
        metrics.update(spec_metrics)
        metrics = {k: jnp.asarray(v, jnp.float32) for k, v in metrics.items()}
        reward = self.bonus * (good.astype(jnp.float32) - failed)
        info = dict(info, sim=dataclasses.replace(s, pipeline_state=None), pending=pending, des=d, intact=intact,
                    left=left, since=since)
        return state.replace(pipeline_state=s.pipeline_state, obs=self.observe(t, s, d.q),
                             reward=reward.astype(jnp.float32), done=exiting.astype(jnp.float32),
                             metrics=dict(state.metrics, **metrics), info=info)


@dataclasses.dataclass(frozen=True)
class Outcome(base.Outcome):
    """:class:`jaxsim.scenarios.base.Outcome` of the part feeder (reached: the part left in the target orientation
    with no failure; failures :data:`jaxsim.part_feeder.sim.KINDS`) with whether it left at all and its
    orientation error as it left (rad)."""

    left: np.ndarray
    exit_error: np.ndarray
    KINDS = fsim.KINDS

    @classmethod
    def of(cls, totals, n: int | None = None) -> Outcome:
        """The outcome of the first ``n`` environments (all: None) of a rollout's totals."""
        fields, t = cls.common(totals, n)
        return cls(**fields, left=t.maxes["left"] > 0, exit_error=t.maxes["exit_error"])


@jax.tree_util.register_dataclass
@dataclasses.dataclass(frozen=True)
class Frame:
    """What a drawing of a rollout needs per step: the joint positions (part x, y, θ, then the fences' φ), the
    event fired (−1: none), the detected channels (packed bits) and the failures that began."""

    q: jax.Array
    event: jax.Array
    detected: jax.Array
    failed: jax.Array


def frame(state: State) -> Frame:
    """The :class:`Frame` of a wrapped part-feeder state (the rollout's ``trace_fn``)."""
    return Frame(q=state.pipeline_state.q, event=state.info["event"],
                 detected=jnp.packbits(state.info["sim"].detected, bitorder="little"),
                 failed=jnp.stack([state.metrics[k] > 0 for k in fsim.KINDS]))
